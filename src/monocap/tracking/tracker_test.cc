#include "monocap/tracking/tracker.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "monocap/io/init_io.h"
#include "monocap/io/poses_io.h"

#include "monocap/tracking/stick_figure.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SegmentAngles BasePose() { return StickFigureBasePose(); }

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
  o = TrackerOptions();
  o.temporal_weight = -0.5;
  EXPECT_NE(o.Check().find("temporal_weight"), std::string::npos);
  o = TrackerOptions();
  o.temporal_static_threshold = std::nan("");
  EXPECT_NE(o.Check().find("temporal_static_threshold"), std::string::npos);
  o = TrackerOptions();
  o.histogram_weight = o.pixel_weight = o.temporal_weight = 0;
  EXPECT_NE(o.Check().find("all 0"), std::string::npos);
  o.temporal_weight = 0.5;  // the temporal term alone is a matcher
  EXPECT_EQ(o.Check(), "");
  o = TrackerOptions();
  o.girdle_twists = -1;
  EXPECT_NE(o.Check().find("girdle_twists"), std::string::npos);
  o = TrackerOptions();
  o.girdle_twist_step_deg = 0;
  EXPECT_NE(o.Check().find("girdle_twist_step_deg"), std::string::npos);
  o = TrackerOptions();
  o.root_body_radius_px = 41;
  EXPECT_NE(o.Check().find("root_body_radius_px"), std::string::npos);
  o = TrackerOptions();
  o.root_template_weight = -1;
  EXPECT_NE(o.Check().find("root_template_weight"), std::string::npos);
  o = TrackerOptions();
  o.foreshortening_weight = -1;
  EXPECT_NE(o.Check().find("foreshortening_weight"), std::string::npos);
  o = TrackerOptions();
  for (double bad : {1.0, -0.1, std::nan("")}) {
    o.foreshortening_free = bad;
    EXPECT_NE(o.Check().find("foreshortening_free"), std::string::npos) << bad;
  }
  o = TrackerOptions();
  EXPECT_EQ(o.root_scale_tracking, RootScaleTracking::kConstant);
  o.root_scale_tracking = RootScaleTracking::kTemplateAndBody;
  EXPECT_EQ(o.Check(), "");
  o.root_body_scale_dead_zone = o.root_body_scale_step;
  EXPECT_NE(o.Check().find("root_body_scale_dead_zone"), std::string::npos);
  for (double bad : {0.0, 0.2, std::nan("")}) {
    o = TrackerOptions();
    o.root_scale_tracking = RootScaleTracking::kTemplateAndBody;
    o.root_body_scale_step = bad;
    o.root_body_scale_dead_zone = 0;
    EXPECT_NE(o.Check().find("root_body_scale_step must"), std::string::npos) << bad;
  }
  // The template's cue needs the last size and one on each side.
  for (const std::vector<double>& steps : std::vector<std::vector<double>>{
           {1.0}, {0.98, 1.02}, {1.0, 1.02}, {0.97, 0.98, 1.0}}) {
    o = TrackerOptions();
    o.root_scale_tracking = RootScaleTracking::kTemplateAndBody;
    o.root_scale_steps = steps;
    EXPECT_NE(o.Check().find("root_scale_steps"), std::string::npos) << steps.size();
  }
  o = TrackerOptions();
  o.root_scale_tracking = RootScaleTracking::kTemplate;
  o.root_scale_steps.clear();
  EXPECT_NE(o.Check().find("root_scale_steps"), std::string::npos);
  o = TrackerOptions::Paper();
  EXPECT_EQ(o.root_scale_tracking, RootScaleTracking::kConstant);
  EXPECT_EQ(o.Check(), "");
  o.root_scale_tracking = RootScaleTracking::kTemplateAndBody;
  EXPECT_NE(o.Check().find("combined matcher"), std::string::npos);
  EXPECT_EQ(RootScaleTrackingFromName("body"), RootScaleTracking::kTemplateAndBody);
  EXPECT_EQ(RootScaleTrackingName(RootScaleTracking::kTemplate), "per-frame");
  EXPECT_THROW(RootScaleTrackingFromName("sideways"), InputError);
  EXPECT_FALSE(TrackerOptions::Paper().rigid_pelvis);
  EXPECT_EQ(TrackerOptions::Paper().root_body_radius_px, 0.0);
  EXPECT_EQ(TrackerOptions::Paper().foreshortening_weight, 0.0);
  EXPECT_EQ(MatcherFromName("paper"), MatcherKind::kPaper);
  EXPECT_EQ(MatcherFromName("combined"), MatcherKind::kCombined);
  EXPECT_THROW(MatcherFromName("magic"), InputError);
}

