#include "monocap/tracking/ensemble_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "monocap/tracking/stick_figure.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A stick figure whose right forearm turns 2 degrees per frame in the image
// plane while the body drifts sideways.
StickFigureSequence TurningForearm(int n) {
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<SegmentAngles> angles;
  for (int f = 0; f < n; ++f) {
    pelvis.push_back(Eigen::Vector3d(0.003 * f, 0.04, 3.5));
    SegmentAngles a = StickFigureBasePose();
    a[kRightLowerArm].alpha = -2.0 * f * kDeg;
    angles.push_back(a);
  }
  return MakeStickFigureSequence(pelvis, angles, Skeleton().WithHeightMetres(1.75),
                                 Camera::FromFocalPx(640, 480, 850));
}

bool SameFrame(const TrackedFrame& a, const TrackedFrame& b) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (a.lifted.joints[j].image != b.lifted.joints[j].image) return false;
    if (a.lifted.joints[j].camera != b.lifted.joints[j].camera) return false;
    if (a.tracks[j].match_distance != b.tracks[j].match_distance) return false;
  }
  return true;
}

TEST(EnsembleTrackerTest, OptionsAreChecked) {
  EnsembleOptions o;
  EXPECT_EQ(o.Check(), "");
  o.members = 0;
  EXPECT_NE(o.Check().find("expected 1 or more"), std::string::npos) << o.Check();
  o.members = 10;
  EXPECT_NE(o.Check().find("at most 9"), std::string::npos) << o.Check();
  o.members = 2;
  EXPECT_NE(o.Check().find("equally far from their median"), std::string::npos) << o.Check();
  o.members = 3;
  o.pixel_budgets = {64, 96, 0};
  EXPECT_NE(o.Check().find("pixel budget 0"), std::string::npos) << o.Check();
  o = EnsembleOptions();
  o.num_threads = 0;
  EXPECT_FALSE(o.Check().empty());
  const StickFigureSequence seq = TurningForearm(2);
  EnsembleOptions bad;
  bad.members = 0;
  EXPECT_THROW(EnsembleTracker(seq.frames[0], seq.init, seq.camera, {}, {}, bad), InputError);
  // Budgets are used once each: a list that repeats the tracker's own has
  // too few for three members; the exhaustive search (budget 0) has none.
  EnsembleOptions repeats;
  repeats.members = 3;
  repeats.pixel_budgets = {96, 64, 96};
  EXPECT_THROW(EnsembleTracker(seq.frames[0], seq.init, seq.camera, {}, {}, repeats), InputError);
  repeats.pixel_budgets = {96, 64, 96, 128};
  EXPECT_EQ(EnsembleTracker(seq.frames[0], seq.init, seq.camera, {}, {}, repeats).PixelBudgets(),
            (std::vector<int>{64, 96, 128}));
  TrackerOptions exhaustive;
  exhaustive.pixel_budget = 0;
  EnsembleOptions three;
  three.members = 3;
  EXPECT_THROW(EnsembleTracker(seq.frames[0], seq.init, seq.camera, exhaustive, {}, three),
               InputError);
}

TEST(EnsembleTrackerTest, OneMemberIsTheTracker) {
  const int n = 12;
  const StickFigureSequence seq = TurningForearm(n);
  Tracker single(seq.frames[0], seq.init, seq.camera);
  EnsembleTracker ensemble(seq.frames[0], seq.init, seq.camera);
  ASSERT_EQ(ensemble.size(), 1);
  EXPECT_TRUE(SameFrame(ensemble.InitialFrame(), single.InitialFrame()));
  for (int f = 1; f < n; ++f) {
    EnsembleChoice c;
    const TrackedFrame a = ensemble.Track(seq.frames[f], f, &c);
    const TrackedFrame b = single.Track(seq.frames[f], f);
    EXPECT_TRUE(SameFrame(a, b)) << "frame " << f;
    EXPECT_EQ(c.chosen, 0);
    for (double s : c.spread_px) EXPECT_EQ(s, 0.0);
  }
  EXPECT_EQ(ensemble.summary().frames, single.summary().frames);
  EXPECT_EQ(ensemble.summary().poor_joints, single.summary().poor_joints);
  EXPECT_NEAR(ensemble.summary().mean_match_distance, single.summary().mean_match_distance, 1e-12);
  EXPECT_EQ(ensemble.summary().candidates, single.summary().candidates);
}

