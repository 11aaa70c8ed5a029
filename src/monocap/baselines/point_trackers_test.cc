#include "monocap/baselines/point_trackers.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "monocap/io/init_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 320, kH = 240, kFrames = 9;
constexpr int kSquare = 140;
const cv::Point kStart(40, 50);
constexpr double kStep = 2.0;  // px per frame, along x

// Smooth random texture (blurred noise, contrast stretched).
cv::Mat Texture(cv::Size size, unsigned seed, double blur) {
  cv::Mat noise(size, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(), blur);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  return noise;
}

// Frame i: the textured square at kStart + (kStep i, 0) over a textured background.
cv::Mat Frame(int i) {
  static const cv::Mat background = Texture({kW, kH}, 7, 2.0);
  static const cv::Mat square = Texture({kSquare, kSquare}, 11, 1.5);
  cv::Mat frame = background.clone();
  square.copyTo(frame(cv::Rect(kStart.x + static_cast<int>(kStep * i), kStart.y, kSquare, kSquare)));
  return frame;
}

// The "joints": a 4 x 4 grid inside the square (its corners are the grid's
// corners), inset so a tracker's box stays on the square.
ImagePoints Joints(int i) {
  ImagePoints p;
  for (int j = 0; j < kNumJoints; ++j)
    p[j] = Eigen::Vector2d(kStart.x + 25 + 30.0 * (j % 4) + kStep * i, kStart.y + 25 + 30.0 * (j / 4));
  return p;
}

BaselineOptions TestOptions() {
  BaselineOptions o;
  o.min_box_px = 28;  // the grid's "person" is small; boxes of 28 px stay on the square
  o.lk_window_px = 21;
  return o;
}

class BaselineTrackerTest : public ::testing::TestWithParam<BaselineMethod> {};

TEST_P(BaselineTrackerTest, FollowsAMovingTexturedSquare) {
  const BaselineMethod method = GetParam();
  auto tracker = MakeJointTracker(method, TestOptions());
  tracker->Init(Frame(0), Joints(0));
  double worst = 0.0;
  ImagePoints last;
  for (int i = 1; i < kFrames; ++i) {
    JointFlags lost{};
    last = tracker->Update(Frame(i), &lost);
    for (int j = 0; j < kNumJoints; ++j) {
      worst = std::max(worst, (last[j] - Joints(i)[j]).norm());
      if (method != BaselineMethod::kStill) EXPECT_FALSE(lost[j]) << "frame " << i;
    }
  }
  if (method == BaselineMethod::kStill) {
    for (int j = 0; j < kNumJoints; ++j) EXPECT_TRUE(last[j].isApprox(Joints(0)[j]));
    EXPECT_NEAR(worst, kStep * (kFrames - 1), 1e-9);
  } else {
    EXPECT_LT(worst, 3.0) << BaselineName(method);
  }
}

INSTANTIATE_TEST_SUITE_P(AllMethods, BaselineTrackerTest, ::testing::ValuesIn(AllBaselines()),
                         [](const auto& info) { return BaselineName(info.param); });

TEST(BaselineNamesTest, ParseAndErrors) {
  EXPECT_EQ(ParseBaselineList("csrt, lk,csrt,still").size(), 3u);
  EXPECT_EQ(ParseBaselineList("dis").front(), BaselineMethod::kDis);
  EXPECT_THROW(ParseBaselineList("csrt,mosse"), InputError);
  EXPECT_THROW(ParseBaselineList(" , "), InputError);
  for (BaselineMethod m : AllBaselines()) EXPECT_EQ(BaselineFromName(BaselineName(m)), m);
  BaselineOptions o;
  o.lk_window_px = 20;
  EXPECT_FALSE(o.Check().empty());
  o = {};
  o.dis_preset = "slow";
  EXPECT_THROW(MakeJointTracker(BaselineMethod::kDis, o), InputError);
}

TEST(BaselineTrackerInitTest, JointOutsideTheImageIsAnInputError) {
  ImagePoints p = Joints(0);
  p[kLeftKnee] = {-5, 10};
  auto tracker = MakeJointTracker(BaselineMethod::kLucasKanade, TestOptions());
  try {
    tracker->Init(Frame(0), p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("left_knee"), std::string::npos) << e.what();
  }
}

class BaselineRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("monocap-baselines");
    fs::create_directories(dir_ / "frames");
    for (int i = 0; i < kFrames; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%04d.png", i);
      ASSERT_TRUE(cv::imwrite((dir_ / "frames" / name).string(), Frame(i)));
    }
    init_.width = kW;
    init_.height = kH;
    init_.frame = 0;
    init_.joints = Joints(0);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  InitFile init_;
};

