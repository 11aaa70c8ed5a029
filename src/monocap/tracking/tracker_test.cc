#include "monocap/tracking/tracker.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/tracking/stick_figure.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SegmentAngles BasePose() {
  SegmentAngles a{};
  a[kRightUpperArm].alpha = -25 * kDeg;
  a[kLeftUpperArm].alpha = 25 * kDeg;
  a[kRightThigh].alpha = -6 * kDeg;
  a[kLeftThigh].alpha = 6 * kDeg;
  return a;
}

StickFigureSequence Render(const std::vector<Eigen::Vector3d>& pelvis,
                           const std::vector<SegmentAngles>& angles) {
  return MakeStickFigureSequence(pelvis, angles, Skeleton().WithHeightMetres(1.75),
                                 Camera::FromFocalPx(640, 480, 850));
}

struct Errors {
  double max_px = 0, mean_px = 0;
  std::array<double, kNumJoints> max_per_joint{};
};

Errors RunTracker(const StickFigureSequence& seq, const TrackerOptions& options,
           std::vector<TrackedFrame>* frames_out = nullptr) {
  Tracker tracker(seq.frames[0], seq.init, seq.camera, options);
  Errors e;
  int n = 0;
  for (size_t f = 1; f < seq.frames.size(); ++f) {
    const TrackedFrame t = tracker.Track(seq.frames[f], static_cast<int>(f));
    for (int j = 0; j < kNumJoints; ++j) {
      const double d = (t.lifted.joints[j].image - seq.truth[f][j]).norm();
      e.max_px = std::max(e.max_px, d);
      e.max_per_joint[j] = std::max(e.max_per_joint[j], d);
      e.mean_px += d;
      ++n;
    }
    if (frames_out) frames_out->push_back(t);
  }
  e.mean_px /= std::max(1, n);
  return e;
}

std::string Report(const Errors& e) {
  std::string s;
  for (int j = 0; j < kNumJoints; ++j)
    s += std::string(JointName(j)) + "=" + std::to_string(e.max_per_joint[j]) + " ";
  return s;
}

TEST(TrackerOptionsTest, CheckNamesTheProblem) {
  TrackerOptions o;
  EXPECT_EQ(o.Check(), "");
  o.search_floor_px = 30;
  o.search_ceiling_px = 10;
  EXPECT_NE(o.Check().find("floor"), std::string::npos);
  o = TrackerOptions();
  o.coarse_step = 0;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_EQ(MatcherFromName("paper"), MatcherKind::kPaper);
  EXPECT_EQ(MatcherFromName("combined"), MatcherKind::kCombined);
  EXPECT_THROW(MatcherFromName("magic"), InputError);
}

TEST(TrackerTest, InitialFrameIsTheMarks) {
  const StickFigureSequence seq = Render({Eigen::Vector3d(0, -0.1, 3.5)}, {BasePose()});
  Tracker tracker(seq.frames[0], seq.init, seq.camera);
  const TrackedFrame& f = tracker.InitialFrame();
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_NEAR((f.lifted.joints[j].image - seq.init.joints[j]).norm(), 0, 1e-9);
    EXPECT_LT(f.tracks[j].match_distance, 1e-3) << JointName(j);
  }
  ASSERT_EQ(f.rectangles.size(), static_cast<size_t>(kNumSegments));
}

