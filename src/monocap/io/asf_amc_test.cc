#include "monocap/io/asf_amc.h"

#include <cmath>
#include <iostream>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "monocap/eval/experiments.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

const std::string kTinyAsf =
    ":version 1.10\n"
    ":name tiny\n"
    ":units\n  mass 1.0\n  length 1.0\n  angle deg\n"
    ":root\n   order TX TY TZ RX RY RZ\n   axis XYZ\n   position 0 0 0\n   orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n    id 1\n    name a\n    direction 1 0 0\n    length 2\n    axis 0 0 90 XYZ\n"
    "    dof rx\n    limits (-180 180)\n  end\n"
    "  begin\n    id 2\n    name b\n    direction 0 1 0\n    length 3\n    axis 0 0 0 XYZ\n"
    "    dof rz\n    limits (-180 180)\n  end\n"
    ":hierarchy\n  begin\n    root a\n    a b\n  end\n";

const std::string kTinyAmc =
    "# comment\n:FULLY-SPECIFIED\n:DEGREES\n"
    "1\nroot 1 0 0 0 90 0\na 90\nb 90\n"
    "2\nroot 0 0 0 0 0 0\na 0\nb 0\n";

TEST(AsfAmcTest, TinyHandComputed) {
  const AsfSkeleton asf = ParseAsf(kTinyAsf, "tiny.asf");
  ASSERT_EQ(asf.bones.size(), 3u);
  EXPECT_NEAR(asf.metres_per_unit, 0.0254, 1e-12);
  const AmcMotion m = ParseAmc(kTinyAmc, "tiny.amc", asf);
  ASSERT_EQ(m.frames.size(), 2u);
  EXPECT_EQ(m.frame_numbers[1], 2);
  // Frame 1: root at (1,0,0) turned Ry(90); a's local = Rz90 Rx90 Rz90^-1 =
  // Ry(90), so a's world is Ry(180): end (1,0,0) + (-2,0,0); b's local
  // Rz(90) takes (0,3,0) to (-3,0,0), then Ry(180) to (3,0,0).
  auto p = AsfBoneEndPositions(asf, m.frames[0]);
  const double u = 0.0254;
  EXPECT_LT((p[0] - Eigen::Vector3d(1, 0, 0) * u).norm(), 1e-12);
  EXPECT_LT((p[1] - Eigen::Vector3d(-1, 0, 0) * u).norm(), 1e-12);
  EXPECT_LT((p[2] - Eigen::Vector3d(2, 0, 0) * u).norm(), 1e-12);
  // Frame 2: rest pose.
  p = AsfBoneEndPositions(asf, m.frames[1]);
  EXPECT_LT((p[1] - Eigen::Vector3d(2, 0, 0) * u).norm(), 1e-12);
  EXPECT_LT((p[2] - Eigen::Vector3d(2, 3, 0) * u).norm(), 1e-12);
}

TEST(AsfAmcTest, MalformedNamesFileAndLine) {
  std::string bad = kTinyAsf;
  bad.replace(bad.find("length 2"), 8, "length x");
  try {
    ParseAsf(bad, "bad.asf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.asf:17"), std::string::npos) << e.what();
  }
  const AsfSkeleton asf = ParseAsf(kTinyAsf, "tiny.asf");
  try {
    ParseAmc("1\nroot 0 0 0 0 0 0\na 1 2\n", "bad.amc", asf);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.amc:3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseAmc("1\nzzz 1\n", "bad.amc", asf), InputError);
  std::string bad_h = kTinyAsf;
  bad_h.replace(bad_h.find("a b\n"), 4, "a q\n");
  EXPECT_THROW(ParseAsf(bad_h, "bad.asf"), InputError);
  EXPECT_THROW(AsfMappedJointPositions(asf, AmcFrame(asf.bones.size())), InputError);
}

// Found by fuzz_asf_amc (fuzz/regressions/fuzz_asf_amc/amc-frame-number-overflow):
// a frame number beyond int escaped from std::stoi as std::out_of_range.
TEST(AsfAmcTest, FrameNumberTooLargeIsAnInputError) {
  const AsfSkeleton asf = ParseAsf(kTinyAsf, "tiny.asf");
  try {
    ParseAmc("1\nroot 0 0 0 0 0 0\na 0\nb 0\n99999999999999999999\n", "big.amc", asf);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("big.amc:5: frame number 99999999999999999999 is too large"),
              std::string::npos) << e.what();
  }
  EXPECT_EQ(ParseAmc("2147483647\nroot 0 0 0 0 0 0\na 0\nb 0\n", "max.amc", asf).frame_numbers[0],
            2147483647);
}