TEST_F(BaselineRunTest, RunsEveryMethodInLockStepAndWritesPoses) {
  auto video = VideoSource::Open(dir_ / "frames");
  BaselineRunOptions o;
  o.trackers = TestOptions();
  o.methods = {BaselineMethod::kLucasKanade, BaselineMethod::kDis, BaselineMethod::kStill};
  std::vector<int> done;
  const BaselineRunResult r = RunBaselines(*video, init_, o, [&](int d, int total) {
    done.push_back(d);
    EXPECT_EQ(total, kFrames);
  });
  ASSERT_EQ(done.size(), static_cast<size_t>(kFrames)) << "progress after each frame";
  EXPECT_EQ(done.back(), kFrames);
  EXPECT_EQ(r.frames, kFrames);
  EXPECT_EQ(r.width, kW);
  ASSERT_EQ(r.tracks.size(), 3u);
  EXPECT_GT(r.decode_ms_per_frame, 0.0);
  for (const BaselineTrack& t : r.tracks) {
    ASSERT_EQ(t.points.size(), static_cast<size_t>(kFrames)) << t.name;
    EXPECT_EQ(t.frame_indices.back(), kFrames - 1);
    EXPECT_GE(t.ms_per_frame, 0.0);
    const double error = (t.points.back()[kHead] - Joints(kFrames - 1)[kHead]).norm();
    if (t.name == "still") EXPECT_NEAR(error, kStep * (kFrames - 1), 1e-9);
    else EXPECT_LT(error, 3.0) << t.name;
  }
  const fs::path poses = dir_ / "lk.json";
  WriteImageOnlyPoses(poses, r.tracks[0], r.width, r.height, 30.0, "frames");
  const PosesFile back = ReadPosesJson(poses);
  ASSERT_EQ(back.frames.size(), static_cast<size_t>(kFrames));
  EXPECT_TRUE(back.metadata_json.at("image_only").get<bool>());
  EXPECT_EQ(back.metadata_json.at("method"), "lk");
  EXPECT_TRUE(back.frames[3].joints[kHead].image.isApprox(r.tracks[0].points[3][kHead]));
}

TEST_F(BaselineRunTest, ScaledTrackingReportsOriginalPixels) {
  auto video = VideoSource::Open(dir_ / "frames");
  BaselineRunOptions o;
  o.trackers = TestOptions();
  o.trackers.lk_window_px = 15;
  o.methods = {BaselineMethod::kLucasKanade, BaselineMethod::kStill};
  o.scale = 0.5;
  o.max_frames = 8;
  const BaselineRunResult r = RunBaselines(*video, init_, o);
  EXPECT_EQ(r.frames, 8);
  EXPECT_EQ(r.tracked_width, kW / 2);
  // Still: the init joints come back exactly in the video's pixels.
  EXPECT_TRUE(r.tracks[1].points.back()[kHead].isApprox(Joints(0)[kHead], 1e-12));
  EXPECT_LT((r.tracks[0].points.back()[kHead] - Joints(7)[kHead]).norm(), 3.0);
}

TEST_F(BaselineRunTest, InitSizeMismatchIsAnInputError) {
  auto video = VideoSource::Open(dir_ / "frames");
  init_.width = 640;
  EXPECT_THROW(RunBaselines(*video, init_, {}), InputError);
}

// The CLI: two methods, the truth as poses.json, and an --add column.
TEST_F(BaselineRunTest, CommandWritesTableAndAcceptsExtraRuns) {
  WriteInitFile(dir_ / "init.json", init_);
  LiftResult truth;
  for (int i = 0; i < kFrames; ++i) {
    LiftedFrame f;
    f.index = i;
    for (int j = 0; j < kNumJoints; ++j) {
      f.joints[j].valid = true;
      f.joints[j].image = Joints(i)[j];
    }
    truth.frames.push_back(f);
  }
  PosesMetadata meta;
  WritePosesJson(dir_ / "truth.json", truth, meta);
  const fs::path out = dir_ / "out";
  std::string output;
  const std::string common = (dir_ / "frames").string() + " --init " + (dir_ / "init.json").string() +
                             " --truth " + (dir_ / "truth.json").string() + " --height-px 100";
  ASSERT_EQ(testing::RunCli("baselines " + common + " -o " + out.string() +
                                " --methods lk,still --lk-window 21",
                            &output),
            0)
      << output;
  EXPECT_TRUE(fs::exists(out / "lk" / "poses.json"));
  EXPECT_TRUE(fs::exists(out / "baselines.json"));
  // Add the truth itself and the LK run as extra columns.
  ASSERT_EQ(testing::RunCli("baselines " + common + " -o " + (dir_ / "out2").string() +
                                " --methods still --add truth=" + (dir_ / "truth.json").string() +
                                " --add lk_again=" + (out / "lk" / "poses.json").string(),
                            &output),
            0)
      << output;
  EXPECT_NE(output.find("| Joint | still | truth | lk_again |"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCli("baselines " + common + " -o " + (dir_ / "out3").string() +
                                " --add nothing",
                            &output),
            3)
      << output;
}

}  // namespace
}  // namespace monocap