TEST(TrackerTest, InitialFrameIsTheMarks) {
  const StickFigureSequence seq = Render({Eigen::Vector3d(0, 0.04, 3.5)}, {BasePose()});
  Tracker tracker(seq.frames[0], seq.init, seq.camera);
  const TrackedFrame& f = tracker.InitialFrame();
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_NEAR((f.lifted.joints[j].image - seq.init.joints[j]).norm(), 0, 1e-9);
    EXPECT_LT(f.tracks[j].match_distance, 1e-3) << JointName(j);
  }
  ASSERT_EQ(f.rectangles.size(), static_cast<size_t>(kNumSegments));
}

TEST(TrackerTest, StillBodyStaysPut) {
  std::vector<Eigen::Vector3d> pelvis(21, Eigen::Vector3d(0, 0.04, 3.5));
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
  std::vector<Eigen::Vector3d> pelvis(n, Eigen::Vector3d(0, 0.04, 3.5));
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

// The prior against segments pointing at the camera (foreshortening_weight,
// on by default). A uniform sleeve whose hand is the sleeve's colour matches
// as well folded toward the camera as at its length: turning in the image
// plane 3 degrees a frame, it folds (|dz| / L up to 0.68, the wrist 20 px
// off) without the prior and much less with it.
TEST(TrackerTest, ForeshorteningPriorKeepsAUniformSleeveAtLength) {
  const int n = 31;
  std::vector<Eigen::Vector3d> pelvis(n, Eigen::Vector3d(0, 0.04, 3.5));
  std::vector<SegmentAngles> angles(n, BasePose());
  for (int f = 0; f < n; ++f) angles[f][kRightLowerArm].alpha = -3.0 * f * kDeg;
  StickFigureStyle style = StickFigureStyle::Default();
  style.texture_contrast = 0;
  style.hand_colour = style.colour[kRightLowerArm];
  const StickFigureSequence seq =
      MakeStickFigureSequence(pelvis, angles, Skeleton().WithHeightMetres(1.75),
                              Camera::FromFocalPx(640, 480, 850), style);
  const Skeleton skeleton = Tracker(seq.frames[0], seq.init, seq.camera).skeleton();
  auto worst_fold = [&](const std::vector<TrackedFrame>& frames) {
    double m = 0;
    for (const TrackedFrame& f : frames)
      m = std::max(m, std::abs(f.lifted.joints[kRightWrist].dz) / skeleton.Length(kRightLowerArm));
    return m;
  };
  TrackerOptions off;
  off.foreshortening_weight = 0;
  std::vector<TrackedFrame> free_frames, prior_frames;
  const Errors e_off = RunTracker(seq, off, &free_frames);
  const Errors e_on = RunTracker(seq, TrackerOptions(), &prior_frames);
  EXPECT_GT(worst_fold(free_frames), 0.6);
  EXPECT_GT(e_off.max_per_joint[kRightWrist], 14.0) << Report(e_off);
  EXPECT_LT(worst_fold(prior_frames), worst_fold(free_frames) - 0.08);
  EXPECT_LT(e_on.max_per_joint[kRightWrist], 0.5 * e_off.max_per_joint[kRightWrist]) << Report(e_on);
}

// Where the image shows a segment turning toward the camera, the prior does
// not hold it back: the right forearm, textured, turns out of the image
// plane 3 degrees a frame to 60 (|dz| / L = 0.87) and is followed with the
// prior as without it.
TEST(TrackerTest, ForeshorteningPriorFollowsASegmentSeenTurningToTheCamera) {
  const int n = 21;
  std::vector<Eigen::Vector3d> pelvis(n, Eigen::Vector3d(0, 0.04, 3.5));
  std::vector<SegmentAngles> angles(n, BasePose());
  for (int f = 0; f < n; ++f) angles[f][kRightLowerArm].gamma = 3.0 * f * kDeg;
  const StickFigureSequence seq = Render(pelvis, angles);
  const double l0 = (seq.truth[0][kRightWrist] - seq.truth[0][kRightElbow]).norm();
  const double l1 = (seq.truth[n - 1][kRightWrist] - seq.truth[n - 1][kRightElbow]).norm();
  ASSERT_NEAR(l1 / l0, std::cos(60 * kDeg), 0.03) << "the forearm turns out of the image plane";
  const Skeleton skeleton = Tracker(seq.frames[0], seq.init, seq.camera).skeleton();
  TrackerOptions off;
  off.foreshortening_weight = 0;
  for (const TrackerOptions& o : {off, TrackerOptions()}) {
    std::vector<TrackedFrame> frames;
    const Errors e = RunTracker(seq, o, &frames);
    EXPECT_LE(e.max_per_joint[kRightWrist], 6.0) << o.foreshortening_weight << ": " << Report(e);
    EXPECT_GT(std::abs(frames.back().lifted.joints[kRightWrist].dz) / skeleton.Length(kRightLowerArm),
              0.75)
        << o.foreshortening_weight;
  }
}

TEST(TrackerTest, PaperMatcherRunsOnTheRotation) {
  // The paper's histogram-only matcher: it runs and stays near the arm; its
  // weak localisation along a segment is why the combined matcher exists
  // (docs/tracking.md has the measured comparison).
  const int n = 11;
  std::vector<Eigen::Vector3d> pelvis(n, Eigen::Vector3d(0, 0.04, 3.5));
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
  for (int f = 0; f < n; ++f) pelvis.push_back(Eigen::Vector3d(0.012 * f, 0.04 - 0.003 * f, 3.5));
  std::vector<SegmentAngles> angles(n, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  // ~3 px per frame to the right, 0.7 px up.
  EXPECT_GT((seq.truth.back()[kPelvis] - seq.truth.front()[kPelvis]).norm(), 50);
  TrackerOptions o;
  std::vector<TrackedFrame> frames;
  const Errors e = RunTracker(seq, o, &frames);
  EXPECT_LE(e.max_per_joint[kPelvis], 1.0) << Report(e);
  EXPECT_LE(e.max_px, 5.0) << Report(e);
  EXPECT_LE(e.mean_px, 2.0) << Report(e);
  EXPECT_NEAR(frames.back().lifted.root_scale, frames.front().lifted.root_scale, 1e-12);
}

// The figure walks to the right edge and stops with its pelvis 16 px from
// it, the root's template partly outside the image: the template is still
// matched (the window padded at the border), and the root does not carry
// on at its last velocity once it stops.
TEST(TrackerTest, RootAtTheImageBorderIsMatchedAndStops) {
  std::vector<Eigen::Vector3d> pelvis;
  for (int f = 0; f <= 16; ++f) pelvis.push_back(Eigen::Vector3d(0.85 + 0.025 * f, 0.04, 3.5));
  for (int f = 0; f < 12; ++f) pelvis.push_back(pelvis.back());
  std::vector<SegmentAngles> angles(pelvis.size(), BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  ASSERT_GT(seq.truth.back()[kPelvis].x(), 620);
  ASSERT_LT(seq.truth.back()[kPelvis].x(), 630);
  std::vector<TrackedFrame> frames;
  RunTracker(seq, TrackerOptions{}, &frames);
  for (size_t f = 0; f < frames.size(); ++f)
    EXPECT_LE((frames[f].lifted.joints[kPelvis].image - seq.truth[f + 1][kPelvis]).norm(), 2.0)
        << "frame " << f + 1;
}

// The root refined by the body (root_body_radius_px): on frames 5-8 the
// belt and belly (the root template's region, from 40 px above the pelvis
// to 10 px below it) are covered by noise while the figure moves 2 px a
// frame. The template's match there is anywhere in its window and its
// adaptive half takes in the noise: alone, the root stays off after the
// noise has gone. Refined by the torso and hips (the model's pixels, not
// the last patch), it is back on the body on the first clean frame.
TEST(TrackerTest, RootIsRefinedByTheTorsoAndHips) {
  const int n = 12;
  std::vector<Eigen::Vector3d> pelvis;
  for (int f = 0; f < n; ++f) pelvis.push_back(Eigen::Vector3d(0.0082 * f, 0.04, 3.5));
  std::vector<SegmentAngles> angles(n, BasePose());
  StickFigureSequence seq = Render(pelvis, angles);
  ASSERT_NEAR(seq.truth[1][kPelvis].x() - seq.truth[0][kPelvis].x(), 2.0, 0.1);
  cv::RNG rng(5);
  for (int f = 5; f <= 8; ++f) {
    const Eigen::Vector2d p = seq.truth[f][kPelvis];
    const double half = 0.6 * (seq.truth[f][kLeftHip] - seq.truth[f][kRightHip]).norm();
    const cv::Rect r(static_cast<int>(p.x() - half), static_cast<int>(p.y() - 40),
                     static_cast<int>(2 * half), 50);
    cv::Mat noise(r.size(), CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
    noise.copyTo(seq.frames[f](r));
  }
  TrackerOptions o;
  ASSERT_EQ(o.root_body_radius_px, 6.0);
  auto root_errors = [&](const TrackerOptions& options) {
    std::vector<TrackedFrame> frames;
    RunTracker(seq, options, &frames);
    std::vector<double> e;
    for (size_t f = 0; f < frames.size(); ++f)
      e.push_back((frames[f].lifted.joints[kPelvis].image - seq.truth[f + 1][kPelvis]).norm());
    return e;  // e[f - 1] for frame f
  };
  const std::vector<double> refined = root_errors(o);
  TrackerOptions template_only = o;
  template_only.root_body_radius_px = 0;
  const std::vector<double> alone = root_errors(template_only);
  for (int f = 1; f < n; ++f) {
    const bool noisy = f >= 5 && f <= 8;
    EXPECT_LE(refined[f - 1], noisy ? 10.0 : 1.0) << "frame " << f;
    if (f > 8) EXPECT_GE(alone[f - 1], 5.0) << "frame " << f << ": the template alone recovers";
  }
}

// The figure walks out of the image on the right (its pelvis 100 px beyond
// the edge) and back: the root waits at the border, never more than half
// its template outside, and follows the figure again when it returns.
TEST(TrackerTest, RootLeavingTheImageResumesWhenTheBodyReturns) {
  std::vector<Eigen::Vector3d> pelvis;
  for (int f = 0; f <= 36; ++f) pelvis.push_back(Eigen::Vector3d(0.85 + 0.025 * f, 0.04, 3.5));
  for (int f = 1; f <= 36; ++f) pelvis.push_back(Eigen::Vector3d(1.75 - 0.025 * f, 0.04, 3.5));
  std::vector<SegmentAngles> angles(pelvis.size(), BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  ASSERT_GT(seq.truth[36][kPelvis].x(), 730);
  std::vector<TrackedFrame> frames;
  RunTracker(seq, TrackerOptions{}, &frames);
  for (size_t f = 0; f < frames.size(); ++f) {
    const double x = frames[f].lifted.joints[kPelvis].image.x();
    EXPECT_LT(x, 700) << "frame " << f + 1 << ": the root left the image";
    // Back with the whole template inside (its pelvis 80 px from the edge).
    if (f + 1 > 36 && seq.truth[f + 1][kPelvis].x() < 560)
      EXPECT_LE((frames[f].lifted.joints[kPelvis].image - seq.truth[f + 1][kPelvis]).norm(), 2.0)
          << "frame " << f + 1;
  }
}

TEST(TrackerTest, ExhaustiveAndFastAgree) {
  const int n = 16;
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<SegmentAngles> angles;
  for (int f = 0; f < n; ++f) {
    pelvis.push_back(Eigen::Vector3d(0.006 * f, 0.04, 3.5));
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
  // The fast search may settle in a neighbouring basin now and then (a
  // wrist turning 3 degrees per frame); it must stay on the limb.
  EXPECT_LE(ee.max_px, 8.0) << Report(ee);
  EXPECT_LE(ef.max_px, 16.0) << Report(ef);
}

TEST(TrackerTest, OrthographicModelRuns) {
  std::vector<Eigen::Vector3d> pelvis(6, Eigen::Vector3d(0, 0.04, 3.5));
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
  for (int f = 0; f < n; ++f) pelvis.push_back(Eigen::Vector3d(0, 0.04, 3.5 - 0.02 * f));
  std::vector<SegmentAngles> angles(n, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  TrackerOptions o;
  o.root_scale_tracking = RootScaleTracking::kTemplate;
  std::vector<TrackedFrame> frames;
  RunTracker(seq, o, &frames);
  // Walking 0.3 m toward the camera from 3.5 m: the scale drops ~8.6%.
  const double ratio = frames.back().lifted.root_scale / frames.front().lifted.root_scale;
  EXPECT_NEAR(ratio, 3.2 / 3.48, 0.02);
}

// A person walking toward the camera, 4 cm a frame from 3.5 m (the scale
// factor falls 1.1-1.3% a frame): the root's scale follows where both cues
// agree; the paper's constant root does not.
TEST(TrackerTest, RootScaleFromBodyFollowsAWalkTowardTheCamera) {
  const int n = 16;
  std::vector<Eigen::Vector3d> pelvis;
  for (int f = 0; f < n; ++f) pelvis.push_back(Eigen::Vector3d(0, 0.04, 3.5 - 0.04 * f));
  std::vector<SegmentAngles> angles(n, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  const double truth = pelvis.back().z() / pelvis.front().z();  // 0.829
  TrackerOptions o;
  o.root_scale_tracking = RootScaleTracking::kTemplateAndBody;
  const double s0 = Tracker(seq.frames[0], seq.init, seq.camera, o).InitialFrame().lifted.root_scale;
  std::vector<TrackedFrame> frames;
  const Errors body = RunTracker(seq, o, &frames);
  const double ratio = frames.back().lifted.root_scale / s0;
  // It follows with a lag (a frame's change is taken only past the dead
  // zone, by the smaller cue): at least two thirds of the truth's 17%
  // change, and not beyond it.
  EXPECT_GT(1 - ratio, (2.0 / 3.0) * (1 - truth)) << ratio << " against " << truth;
  EXPECT_GT(ratio, truth - 0.02);
  std::vector<TrackedFrame> constant_frames;
  const Errors constant = RunTracker(seq, TrackerOptions(), &constant_frames);  // constant
  EXPECT_EQ(constant_frames.back().lifted.root_scale, s0);
  // The figure grows 20%: with the scale followed, the joints stay closer.
  EXPECT_LT(body.mean_px, constant.mean_px) << "body " << Report(body) << "\nconstant "
                                            << Report(constant);
}

// A still body: neither cue moves past the dead zone, so the scale factor
// stays the first frame's exactly and the joints stay put.
TEST(TrackerTest, RootScaleFromBodyKeepsAStillBodysScale) {
  std::vector<Eigen::Vector3d> pelvis(21, Eigen::Vector3d(0, 0.04, 3.5));
  std::vector<SegmentAngles> angles(21, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  for (ProjectionModel model : {ProjectionModel::kPerspective, ProjectionModel::kScaledOrthographic}) {
    TrackerOptions o;
    o.root_scale_tracking = RootScaleTracking::kTemplateAndBody;
    o.model = model;
    const double s0 =
        Tracker(seq.frames[0], seq.init, seq.camera, o).InitialFrame().lifted.root_scale;
    std::vector<TrackedFrame> frames;
    const Errors e = RunTracker(seq, o, &frames);
    EXPECT_LE(e.max_px, 1.0) << Report(e);
    for (const TrackedFrame& f : frames) EXPECT_EQ(f.lifted.root_scale, s0);
  }
}

TEST(TrackerTest, MetadataJsonHasArraysPerFrame) {
  std::vector<Eigen::Vector3d> pelvis(3, Eigen::Vector3d(0, 0.04, 3.5));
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

// The hips turn down under the pelvis while the thighs keep their direction
// in the image (as mocap renders do in their lead-in: the initialisation
// pose has level hips, a motion capture skeleton's hip joints lie well
// below its root). The default search looks both where each thigh turns
// with its hip (the paper's centre) and where it keeps its last direction,
// and finds the hips through their thighs.
TEST(TrackerTest, FollowsHipsTurningUnderThePelvis) {
  const int n = 26;
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<SegmentAngles> angles;
  for (int f = 0; f < n; ++f) {
    pelvis.push_back(Eigen::Vector3d(0, 0.04, 3.5));
    SegmentAngles a = BasePose();
    const double turn = 2.0 * f * kDeg;  // 50 degrees at the end
    a[kRightHipSegment].alpha = turn;
    a[kRightThigh].alpha -= turn;
    a[kLeftHipSegment].alpha = -turn;
    a[kLeftThigh].alpha += turn;
    angles.push_back(a);
  }
  const StickFigureSequence seq = Render(pelvis, angles);
  // The hips drop well below the pelvis; the knees move less.
  ASSERT_GT(seq.truth.back()[kRightHip].y() - seq.truth.back()[kPelvis].y(), 15) << "hip turn sign";
  // The root's template is kept above the turning hips (this figure's hip
  // rectangles are drawn rigidly with the hip bones, unlike a clothed body).
  TrackerOptions o;
  o.root_template_raise = 0.6;
  o.root_template_height = 0.7;
  // Each hip on its own: the girdle bends here (both hips drop from level),
  // which a rigid pelvis cannot follow.
  o.rigid_pelvis = false;
  for (const bool through_thighs : {false, true}) {
    SCOPED_TRACE(through_thighs ? "hips through their thighs" : "default hips");
    o.hip_segment_weight = through_thighs ? 0.0 : 1.0;
    o.hip_child_weight = through_thighs ? 1.0 : 0.5;
    const Errors e = RunTracker(seq, o);
    for (int j : {kRightHip, kLeftHip})
      EXPECT_LE(e.max_per_joint[j], 4.0) << JointName(j) << ": " << Report(e);
    // The legs follow their hips: the knees within 9 px on every frame, the
    // ankles (the end of the chain, under the feet's extension) within 12.
    for (int j : {kRightKnee, kLeftKnee})
      EXPECT_LE(e.max_per_joint[j], 9.0) << JointName(j) << ": " << Report(e);
    for (int j : {kRightAnkle, kLeftAnkle})
      EXPECT_LE(e.max_per_joint[j], 12.0) << JointName(j) << ": " << Report(e);
    EXPECT_LE(e.mean_px, 2.5) << Report(e);
  }
}

// The two search windows (SearchCentre::kBoth): the hips turn down 4
// degrees a frame while the thighs keep their direction, so each knee moves
// only with its hip (about 1 px a frame: the smallest search radius) while
// the paper's centre, turning the thigh with its hip, predicts it 7 px
// off. The camera-frame prediction is exact for the thighs here.
TEST(TrackerTest, SearchWindowsFollowAParentTurningUnderAStillDirection) {
  const int n = 14;
  std::vector<Eigen::Vector3d> pelvis(n, Eigen::Vector3d(0, 0.04, 3.5));
  std::vector<SegmentAngles> angles;
  for (int f = 0; f < n; ++f) {
    SegmentAngles a = BasePose();
    const double turn = 4.0 * f * kDeg;
    a[kRightHipSegment].alpha = turn;
    a[kRightThigh].alpha -= turn;
    a[kLeftHipSegment].alpha = -turn;
    a[kLeftThigh].alpha += turn;
    angles.push_back(a);
  }
  const StickFigureSequence seq = Render(pelvis, angles);
  auto knees = [&](SearchCentre c) {
    TrackerOptions o;
    o.root_template_raise = 0.6;
    o.root_template_height = 0.7;
    o.rigid_pelvis = false;  // the hips turn apart: the girdle bends here
    o.search_centre = c;
    const Errors e = RunTracker(seq, o);
    return std::max(e.max_per_joint[kRightKnee], e.max_per_joint[kLeftKnee]);
  };
  const double both = knees(SearchCentre::kBoth), world = knees(SearchCentre::kWorld),
               relative = knees(SearchCentre::kRelative);
  std::printf("knees, max error: both windows %.1f px, camera-frame centre %.1f, paper's %.1f\n",
              both, world, relative);
  EXPECT_LE(both, 6.0);
  EXPECT_LE(world, 6.0);
  EXPECT_GT(relative, both + 3.0);  // 12 px when written
}

TEST(TrackerTest, RejectsAFrameOfAnotherSize) {
  const StickFigureSequence seq = Render({Eigen::Vector3d(0, 0.04, 3.5)}, {BasePose()});
  Tracker tracker(seq.frames[0], seq.init, seq.camera);
  EXPECT_THROW(tracker.Track(cv::Mat(240, 320, CV_8UC3), 1), InputError);
}

}  // namespace
}  // namespace monocap

namespace monocap {
namespace {

// n frames of a still figure whose girdle rolls 2 degrees a frame in the
// image plane, its hips `drop` radians below the line through the pelvis
// and its thighs keeping their direction.
StickFigureSequence RollingGirdle(int n, double drop) {
  std::vector<Eigen::Vector3d> pelvis(n, Eigen::Vector3d(0, 0.04, 3.5));
  std::vector<SegmentAngles> angles;
  for (int f = 0; f < n; ++f) {
    const double roll = 2.0 * f * kDeg;
    SegmentAngles a = BasePose();
    a[kRightHipSegment].alpha = drop + roll;
    a[kRightThigh].alpha -= drop + roll;
    a[kLeftHipSegment].alpha = -drop + roll;
    a[kLeftThigh].alpha -= -drop + roll;
    angles.push_back(a);
  }
  return Render(pelvis, angles);
}

// The rigid pelvis (the default) keeps the marked frame's girdle. Here the
// hips lie 30 degrees below the pelvis, as a motion capture skeleton's do,
// and the whole girdle rolls 2 degrees a frame in the image plane, the
// thighs keeping their direction. Mirroring one hip through the pelvis (the
// rigid pelvis before session 13) would put the other above it.
TEST(TrackerTest, RigidPelvisKeepsTheMarkedGirdle) {
  const StickFigureSequence seq = RollingGirdle(12, 30 * kDeg);
  ASSERT_GT(seq.truth[0][kLeftHip].y() - seq.truth[0][kPelvis].y(), 5) << "hips below the pelvis";
  TrackerOptions o;
  o.root_template_raise = 0.6;
  o.root_template_height = 0.7;
  ASSERT_TRUE(o.rigid_pelvis);
  std::vector<TrackedFrame> frames;
  const Errors e = RunTracker(seq, o, &frames);
  const Tracker tracker(seq.frames[0], seq.init, seq.camera, o);
  const auto& J0 = tracker.InitialFrame().lifted.joints;
  const Eigen::Vector3d r0 = J0[kRightHip].camera - J0[kPelvis].camera;
  const Eigen::Vector3d l0 = J0[kLeftHip].camera - J0[kPelvis].camera;
  const double cos0 = r0.dot(l0) / (r0.norm() * l0.norm());
  EXPECT_LT(cos0, 0.7) << "the marked girdle is a V";
  EXPECT_GT(cos0, -0.7) << "the marked girdle is a V";
  const double left_length = tracker.skeleton().Length(kLeftHipSegment);
  for (const TrackedFrame& f : frames) {
    const auto& J = f.lifted.joints;
    const Eigen::Vector3d r = J[kRightHip].camera - J[kPelvis].camera;
    const Eigen::Vector3d l = J[kLeftHip].camera - J[kPelvis].camera;
    EXPECT_NEAR(r.dot(l) / (r.norm() * l.norm()), cos0, 1e-9) << "frame " << (&f - frames.data() + 1);
    EXPECT_NEAR(l.norm(), left_length, 1e-9);
    EXPECT_EQ(J[kLeftHip].rule, "rigid pelvis (the marked frame's girdle)");
  }
  for (int j : {kRightHip, kLeftHip})
    EXPECT_LE(e.max_per_joint[j], 2.5) << JointName(j) << ": " << Report(e);
  EXPECT_LE(e.mean_px, 1.5) << Report(e);
}

// With `rigid_pelvis` off each hip is searched on its own: the same rolling
// girdle is followed too, and nothing ties the left hip to the right one.
TEST(TrackerTest, FreePelvisSearchesEachHip) {
  const StickFigureSequence seq = RollingGirdle(12, 0.0);
  TrackerOptions o;
  o.rigid_pelvis = false;
  std::vector<TrackedFrame> frames;
  const Errors e = RunTracker(seq, o, &frames);
  for (const TrackedFrame& f : frames) {
    EXPECT_NE(f.lifted.joints[kLeftHip].rule, "rigid pelvis (the marked frame's girdle)");
    EXPECT_GT(f.tracks[kLeftHip].candidates, 0);
  }
  for (int j : {kRightHip, kLeftHip})
    EXPECT_LE(e.max_per_joint[j], 2.5) << JointName(j) << ": " << Report(e);
}

TEST(TrackerTest, BackgroundModelIsTheFirstFrameOutsideTheBody) {
  std::vector<Eigen::Vector3d> pelvis(4, Eigen::Vector3d(0, 0.04, 3.5));
  std::vector<SegmentAngles> angles(4, BasePose());
  const StickFigureSequence seq = Render(pelvis, angles);
  TrackerOptions o;
  o.online_background = true;
  Tracker tracker(seq.frames[0], seq.init, seq.camera, o);
  ASSERT_FALSE(tracker.background().empty());
  const cv::Mat& known = tracker.background_known();
  // The pelvis is inside the body (unknown), an image corner is known.
  const Eigen::Vector2d p = seq.init.joints[kPelvis];
  EXPECT_EQ(known.at<uint8_t>(static_cast<int>(p.y()), static_cast<int>(p.x())), 0);
  EXPECT_EQ(known.at<uint8_t>(2, 2), 255);
  double err = 0;
  for (int f = 1; f < 4; ++f) {
    const TrackedFrame t = tracker.Track(seq.frames[f], f);
    for (int j = 0; j < kNumJoints; ++j) err = std::max(err, (t.lifted.joints[j].image - seq.truth[f][j]).norm());
  }
  EXPECT_LE(err, 1.0);
  EXPECT_THROW(tracker.SetBackground(cv::Mat(10, 10, CV_8UC3)), InputError);
}

TEST(TrackerTest, MedianBackground) {
  std::vector<cv::Mat> frames;
  for (int v : {10, 200, 30}) frames.push_back(cv::Mat(4, 5, CV_8UC3, cv::Scalar(v, v + 1, v + 2)));
  const cv::Mat m = MedianBackground(frames);
  EXPECT_EQ(m.at<cv::Vec3b>(3, 4), cv::Vec3b(30, 31, 32));
  frames.push_back(cv::Mat(3, 3, CV_8UC3));
  EXPECT_THROW(MedianBackground(frames), InputError);
  EXPECT_THROW(MedianBackground({}), InputError);
}

TEST(TrackCommandTest, TracksAnImageFolderAndWritesOutputs) {
  const int n = 8;
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<SegmentAngles> angles;
  for (int f = 0; f < n; ++f) {
    pelvis.push_back(Eigen::Vector3d(0.004 * f, 0.04, 3.5));
    SegmentAngles a = BasePose();
    a[kLeftLowerArm].alpha = 2.0 * f * kDeg;
    angles.push_back(a);
  }
  const StickFigureSequence seq = Render(pelvis, angles);
  const std::filesystem::path dir = testing::MakeTempDir("track_cli");
  const std::filesystem::path frames = dir / "frames";
  std::filesystem::create_directories(frames);
  for (int f = 0; f < n; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    ASSERT_TRUE(cv::imwrite((frames / name).string(), seq.frames[f]));
  }
  WriteInitFile(dir / "init.json", seq.init);
  const std::string common =
      frames.string() + " --init " + (dir / "init.json").string() + " --focal-px 850";
  std::string log;
  ASSERT_EQ(testing::RunCli("track " + common + " -o " + (dir / "out").string(), &log), 0) << log;
  for (const char* f : {"poses.json", "poses.csv", "motion.bvh", "overlay.mp4"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f << "\n" << log;
  const PosesFile poses = ReadPosesJson(dir / "out" / "poses.json");
  ASSERT_EQ(poses.frames.size(), static_cast<size_t>(n));
  EXPECT_TRUE(poses.metadata_json.value("complete", false));
  const nlohmann::json& tr = poses.metadata_json["tracking"];
  ASSERT_EQ(tr["match_distance"].size(), static_cast<size_t>(n));
  ASSERT_EQ(tr["search_radius"][1].size(), static_cast<size_t>(kNumJoints));
  ASSERT_EQ(tr["poor"][1].size(), static_cast<size_t>(kNumJoints));
  for (int f = 0; f < n; ++f)
    EXPECT_LT((poses.frames[f].joints[kLeftWrist].image - seq.truth[f][kLeftWrist]).norm(), 4.0);
  // The paper's matcher, the orthographic model, --max-frames.
  ASSERT_EQ(testing::RunCli("track " + common + " --matcher paper --model orthographic "
                            "--max-frames 3 --no-overlay -o " + (dir / "paper").string(), &log),
            0)
      << log;
  EXPECT_EQ(ReadPosesJson(dir / "paper" / "poses.json").frames.size(), 3u);
  EXPECT_FALSE(std::filesystem::exists(dir / "paper" / "overlay.mp4"));
  // User errors: exit code 3 (input), naming the problem.
  EXPECT_EQ(testing::RunCli("track " + common + " --matcher magic -o " + (dir / "x").string(), &log), 3);
  EXPECT_NE(log.find("magic"), std::string::npos) << log;
  EXPECT_EQ(testing::RunCli("track " + frames.string() + " --init " + (dir / "nope.json").string() +
                                " -o " + (dir / "y").string(), &log),
            3);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace monocap