// Each returned frame is the frame of the member nearest the members'
// per-joint median: checked against standalone trackers with the members'
// budgets, combined here by the rule written out again.
class EnsembleMedianTest : public ::testing::TestWithParam<int> {};

TEST_P(EnsembleMedianTest, ReturnsTheMemberNearestTheMedian) {
  const int n = 16;
  const int K = GetParam();
  const StickFigureSequence seq = TurningForearm(n);
  EnsembleOptions eo;
  eo.members = K;
  eo.pixel_budgets = {64, 24, 400, 40};  // widely apart, so that the members differ
  TrackerOptions base;
  EnsembleTracker ensemble(seq.frames[0], seq.init, seq.camera, base, {}, eo);
  const std::vector<int> budgets(eo.pixel_budgets.begin(), eo.pixel_budgets.begin() + K);
  EXPECT_EQ(ensemble.PixelBudgets(), budgets);
  std::vector<Tracker> alone;
  for (int k = 0; k < K; ++k) {
    TrackerOptions o = base;
    o.pixel_budget = budgets[k];
    alone.emplace_back(seq.frames[0], seq.init, seq.camera, o);
  }
  int differing = 0, not_first = 0;
  double worst = 0;
  for (int f = 1; f < n; ++f) {
    std::vector<TrackedFrame> mine;
    for (Tracker& t : alone) mine.push_back(t.Track(seq.frames[f], f));
    EnsembleChoice c;
    const TrackedFrame got = ensemble.Track(seq.frames[f], f, &c);
    double best = std::numeric_limits<double>::infinity();
    int expect = -1;
    std::array<double, kNumJoints> spread{};
    for (int m = 0; m < K; ++m) {
      double sum = 0;
      for (int j = 0; j < kNumJoints; ++j) {
        std::vector<double> xs, ys;
        for (const TrackedFrame& t : mine) {
          xs.push_back(t.lifted.joints[j].image.x());
          ys.push_back(t.lifted.joints[j].image.y());
        }
        std::sort(xs.begin(), xs.end());
        std::sort(ys.begin(), ys.end());
        // Odd: the middle value; even: the mean of the middle two.
        const Eigen::Vector2d median =
            K % 2 ? Eigen::Vector2d(xs[K / 2], ys[K / 2])
                  : Eigen::Vector2d(0.5 * (xs[K / 2 - 1] + xs[K / 2]), 0.5 * (ys[K / 2 - 1] + ys[K / 2]));
        const double d = (mine[m].lifted.joints[j].image - median).norm();
        sum += d;
        spread[j] += d / K;
      }
      if (sum < best) best = sum, expect = m;
    }
    EXPECT_EQ(c.chosen, expect) << "frame " << f;
    not_first += expect != 0;
    EXPECT_TRUE(SameFrame(got, mine[expect])) << "frame " << f;
    for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(c.spread_px[j], spread[j], 1e-9);
    differing += *std::max_element(spread.begin(), spread.end()) > 0;
    for (int j = 0; j < kNumJoints; ++j)
      worst = std::max(worst, (got.lifted.joints[j].image - seq.truth[f][j]).norm());
  }
  EXPECT_GT(differing, 0) << "the members never differed: the test shows nothing";
  EXPECT_GT(not_first, 0) << "member 0 always chosen: the choice is not tested";
  // And it tracks: the turning forearm and the drifting body followed (the
  // worst joint on any frame: a left ankle at 5.1 px on one frame since the
  // rigid pelvis became the default, under 5 px before).
  EXPECT_LE(worst, 5.5);
  EXPECT_EQ(ensemble.summary().frames, n - 1);
}

INSTANTIATE_TEST_SUITE_P(OddAndEven, EnsembleMedianTest, ::testing::Values(3, 4));

}  // namespace
}  // namespace monocap