TEST(TrackerTest, StillBodyStaysPut) {
  std::vector<Eigen::Vector3d> pelvis(21, Eigen::Vector3d(0, -0.1, 3.5));
  std::vector<SegmentAngles> angles(21, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  for (const TrackerOptions& o : {TrackerOptions(), TrackerOptions::Paper()}) {
    const Errors e = RunTracker(seq, o);
    EXPECT_LE(e.max_px, 1.0) << MatcherName(o.matcher) << ": " << Report(e);
  }
}

TEST(TrackerTest, FollowsAnInPlaneForearmRotation) {
  // The right forearm turns 2 degrees per frame in the image plane.
  const int n = 31;
  std::vector<Eigen::Vector3d> pelvis(n, Eigen::Vector3d(0, -0.1, 3.5));
  std::vector<SegmentAngles> angles(n, BasePose());
  for (int f = 0; f < n; ++f) angles[f][kRightLowerArm].alpha = -2.0 * f * kDeg;
  const StickFigureSequence seq = Render(pelvis, angles);
  std::vector<TrackedFrame> frames;
  const Errors e = RunTracker(seq, TrackerOptions(), &frames);
  EXPECT_LE(e.max_per_joint[kRightWrist], 4.0) << Report(e);
  // The rest of the body is still; the moving forearm, passing beside the
  // upper arm, disturbs its neighbours' matches a little.
  EXPECT_LE(e.max_px, 5.0) << Report(e);
  // The angle follows: alpha of the forearm near -60 deg at the end (the
  // in-plane rotation; the depth roots are mirror images, gamma stays small).
  EXPECT_NEAR(frames.back().lifted.angles[kRightLowerArm].alpha / kDeg, -60, 5);
  EXPECT_NEAR(frames.back().lifted.angles[kRightLowerArm].gamma / kDeg, 0, 20);
}

TEST(TrackerTest, PaperMatcherRunsOnTheRotation) {
  // The paper's histogram-only matcher: it runs and stays near the arm; its
  // weak localisation along a segment is why the combined matcher exists
  // (docs/tracking.md has the measured comparison).
  const int n = 11;
  std::vector<Eigen::Vector3d> pelvis(n, Eigen::Vector3d(0, -0.1, 3.5));
  std::vector<SegmentAngles> angles(n, BasePose());
  for (int f = 0; f < n; ++f) angles[f][kRightLowerArm].alpha = -2.0 * f * kDeg;
  const StickFigureSequence seq = Render(pelvis, angles);
  const Errors e = RunTracker(seq, TrackerOptions::Paper());
  EXPECT_LE(e.max_per_joint[kPelvis], 1.0) << Report(e);
  EXPECT_LE(e.max_per_joint[kRightWrist], 30.0) << Report(e);
}

TEST(TrackerTest, RootFollowsATranslation) {
  const int n = 21;
  std::vector<Eigen::Vector3d> pelvis;
  for (int f = 0; f < n; ++f) pelvis.push_back(Eigen::Vector3d(0.012 * f, -0.1 + 0.004 * f, 3.5));
  std::vector<SegmentAngles> angles(n, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  // ~3 px per frame to the right, 1 px down.
  EXPECT_GT((seq.truth.back()[kPelvis] - seq.truth.front()[kPelvis]).norm(), 50);
  TrackerOptions o;
  std::vector<TrackedFrame> frames;
  const Errors e = RunTracker(seq, o, &frames);
  EXPECT_LE(e.max_per_joint[kPelvis], 1.0) << Report(e);
  EXPECT_LE(e.max_px, 5.0) << Report(e);
  EXPECT_LE(e.mean_px, 2.0) << Report(e);
  EXPECT_NEAR(frames.back().lifted.root_scale, frames.front().lifted.root_scale, 1e-12);
}

TEST(TrackerTest, ExhaustiveAndFastAgree) {
  const int n = 16;
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<SegmentAngles> angles;
  for (int f = 0; f < n; ++f) {
    pelvis.push_back(Eigen::Vector3d(0.006 * f, -0.1, 3.5));
    SegmentAngles a = BasePose();
    a[kLeftLowerArm].alpha = 3.0 * f * kDeg;
    a[kRightUpperArm].alpha = (-25 - 1.5 * f) * kDeg;
    a[kLeftLeg].alpha = -1.0 * f * kDeg;
    angles.push_back(a);
  }
  const StickFigureSequence seq = Render(pelvis, angles);
  TrackerOptions fast;
  TrackerOptions exhaustive;
  exhaustive.coarse_step = 1;
  exhaustive.pixel_budget = 0;
  exhaustive.refine_candidates = 0;
  const Errors ef = RunTracker(seq, fast), ee = RunTracker(seq, exhaustive);
  EXPECT_LE(ef.mean_px, ee.mean_px + 0.5) << "fast " << Report(ef) << "\nexhaustive " << Report(ee);
  EXPECT_LE(ee.max_px, 8.0) << Report(ee);
  EXPECT_LE(ef.max_px, 8.0) << Report(ef);
}

TEST(TrackerTest, OrthographicModelRuns) {
  std::vector<Eigen::Vector3d> pelvis(6, Eigen::Vector3d(0, -0.1, 3.5));
  std::vector<SegmentAngles> angles(6, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  TrackerOptions o;
  o.model = ProjectionModel::kScaledOrthographic;
  const Errors e = RunTracker(seq, o);
  EXPECT_LE(e.max_px, 1.5) << Report(e);
}

TEST(TrackerTest, PerFrameRootScaleFollowsDepth) {
  const int n = 16;
  std::vector<Eigen::Vector3d> pelvis;
  for (int f = 0; f < n; ++f) pelvis.push_back(Eigen::Vector3d(0, -0.1, 3.5 - 0.02 * f));
  std::vector<SegmentAngles> angles(n, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  TrackerOptions o;
  o.per_frame_root_scale = true;
  std::vector<TrackedFrame> frames;
  RunTracker(seq, o, &frames);
  // Walking 0.3 m toward the camera from 3.5 m: the scale drops ~8.6%.
  const double ratio = frames.back().lifted.root_scale / frames.front().lifted.root_scale;
  EXPECT_NEAR(ratio, 3.2 / 3.48, 0.02);
}

TEST(TrackerTest, MetadataJsonHasArraysPerFrame) {
  std::vector<Eigen::Vector3d> pelvis(3, Eigen::Vector3d(0, -0.1, 3.5));
  std::vector<SegmentAngles> angles(3, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  std::vector<TrackedFrame> frames;
  RunTracker(seq, TrackerOptions(), &frames);
  const nlohmann::json j = TrackingMetadataJson(frames);
  ASSERT_EQ(j["match_distance"].size(), 2u);
  ASSERT_EQ(j["match_distance"][0].size(), static_cast<size_t>(kNumJoints));
  ASSERT_EQ(j["poor"][1].size(), static_cast<size_t>(kNumJoints));
  EXPECT_EQ(j["joints"][5], "right_wrist");
}

TEST(TrackerTest, RejectsAFrameOfAnotherSize) {
  const StickFigureSequence seq = Render({Eigen::Vector3d(0, -0.1, 3.5)}, {BasePose()});
  Tracker tracker(seq.frames[0], seq.init, seq.camera);
  EXPECT_THROW(tracker.Track(cv::Mat(240, 320, CV_8UC3), 1), InputError);
}

}  // namespace
}  // namespace monocap