// Frame numbers go one by one from the first: a gap or a renumbering is
// named with the line, the number found and the one expected.
TEST(AsfAmcTest, FrameNumbersMustBeConsecutive) {
  const AsfSkeleton asf = ParseAsf(kTinyAsf, "tiny.asf");
  const std::string frame = "root 0 0 0 0 0 0\na 0\nb 0\n";
  EXPECT_EQ(ParseAmc("5\n" + frame + "6\n" + frame, "ok.amc", asf).frame_numbers,
            (std::vector<int>{5, 6}));
  auto error = [&](const std::string& text) {
    try {
      ParseAmc(text, "gap.amc", asf);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error("1\n" + frame + "2\n" + frame + "4\n" + frame)
                .find("gap.amc:9: frame number 4 follows frame 2; expected frame 3 (frames "
                      "numbered one by one from the first, 1)"),
            std::string::npos);
  EXPECT_NE(error("1\n" + frame + "1\n" + frame).find("gap.amc:5: frame number 1 follows frame 1"),
            std::string::npos);
  EXPECT_NE(error("2147483647\n" + frame + "0\n" + frame).find("expected frame 2147483648"),
            std::string::npos);
}

// 01.asf + 01_01.amc against the BVH conversion of the same take
// (01_01.bvh: frame 0 is an added T-pose, so AMC frame i is BVH frame i+1).
TEST(AsfAmcTest, CmuAmcMatchesBvhConversion) {
  const auto data = testing::SharedDataDir();
  if (data.empty()) GTEST_SKIP() << "shared data (../shared/data) not found";
  const auto dir = data / "mocap" / "cmu_01_11";
  if (!std::filesystem::exists(dir / "01_01.amc")) GTEST_SKIP() << "no cmu_01_11/01_01.amc";
  const GroundTruthMotion amc = LoadMocapMotion(dir / "01_01.amc");
  const GroundTruthMotion bvh = LoadMocapMotion(dir / "01_01.bvh");
  ASSERT_EQ(amc.world.size() + 1, bvh.world.size());
  EXPECT_DOUBLE_EQ(amc.fps, 120.0);
  // The BVH conversion dropped CMU's thorax bone (its Spine1 has a zero
  // offset to the neck), so its upper body sits one thorax lower than the
  // ASF's. Compared exactly: the pelvis, chest and legs after a per-frame
  // rigid alignment (Umeyama, no scaling), and the upper body (neck base,
  // shoulders, elbows, wrists, head) relative to the neck base.
  const std::vector<int> lower = {kPelvis, kChest, kRightHip, kRightKnee, kRightAnkle,
                                  kLeftHip, kLeftKnee, kLeftAnkle};
  const std::vector<int> upper = {kRightShoulder, kRightElbow, kRightWrist, kLeftShoulder,
                                  kLeftElbow, kLeftWrist, kHead};
  double lower_sum = 0, upper_sum = 0;
  int count = 0;
  for (int f = 0; f + 30 < static_cast<int>(amc.world.size()); f += 25) {
    Eigen::Matrix3Xd a(3, lower.size()), b(3, lower.size());
    for (size_t k = 0; k < lower.size(); ++k) {
      a.col(k) = amc.world[f][lower[k]];
      b.col(k) = bvh.world[f + 1][lower[k]];
    }
    const Eigen::Matrix4d t = Eigen::umeyama(a, b, false);
    for (size_t k = 0; k < lower.size(); ++k)
      lower_sum += (t.topLeftCorner<3, 3>() * a.col(k) + t.topRightCorner<3, 1>() - b.col(k)).norm() /
                   lower.size();
    for (int j : upper)
      upper_sum += ((amc.world[f][j] - amc.world[f][kNeckBase]) -
                    (bvh.world[f + 1][j] - bvh.world[f + 1][kNeckBase])).norm() / upper.size();
    ++count;
  }
  ASSERT_GE(count, 100);
  std::cout << "AMC vs BVH over " << count << " frames: legs/pelvis/chest mean "
            << lower_sum / count * 1000 << " mm after rigid alignment; upper body relative to "
            << "the neck base mean " << upper_sum / count * 1000 << " mm\n";
  EXPECT_LT(lower_sum / count, 0.02);
  EXPECT_LT(upper_sum / count, 0.02);
}

TEST(AsfAmcTest, FindsAmcWithoutBvh) {
  const auto data = testing::SharedDataDir();
  if (data.empty()) GTEST_SKIP() << "shared data (../shared/data) not found";
  const auto dir = data / "mocap" / "cmu_01_11";
  if (!std::filesystem::exists(dir / "11_01.amc")) GTEST_SKIP() << "no cmu_01_11/11_01.amc";
  const auto files = FindBvhFiles(dir);
  int amc = 0, bvh = 0;
  for (const auto& f : files) {
    amc += f.extension() == ".amc";
    bvh += f.extension() == ".bvh";
    EXPECT_NE(f.filename(), "01_01.amc");
  }
  EXPECT_EQ(amc, 1);
  EXPECT_EQ(bvh, 1);
  const GroundTruthMotion m = LoadMocapMotion(dir / "11_01.amc");
  EXPECT_EQ(m.world.size(), 597u);
  // A person: head above the pelvis, about 0.5-0.8 m.
  const double h = m.world[0][kHead].y() - m.world[0][kPelvis].y();
  EXPECT_GT(h, 0.4);
  EXPECT_LT(h, 0.9);
}

}  // namespace
}  // namespace monocap
