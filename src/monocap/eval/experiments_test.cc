#include "monocap/eval/experiments.h"

#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "monocap/eval/virtual_camera.h"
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

}  // namespace
}  // namespace monocap
