#include "monocap/baselines/baseline_report.h"

#include <gtest/gtest.h>

#include "monocap/util/error.h"

namespace monocap {
namespace {

constexpr int kFrames = 10;

std::vector<ImagePoints> Truth() {
  std::vector<ImagePoints> t(kFrames);
  for (int i = 0; i < kFrames; ++i)
    for (int j = 0; j < kNumJoints; ++j) t[i][j] = Eigen::Vector2d(10.0 * j, 5.0 * i);
  return t;
}
std::vector<int> Frames() {
  std::vector<int> f;
  for (int i = 0; i < kFrames; ++i) f.push_back(i);
  return f;
}

BaselineTableOptions Options() {
  BaselineTableOptions o;
  o.person_height_px = 200.0;  // lost above 30 px
  o.decode_ms_per_frame = 1.25;
  return o;
}

TEST(BaselineReportTest, HandMadeAverages) {
  // Run "offset": every joint 5 px off (3-4-5) in every frame.
  NamedRun offset{"offset", Frames(), Truth(), {}, 2.5, 10.0, "hand"};
  for (auto& f : offset.points)
    for (auto& p : f) p += Eigen::Vector2d(3, 4);
  // Run "jumpy": exact, except the right wrist is 40 px off in frames 2, 3, 4
  // and 7 (lost: 4 frames, longest run 3), and the left knee 20 px off in
  // frame 0 (not lost).
  NamedRun jumpy{"jumpy", Frames(), Truth(), {}, std::nullopt, std::nullopt, "hand"};
  for (int i : {2, 3, 4, 7}) jumpy.points[i][kRightWrist] += Eigen::Vector2d(0, 40);
  jumpy.points[0][kLeftKnee] += Eigen::Vector2d(20, 0);

  const BaselineReport r = EvaluateRuns({offset, jumpy}, Frames(), Truth(), Options());
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_DOUBLE_EQ(r.LostThresholdPx(), 30.0);
  const RunEvaluation& a = r.runs[0];
  EXPECT_EQ(a.frames, kFrames);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(a.pixels.average[j], 5.0, 1e-12);
  EXPECT_NEAR(a.pixels.limb_mean, 5.0, 1e-12);
  EXPECT_NEAR(a.all_mean, 5.0, 1e-12);
  EXPECT_NEAR(a.limb_mean_pct, 2.5, 1e-12);
  EXPECT_EQ(a.limb_lost_frames, 0);
  EXPECT_EQ(*a.ms_per_frame, 2.5);

  const RunEvaluation& b = r.runs[1];
  EXPECT_NEAR(b.pixels.average[kRightWrist], 40.0 * 4 / kFrames, 1e-12);
  EXPECT_NEAR(b.pixels.average[kLeftKnee], 2.0, 1e-12);
  EXPECT_NEAR(b.pixels.max[kRightWrist], 40.0, 1e-12);
  EXPECT_NEAR(b.pixels.limb_mean, (16.0 + 2.0) / 8, 1e-12);
  EXPECT_NEAR(b.all_mean, (16.0 + 2.0) / 16, 1e-12);
  EXPECT_EQ(b.lost_frames[kRightWrist], 4);
  EXPECT_EQ(b.longest_lost_run[kRightWrist], 3);
  EXPECT_EQ(b.lost_frames[kLeftKnee], 0);
  EXPECT_EQ(b.limb_lost_frames, 4);
  EXPECT_EQ(b.longest_lost_limb, 3);
  EXPECT_FALSE(b.ms_per_frame.has_value());

  const std::string md = r.ToMarkdown();
  EXPECT_NE(md.find("| Joint | offset | jumpy |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Right wrist | 5.0 | 16.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| **Limb mean, px** | **5.0** | **2.2** |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Limb mean, % of height | 2.5% | 1.1% |"), std::string::npos) << md;
  EXPECT_NE(md.find("| ms/frame (16 joints, wall) | 2.50 | – |"), std::string::npos) << md;
  EXPECT_NE(md.find("| CPU ms/frame (16 joints) | – | – |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Right wrist | 0 / 0 | 4 / 3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("1.25 ms/frame"), std::string::npos) << md;

  const nlohmann::json js = r.ToJson();
  EXPECT_EQ(js["runs"][1]["joints"]["right_wrist"]["lost_frames"], 4);
  EXPECT_DOUBLE_EQ(js["runs"][0]["limb_mean_px"].get<double>(), 5.0);
  EXPECT_TRUE(js["runs"][1]["ms_per_frame"].is_null());
  EXPECT_DOUBLE_EQ(js["lost_threshold_px"].get<double>(), 30.0);
}

TEST(BaselineReportTest, MatchesFramesByIndexAndHoldsInvalidJoints) {
  // Frames given out of order, frame 9 absent, frame 42 not in the truth.
  NamedRun run;
  run.name = "partial";
  const auto truth = Truth();
  for (int i : {3, 0, 1, 2, 4, 5, 6, 7, 8, 42}) {
    run.frame_indices.push_back(i);
    run.points.push_back(i < kFrames ? truth[i] : truth[0]);
    std::array<bool, kNumJoints> valid;
    valid.fill(true);
    if (i == 5 || i == 6) valid[kLeftAnkle] = false;  // held at frame 4's position
    if (i == 0) valid[kHead] = false;                   // leading gap: frame 1's position
    run.valid.push_back(valid);
  }
  run.points[6][kLeftAnkle] += Eigen::Vector2d(1000, 0);  // frame 6, invalid: ignored
  const BaselineReport r = EvaluateRuns({run}, Frames(), truth, Options());
  const RunEvaluation& e = r.runs[0];
  EXPECT_EQ(e.frames, 9);
  // Left ankle held at frame 4 (y = 20) in frames 5, 6: errors 5 and 10.
  EXPECT_NEAR(e.pixels.average[kLeftAnkle], 15.0 / 9, 1e-12);
  // Head at frame 0 takes frame 1's position: 5 px.
  EXPECT_NEAR(e.pixels.average[kHead], 5.0 / 9, 1e-12);
}

TEST(BaselineReportTest, RunFromPosesAndErrors) {
  PosesFile poses;
  for (int i = 0; i < 3; ++i) {
    LiftedFrame f;
    f.index = i;
    for (int j = 0; j < kNumJoints; ++j) {
      f.joints[j].valid = j != kChest;
      f.joints[j].image = Truth()[i][j];
    }
    poses.frames.push_back(f);
  }
  poses.metadata_json = {{"ms_per_frame", 12.5}, {"cpu_ms_per_frame", 11.0}};
  const NamedRun run = RunFromPoses("track", poses, "poses.json");
  ASSERT_EQ(run.points.size(), 3u);
  EXPECT_EQ(*run.ms_per_frame, 12.5);
  EXPECT_EQ(*run.cpu_ms_per_frame, 11.0);
  EXPECT_FALSE(run.valid[1][kChest]);
  // The chest is never valid.
  EXPECT_THROW(EvaluateRuns({run}, Frames(), Truth(), Options()), InputError);
  poses.metadata_json = {{"tracking", {{"summary", {{"tracking_fps", 40.0}}}}}};
  const NamedRun tracked = RunFromPoses("track", poses, "poses.json");
  EXPECT_DOUBLE_EQ(*tracked.ms_per_frame, 25.0);
  EXPECT_FALSE(tracked.cpu_ms_per_frame.has_value());
  NamedRun disjoint{"far", {100, 101}, {Truth()[0], Truth()[1]}, {}, {}, {}, "x"};
  EXPECT_THROW(EvaluateRuns({disjoint}, Frames(), Truth(), Options()), InputError);
  BaselineTableOptions bad;
  EXPECT_THROW(EvaluateRuns({}, Frames(), Truth(), bad), InputError);
}

}  // namespace
}  // namespace monocap
