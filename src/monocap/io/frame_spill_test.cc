#include "monocap/io/frame_spill.h"

#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/io/atomic_file.h"
#include "monocap/io/bvh.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/io/poses_io.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Frames with every field set to something distinct (non-finite values,
// long and empty rules, invalid joints included).
std::vector<LiftedFrame> OddFrames(int n) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<LiftedFrame> frames(n);
  for (int f = 0; f < n; ++f) {
    LiftedFrame& frame = frames[f];
    frame.index = 1000 - 7 * f;
    frame.root_scale = u(rng);
    for (int j = 0; j < kNumJoints; ++j) {
      JointEstimate& e = frame.joints[j];
      e.valid = (f + j) % 5 != 0;
      e.image = Eigen::Vector2d(u(rng), u(rng));
      e.camera = Eigen::Vector3d(u(rng), u(rng), u(rng));
      e.scale = u(rng);
      e.dz = u(rng);
      e.sign = (f + j) % 3 - 1;
      e.rule = j % 4 == 0 ? "" : j % 4 == 1 ? "rigid pelvis (mirrors right_hip), a long rule"
                                            : "paper";
      e.margin = j == 3 ? std::numeric_limits<double>::infinity() : u(rng);
      e.clamped = (f * j) % 2 == 1;
      e.confidence = j == 5 ? std::nan("") : u(rng);
    }
    for (EulerZYX& a : frame.angles) a = EulerZYX{u(rng), u(rng), u(rng)};
  }
  return frames;
}

void ExpectIdentical(const LiftedFrame& a, const LiftedFrame& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(std::memcmp(&a.root_scale, &b.root_scale, sizeof(double)), 0);
  for (int j = 0; j < kNumJoints; ++j) {
    const JointEstimate& x = a.joints[j];
    const JointEstimate& y = b.joints[j];
    EXPECT_EQ(x.valid, y.valid);
    EXPECT_EQ(x.image, y.image);
    EXPECT_EQ(x.camera, y.camera);
    EXPECT_EQ(x.scale, y.scale);
    EXPECT_EQ(x.dz, y.dz);
    EXPECT_EQ(x.sign, y.sign);
    EXPECT_EQ(x.rule, y.rule);
    EXPECT_EQ(std::memcmp(&x.margin, &y.margin, sizeof(double)), 0);
    EXPECT_EQ(x.clamped, y.clamped);
    EXPECT_EQ(std::memcmp(&x.confidence, &y.confidence, sizeof(double)), 0);
  }
  for (int s = 0; s < kNumSegments; ++s) {
    EXPECT_EQ(a.angles[s].alpha, b.angles[s].alpha);
    EXPECT_EQ(a.angles[s].beta, b.angles[s].beta);
    EXPECT_EQ(a.angles[s].gamma, b.angles[s].gamma);
  }
}

std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  return names;
}

class FrameSpillTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("monocap-frame-spill"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(FrameSpillTest, ReadsBackExactlyAndAgainAndIsRemoved) {
  const std::vector<LiftedFrame> frames = OddFrames(50);
  {
    LiftedFrameSpill spill(dir_);
    EXPECT_EQ(spill.path().parent_path(), dir_);
    EXPECT_NE(spill.path().filename().string().find(".partial-"), std::string::npos);
    for (int i = 0; i < 20; ++i) spill.Add(frames[i]);
    LiftedFrameSource first = spill.Source();
    EXPECT_EQ(first.size, 20u);
    for (int i = 20; i < 50; ++i) spill.Add(frames[i]);
    // A source made earlier reads the frames there were then.
    size_t n = 0;
    first.for_each([&](const LiftedFrame& f) { ExpectIdentical(f, frames[n++]); });
    EXPECT_EQ(n, 20u);
    const LiftedFrameSource all = spill.Source();
    ASSERT_EQ(all.size, 50u);
    for (int pass = 0; pass < 2; ++pass) {
      n = 0;
      all.for_each([&](const LiftedFrame& f) { ExpectIdentical(f, frames[n++]); });
      EXPECT_EQ(n, 50u);
    }
    EXPECT_EQ(Listing(dir_).size(), 1u);
  }
  EXPECT_TRUE(Listing(dir_).empty()) << "the spill file is removed";
}

TEST_F(FrameSpillTest, MissingFolderIsAnInputError) {
  EXPECT_THROW({ LiftedFrameSpill spill(dir_ / "missing"); }, InputError);
}

// The outputs written from a spill are the bytes of those written from the
// frames in memory.
TEST_F(FrameSpillTest, OutputsFromASpillAreTheSameFiles) {
  std::vector<LiftedFrame> frames = OddFrames(40);
  LiftResult result;
  result.frames = frames;
  result.summary.frames = 40;
  result.summary.clamped_joints = 3;
  result.summary.root_scale_first = frames[0].root_scale;
  PosesMetadata meta;
  meta.source = "video.mp4";
  meta.camera = Camera::FromFocalPx(640, 480, 800.0);
  meta.skeleton = Skeleton().WithHeightMetres(1.8);
  meta.projection_model = "perspective";
  meta.fps = 25;
  meta.extra = {{"tracking", {{"init", "init.json"}}}};
  fs::create_directory(dir_ / "a");
  fs::create_directory(dir_ / "b");
  WriteMotionOutputs(dir_ / "a", result, meta);
  {
    LiftedFrameSpill spill(dir_ / "b");
    for (const LiftedFrame& f : frames) spill.Add(f);
    WriteMotionOutputs(dir_ / "b", spill.Source(), result.summary, meta);
  }
  for (const char* name : {"poses.json", "poses.csv", "motion.bvh"}) {
    SCOPED_TRACE(name);
    EXPECT_EQ(ReadTextFile(dir_ / "b" / name), ReadTextFile(dir_ / "a" / name));
  }
  EXPECT_EQ(Listing(dir_ / "b").size(), 3u) << "no spill or temporary file left";
}

// Streamed metadata arrays give the file that the same arrays in `extra`
// give, wherever they stand among the keys.
TEST_F(FrameSpillTest, StreamedMetadataArraysAreTheSameFile) {
  LiftResult result;
  result.frames = OddFrames(5);
  PosesMetadata in_extra;
  in_extra.camera = Camera::FromFocalPx(640, 480, 800.0);
  in_extra.skeleton = Skeleton();
  PosesMetadata streamed = in_extra;
  const std::vector<std::array<double, 3>> rows = {{1.5, -2, 1e-300}, {0, 3, 4}, {7, 8, 9}};
  const std::vector<int> index = {4, 5, 6};
  in_extra.extra = {{"tracking",
                     {{"zeta", rows}, {"alpha", index}, {"init", "x"}, {"empty", json::array()}}},
                    {"aaa", index}};
  streamed.extra = {{"tracking", {{"init", "x"}}}};
  auto add = [&](const std::string& pointer, size_t size, std::function<json(size_t)> element) {
    streamed.streamed_arrays.push_back({pointer, size, std::move(element)});
  };
  add("/tracking/zeta", rows.size(), [&](size_t i) { return json(rows[i]); });
  add("/tracking/alpha", index.size(), [&](size_t i) { return json(index[i]); });
  add("/tracking/empty", 0, [](size_t) { return json(); });
  add("/aaa", index.size(), [&](size_t i) { return json(index[i]); });
  WritePosesJson(dir_ / "a.json", result, in_extra);
  WritePosesJson(dir_ / "b.json", result, streamed);
  EXPECT_EQ(ReadTextFile(dir_ / "b.json"), ReadTextFile(dir_ / "a.json"));
  EXPECT_EQ(PosesToJson(result, streamed), PosesToJson(result, in_extra));
}

}  // namespace
}  // namespace monocap
