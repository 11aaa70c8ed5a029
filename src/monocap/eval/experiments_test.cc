#include "monocap/eval/experiments.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "monocap/eval/virtual_camera.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

// The depth-sign issue's acceptance figures on the real motion capture
// (../shared/data/mocap, the lifting table's setting: 640x480, f = 850 px,
// 3.5 m, 1 px noise, true lengths, the root estimated per frame):
// median MPJPE <= 35 mm and PA-MPJPE <= 32 mm at azimuths 0 and 45 deg, the
// online form within 15% of the offline one, perspective better than
// scaled orthography. docs/results/lifting_table.md has the full table.
// This is the table's draw of the noise (seed 1000): over sixteen draws the
// 0 deg MPJPE is 32.2-37.3 mm, 34.7 on the mean (docs/lifting.md,
// "Smoothing and the sign paths' noise"), so at 0 deg the test guards the
// table's draw, not the target on every draw; 45 deg holds on all sixteen.
TEST(LiftingEvaluation, TableMeetsTheDepthSignTargetsOnMotionCapture) {
  const std::filesystem::path data = testing::SharedDataDir();
  if (data.empty() || !std::filesystem::is_directory(data / "mocap"))
    GTEST_SKIP() << "../shared/data/mocap is absent: the evaluation needs the real motion capture";
  const std::vector<std::filesystem::path> files = FindBvhFiles(data / "mocap");
  ASSERT_GE(files.size(), 10u);
  LiftingExperimentOptions o;
  o.noise_px = {1.0};
  o.configs.clear();
  for (const LiftingConfig& c : SequenceLiftingConfigs())
    if (c.root == "estimated" && c.lengths == "true" &&
        (c.signs == "dp" || (c.signs == "online" && c.model == "perspective")))
      o.configs.push_back(c);
  ASSERT_EQ(o.configs.size(), 3u);  // dp perspective, dp orthographic, online
  const LiftingExperimentResult r = RunLiftingExperiment(files, o);
  for (double az : o.azimuths_deg) {
    SCOPED_TRACE("azimuth " + std::to_string(az));
    std::map<std::string, const LiftingExperimentRow*> by;
    for (const auto& row : r.rows)
      if (row.azimuth_deg == az) by[row.config.signs + "/" + row.config.model] = &row;
    ASSERT_EQ(by.size(), 3u);
    const LiftingExperimentRow& dp = *by["dp/perspective"];
    const LiftingExperimentRow& ortho = *by["dp/orthographic"];
    const LiftingExperimentRow& online = *by["online/perspective"];
    EXPECT_LE(dp.mpjpe_median_mm, 35.0);
    EXPECT_LE(dp.pa_mpjpe_median_mm, 32.0);
    EXPECT_LE(online.mpjpe_median_mm, 1.15 * dp.mpjpe_median_mm);
    EXPECT_LT(dp.mpjpe_median_mm, ortho.mpjpe_median_mm);
    EXPECT_LT(dp.pa_mpjpe_median_mm, ortho.pa_mpjpe_median_mm);
    EXPECT_GT(dp.frames, 1000);
  }
}

TEST(Subsample, StrideNeverOverflows) {
  EXPECT_EQ(SubsampleStride(120, 30), 4);
  EXPECT_EQ(SubsampleStride(30, 30), 1);
  EXPECT_EQ(SubsampleStride(30, 60), 1) << "never upsampled";
  EXPECT_EQ(SubsampleStride(60, 25), 2);
  // 120 / 1e-8 = 1.2e10 overflowed an int: every frame was kept.
  EXPECT_EQ(SubsampleStride(120, 1e-8), 1'000'000'000);
  EXPECT_EQ(SubsampleStride(120, 0), 1'000'000'000);
}


// The options a library caller gives are checked as the CLI's flags are:
// an unknown row name was an internal error (MONOCAP_CHECK), a typo in the
// model silently perspective.
TEST(ExperimentOptions, CheckSaysWhatIsWrong) {
  EXPECT_EQ(LiftingExperimentOptions{}.Check(), "");
  for (const LiftingConfig& c : DefaultLiftingConfigs()) EXPECT_EQ(c.Check(), "") << c.name;
  for (const LiftingConfig& c : SequenceLiftingConfigs()) EXPECT_EQ(c.Check(), "") << c.name;
  LiftingConfig bad = SequenceLiftingConfigs().front();
  bad.model = "perspectiv";
  EXPECT_NE(bad.Check().find("model 'perspectiv'"), std::string::npos) << bad.Check();
  bad = {"dp", "dp", "estimated", "perspective"};
  ASSERT_EQ(bad.Check(), "");
  bad.root = "first-frame-all";  // a frame-by-frame root with the sequence lifter's signs
  EXPECT_NE(bad.Check().find("with the sequence lifter"), std::string::npos) << bad.Check();
  bad = SequenceLiftingConfigs().front();
  bad.signs = "viterbi";
  EXPECT_NE(bad.Check().find("signs 'viterbi'"), std::string::npos) << bad.Check();

  LiftingExperimentOptions o;
  o.noise_px = {1, 1};
  EXPECT_NE(o.Check().find("given twice"), std::string::npos) << o.Check();
  o.noise_px = {std::nan("")};
  EXPECT_NE(o.Check().find("noise level"), std::string::npos) << o.Check();
  o = {};
  o.azimuths_deg = {};
  EXPECT_NE(o.Check().find("no azimuth"), std::string::npos) << o.Check();
  o = {};
  o.configs = {bad};
  EXPECT_NE(o.Check().find("viterbi"), std::string::npos);
  EXPECT_THROW(RunLiftingExperiment({}, o), InputError);

  CalibrationExperimentOptions c;
  EXPECT_EQ(c.Check(), "");
  c.trials = 0;
  EXPECT_NE(c.Check().find("trials 0"), std::string::npos) << c.Check();
  c = {};
  c.distance_m = 1e9;
  EXPECT_NE(c.Check().find("camera: distance"), std::string::npos) << c.Check();
}

TEST(VirtualCameraOptions, CheckHoldsTheBoundsOfARealCamera) {
  EXPECT_EQ(VirtualCameraOptions{}.Check(), "");
  VirtualCameraOptions o;
  o.width = 16;
  EXPECT_NE(o.Check().find("at least 32x32"), std::string::npos) << o.Check();
  o = {};
  o.focal_px = 1e308;
  EXPECT_NE(o.Check().find("focal length"), std::string::npos) << o.Check();
  o = {};
  o.distance_m = 1000;  // 850 px * 1.7 m / 1000 m: 1.4 px tall
  EXPECT_NE(o.Check().find("px tall"), std::string::npos) << o.Check();
  o = {};
  o.noise_px = 1e6;
  EXPECT_NE(o.Check().find("noise"), std::string::npos) << o.Check();
  o = {};
  o.min_depth_m = std::numeric_limits<double>::infinity();
  EXPECT_NE(o.Check().find("minimum depth"), std::string::npos) << o.Check();
}

}  // namespace
}  // namespace monocap
