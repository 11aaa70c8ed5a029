#include "monocap/lifting/sequence_lifter.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "monocap/kinematics/kinematics.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

struct Synthetic {
  KeypointSequence keypoints;
  std::vector<JointPositions> truth;
};

// A standing body; `pose(t)` sets angles per frame; pelvis at `pelvis(t)`.
template <typename PoseFn, typename PelvisFn>
Synthetic Make(const Skeleton& sk, const Camera& cam, int frames, PoseFn pose, PelvisFn pelvis) {
  Synthetic s;
  s.keypoints.width = cam.width;
  s.keypoints.height = cam.height;
  s.keypoints.fps = 30;
  for (int t = 0; t < frames; ++t) {
    const JointPositions p = ForwardKinematics(pelvis(t), pose(t), sk);
    KeypointFrame f;
    f.index = t;
    for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{cam.Project(p[j]), 1.0};
    s.keypoints.frames.push_back(f);
    s.truth.push_back(p);
  }
  return s;
}

SegmentAngles Stance() {
  SegmentAngles a{};
  a[kRightUpperArm].alpha = -0.15;
  a[kLeftUpperArm].alpha = 0.15;
  return a;
}

SequenceLiftOptions TruthRoot(const Synthetic& s, const Camera& cam) {
  SequenceLiftOptions o;
  o.root = RootDepthMode::kGiven;
  for (const auto& p : s.truth) o.given_root_scales.push_back(cam.ScaleAtDepth(p[kPelvis].z()));
  o.smoothing_2d.method = SmoothingMethod::kNone;
  o.noise_px = 0.05;  // the test's 2D is exact
  return o;
}

double WristError(const LiftResult& r, const Synthetic& s, int t) {
  return (r.frames[t].joints[kLeftWrist].camera - s.truth[t][kLeftWrist]).norm();
}

// An arm swinging through the plane perpendicular to its line of sight: the
// path must cross (keep its velocity) rather than take the mirrored bounce
// after the tangent point. It failed with acceleration_weight 1 (the rest
// prior's small asymmetry between a pose and its mirror, summed over the
// frames after the crossing, outweighed the saturating cost of the
// bounce's kink); the default is 3 since (docs/lifting.md).
TEST(SequenceLifter, SwingThroughTheImagePlaneKeepsItsSign) {
  // The left arm swings from forward (toward the camera) to backward,
  // passing through the plane parallel to the image at constant speed.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 60;
  const Synthetic s = Make(
      sk, cam, n,
      [&](int t) {
        SegmentAngles a = Stance();
        a[kLeftUpperArm].alpha = 0.3;
        // gamma about X (negative = forward for a hanging arm, kinematics.h):
        // from 45 deg forward to 45 deg backward.
        a[kLeftUpperArm].gamma = (-45.0 + 90.0 * t / (n - 1)) * std::numbers::pi / 180;
        return a;
      },
      [](int) { return Eigen::Vector3d(0, 0, 350); });
  SequenceLiftOptions o = TruthRoot(s, cam);
  const LiftResult dp = LiftSequenceRobust(s.keypoints, sk, cam, o);
  int wrong = 0;
  for (int t = 0; t < n; ++t) wrong += WristError(dp, s, t) > 1.0;
  EXPECT_EQ(wrong, 0) << "the sequence policy lost the sign at the crossing";
  // Frame-by-frame continuity is the baseline; it must not beat the sequence.
  o.signs = SequenceSignMode::kContinuity;
  const LiftResult cont = LiftSequenceRobust(s.keypoints, sk, cam, o);
  int cont_wrong = 0;
  for (int t = 0; t < n; ++t) cont_wrong += WristError(cont, s, t) > 1.0;
  EXPECT_GE(cont_wrong, wrong);
  // The wrist is followed on both sides of the crossing.
  EXPECT_LT(WristError(dp, s, 5), 1e-6);
  EXPECT_LT(WristError(dp, s, n - 5), 1e-6);
  EXPECT_EQ(dp.frames[5].joints[kLeftWrist].rule.rfind("dp:", 0), 0u);
}

TEST(SequenceLifter, BounceIsNotTakenForACrossing) {
  // The forearm comes toward the image-parallel plane, slows, and turns back
  // on the same side: dz never changes sign.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 60;
  const Synthetic s = Make(
      sk, cam, n,
      [&](int t) {
        SegmentAngles a = Stance();
        const double phase = (t - (n - 1) / 2.0) / ((n - 1) / 2.0);  // -1..1
        a[kLeftLowerArm].gamma = -(4.0 + 56.0 * phase * phase) * std::numbers::pi / 180;
        return a;
      },
      [](int) { return Eigen::Vector3d(0, 0, 350); });
  const LiftResult dp = LiftSequenceRobust(s.keypoints, sk, cam, TruthRoot(s, cam));
  for (int t = 0; t < n; ++t) {
    const double dz = dp.frames[t].joints[kLeftWrist].camera.z() -
                      dp.frames[t].joints[kLeftElbow].camera.z();
    EXPECT_LT(dz, 0.5) << "frame " << t << ": the wrist crossed to the far side";
  }
}

TEST(SequenceLifter, RootWalkingTowardTheCameraIsFollowed) {
  const Skeleton sk = Skeleton().WithHeightMetres(1.75);
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 90;
  const Synthetic s = Make(
      sk, cam, n,
      [&](int t) {
        SegmentAngles a = Stance();
        const double swing = 0.35 * std::sin(2 * std::numbers::pi * t / 30.0);
        a[kRightThigh].gamma = swing;
        a[kLeftThigh].gamma = -swing;
        a[kRightLeg].gamma = -0.3 * std::max(0.0, -std::sin(2 * std::numbers::pi * t / 30.0));
        a[kLeftLeg].gamma = -0.3 * std::max(0.0, std::sin(2 * std::numbers::pi * t / 30.0));
        return a;
      },
      [&](int t) { return Eigen::Vector3d(0.0, 0.1, 6.0 - 3.0 * t / (n - 1)); });
  SequenceLiftOptions o;
  o.smoothing_2d.method = SmoothingMethod::kNone;
  o.root_estimate.noise_px = 1.0;  // noise-free marking: no 3 px marking error
  SequenceLiftReport report;
  const LiftResult r = LiftSequenceRobust(s.keypoints, sk, cam, o, &report);
  ASSERT_EQ(report.root_scales.size(), static_cast<size_t>(n));
  for (int t = 0; t < n; t += 10) {
    const double z = r.frames[t].joints[kPelvis].camera.z();
    EXPECT_NEAR(z, s.truth[t][kPelvis].z(), 0.05 * s.truth[t][kPelvis].z()) << "frame " << t;
  }
  // A constant root (the paper) cannot follow it.
  o.root = RootDepthMode::kConstantFirstFrame;
  const LiftResult c = LiftSequenceRobust(s.keypoints, sk, cam, o);
  EXPECT_GT(std::abs(c.frames[n - 1].joints[kPelvis].camera.z() - s.truth[n - 1][kPelvis].z()), 1.0);
}

TEST(SequenceLifter, OnlineUsesBoundedLag) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 40;
  auto pose = [&](int t) {
    SegmentAngles a = Stance();
    a[kLeftLowerArm].gamma = (-50.0 + 100.0 * t / (n - 1)) * std::numbers::pi / 180;
    return a;
  };
  const Synthetic s = Make(sk, cam, n, pose, [](int) { return Eigen::Vector3d(0, 0, 350); });
  SequenceLiftOptions o = TruthRoot(s, cam);
  o.signs = SequenceSignMode::kOnline;
  o.online_lag = 5;
  const LiftResult full = LiftSequenceRobust(s.keypoints, sk, cam, o);
  // Changing frames beyond t + lag cannot change frame t's decision.
  Synthetic cut = s;
  cut.keypoints.frames.resize(20);
  SequenceLiftOptions oc = o;
  oc.given_root_scales.resize(20);
  const LiftResult part = LiftSequenceRobust(cut.keypoints, sk, cam, oc);
  for (int t = 0; t < 20 - 5; ++t)
    EXPECT_EQ(full.frames[t].joints[kLeftWrist].sign, part.frames[t].joints[kLeftWrist].sign)
        << "frame " << t;
  EXPECT_EQ(full.frames[3].joints[kLeftWrist].rule.rfind("online:", 0), 0u);
}

TEST(SequenceLifter, LengthsFromTheVideoNeverShorterThanSeen) {
  std::array<double, kNumSegments> lengths = DefaultRelativeLengths();
  lengths[kRightThigh] = lengths[kLeftThigh] = 34;
  const Skeleton performer(lengths);
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const Synthetic s = Make(
      performer, cam, 30,
      [&](int t) {
        SegmentAngles a = Stance();
        a[kRightThigh].gamma = 0.02 * t;  // thighs tilt away from parallel after frame 0
        a[kLeftThigh].gamma = 0.02 * t;
        return a;
      },
      [](int) { return Eigen::Vector3d(0, 0, 400); });
  const Skeleton est = EstimateLengthsFromSequence(s.keypoints, Skeleton(), 0.95);
  // Relative to the spine, the thigh is as long as its most parallel frame shows.
  const double ratio = est.Length(kRightThigh) / (est.Length(kLowerTorso) + est.Length(kUpperTorso));
  EXPECT_NEAR(ratio, 34.0 / 54.0, 0.02);
  EXPECT_NEAR(est.StandingHeight(), Skeleton().StandingHeight(), 1e-9);
}

// Forearms held in front of the body (the upper arms raised toward the
// camera) and swinging through the image-parallel plane: the root's scale factor sees it magnified by its
// nearness; lifting the sequence puts its joints at their own depths.
TEST(SequenceLifter, LengthsRefinedByLiftingUndoPerspective) {
  const Skeleton performer;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 120;
  const Synthetic s = Make(
      performer, cam, n,
      [&](int t) {
        SegmentAngles a = Stance();
        // Arms at the sides for 30 frames (every length seen at the root's
        // depth), then the upper arms raised toward the camera over 15.
        const double raise = std::clamp((t - 30) / 15.0, 0.0, 1.0);
        for (int seg : {kLeftUpperArm, kRightUpperArm})
          a[seg].gamma = -raise * std::numbers::pi / 2;
        // The forearms hang from the elbows and swing through the plane
        // parallel to the image, in front of the body.
        for (int seg : {kLeftLowerArm, kRightLowerArm})
          a[seg].gamma = raise * (std::numbers::pi / 2 + 0.6 * std::sin(0.11 * t));
        return a;
      },
      [](int) { return Eigen::Vector3d(0, 0, 300); });
  const Skeleton first = EstimateLengthsFromSequence(s.keypoints, performer);
  SequenceLiftOptions o;
  o.UseEstimatedLengths();
  EXPECT_NEAR(EstimateLengthsByLifting(s.keypoints, performer, cam, SequenceLiftOptions{})
                  .Length(kLeftLowerArm),
              RefineLengthsByLifting(s.keypoints, first, performer, cam, o).Length(kLeftLowerArm),
              1e-9);
  // Arms straight at the camera leave which way the body faces to the
  // image alone; with the true depth signs the lifted depths are right.
  o.signs = SequenceSignMode::kGiven;
  for (const JointPositions& p : s.truth) {
    std::array<int, kNumSegments> signs{};
    for (int seg = 0; seg < kNumSegments; ++seg)
      signs[seg] = p[ChildJoint(seg)].z() < p[ParentJointOfSegment(seg)].z() ? -1 : 1;
    o.given_signs.push_back(signs);
  }
  const Skeleton refined = RefineLengthsByLifting(s.keypoints, first, performer, cam, o);
  const double truth = performer.Length(kLeftLowerArm);
  const double before = first.Length(kLeftLowerArm) / truth - 1;
  const double after = refined.Length(kLeftLowerArm) / truth - 1;
  EXPECT_GT(before, 0.05) << "the forearm, nearer than the root, looks longer";
  EXPECT_LT(std::abs(after), 0.4 * before) << "after " << after;
  EXPECT_NEAR(refined.StandingHeight(), performer.StandingHeight(), 1e-9);
}

TEST(SequenceLifter, OnlineResultDependsOnlyOnItsLookahead) {
  // The whole online pipeline (smoothing, root estimate and refinement,
  // signs): frame t's 3D pose is fixed once t + LookaheadFrames() is seen.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 220;
  auto pose = [&](int t) {
    SegmentAngles a = Stance();
    a[kLeftLowerArm].gamma = 0.8 * std::sin(0.13 * t);
    a[kRightThigh].gamma = 0.4 * std::sin(0.2 * t);
    a[kLeftThigh].gamma = -0.4 * std::sin(0.2 * t);
    return a;
  };
  const Synthetic s =
      Make(sk, cam, n, pose, [](int t) { return Eigen::Vector3d(0, 0, 450 - 1.0 * t); });
  EXPECT_EQ(SequenceLiftOptions{}.LookaheadFrames(), -1);  // offline: the whole sequence
  // The refinement liftings at the online lag, and at a shorter one of their own.
  for (int refinement_lag : {-1, 2}) {
    SCOPED_TRACE("refinement lag " + std::to_string(refinement_lag));
    SequenceLiftOptions o = SequenceLiftOptions::Online(6);
    o.online_refinement_lag = refinement_lag;
    // The lean prior's window (its future half is look-ahead too), shorter
    // than the default so that the look-ahead fits the motion.
    o.torso_lean_half_window = 8;
    ASSERT_TRUE(o.UsesTorsoLeanPrior());
    const int lookahead = o.LookaheadFrames();
    ASSERT_GT(lookahead, 6);
    ASSERT_LT(lookahead, n - 20);
    const LiftResult full = LiftSequenceRobust(s.keypoints, sk, cam, o);
    Synthetic cut = s;
    const int m = n - 10;
    cut.keypoints.frames.resize(m);
    const LiftResult part = LiftSequenceRobust(cut.keypoints, sk, cam, o);
    for (int t = 0; t + lookahead < m; ++t)
      for (int j = 0; j < kNumJoints; ++j)
        ASSERT_NEAR((full.frames[t].joints[j].camera - part.frames[t].joints[j].camera).norm(),
                    0, 1e-9)
            << "frame " << t << " joint " << JointName(j);
    // ... and the cut does change frames near its end (the test can fail).
    double last = 0;
    for (int j = 0; j < kNumJoints; ++j)
      last = std::max(last, (full.frames[m - 1].joints[j].camera -
                             part.frames[m - 1].joints[j].camera).norm());
    EXPECT_GT(last, 1e-6);
  }
}

TEST(SequenceLifter, OnlineLookaheadCoversTheTorsoLeanWindow) {
  // The lean prior's reference is the previous lifting's median lean over
  // +- torso_lean_half_window frames: its future half is look-ahead, one
  // window per refinement. With a short sign lag, a torso that leans back
  // and forth and a long window, the contract still holds: cutting the
  // sequence changes no frame more than LookaheadFrames() before the cut.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 240;
  auto pose = [&](int t) {
    SegmentAngles a = Stance();
    a[kLowerTorso].gamma = 0.35 * std::sin(0.09 * t);
    a[kUpperTorso].gamma = 0.2 * std::sin(0.07 * t);
    a[kLeftLowerArm].gamma = 0.8 * std::sin(0.13 * t);
    return a;
  };
  const Synthetic s =
      Make(sk, cam, n, pose, [](int t) { return Eigen::Vector3d(0, 0, 450 - 0.5 * t); });
  SequenceLiftOptions o = SequenceLiftOptions::Online(1);
  o.online_refinement_lag = 1;
  o.torso_lean_half_window = 40;
  SequenceLiftOptions without = o;
  without.torso_lean_weight = 0;
  const int lookahead = o.LookaheadFrames();
  ASSERT_EQ(lookahead - without.LookaheadFrames(), o.root_estimate.refinements * 40);
  ASSERT_LT(lookahead, n - 40);
  const LiftResult full = LiftSequenceRobust(s.keypoints, sk, cam, o);
  Synthetic cut = s;
  const int m = n - 30;
  cut.keypoints.frames.resize(m);
  const LiftResult part = LiftSequenceRobust(cut.keypoints, sk, cam, o);
  for (int t = 0; t + lookahead < m; ++t)
    for (int j = 0; j < kNumJoints; ++j)
      ASSERT_NEAR((full.frames[t].joints[j].camera - part.frames[t].joints[j].camera).norm(), 0,
                  1e-9)
          << "frame " << t << " joint " << JointName(j);
}

// A long, varied motion for the chunking tests: arms and legs swinging at
// different rates (so signs change often), the body turning, the pelvis
// walking toward and away from the camera, and 1 px of deterministic noise.
Synthetic LongMotion(const Skeleton& sk, const Camera& cam, int n) {
  Synthetic s = Make(
      sk, cam, n,
      [&](int t) {
        SegmentAngles a = Stance();
        a[kLowerTorso].beta = 0.6 * std::sin(0.011 * t);
        a[kLeftUpperArm].gamma = 0.9 * std::sin(0.07 * t);
        a[kRightUpperArm].gamma = -0.8 * std::sin(0.05 * t + 1);
        a[kLeftLowerArm].gamma = -0.6 - 0.5 * std::sin(0.09 * t);
        a[kRightThigh].gamma = 0.45 * std::sin(0.12 * t);
        a[kLeftThigh].gamma = -0.45 * std::sin(0.12 * t);
        a[kRightLeg].gamma = 0.3 + 0.3 * std::sin(0.12 * t + 0.5);
        return a;
      },
      [&](int t) { return Eigen::Vector3d(0.2 * std::sin(0.004 * t), 0, 400 + 80 * std::sin(0.006 * t)); });
  uint32_t state = 12345;
  auto noise = [&] {
    state = state * 1664525u + 1013904223u;
    return (static_cast<double>(state >> 8) / (1u << 24) - 0.5) * 2.0;  // [-1, 1) px
  };
  for (auto& f : s.keypoints.frames)
    for (auto& j : f.joints) j->px += Eigen::Vector2d(noise(), noise());
  return s;
}

std::vector<LiftedFrame> LiftInChunks(const Synthetic& s, const Skeleton& sk, const Camera& cam,
                                      const SequenceLiftOptions& o, LiftSummary* summary,
                                      SequenceLiftReport* report) {
  std::vector<LiftedFrame> frames;
  *summary = LiftSequenceInChunks(s.keypoints, sk, cam, o,
                                  [&](LiftedFrame&& f) { frames.push_back(std::move(f)); }, report);
  return frames;
}

TEST(SequenceLifter, ChunkedLiftingMatchesTheWholeSequence) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 1200;
  const Synthetic s = LongMotion(sk, cam, n);
  SequenceLiftOptions constant_root;
  constant_root.root = RootDepthMode::kConstantFirstFrame;
  for (SequenceLiftOptions o : {SequenceLiftOptions{}, constant_root, SequenceLiftOptions::Online()}) {
    SCOPED_TRACE(RootDepthModeName(o.root) + " " + SequenceSignModeName(o.signs));
    // A shorter lean window than the default's 90 frames keeps the chunks'
    // context (150 + 3 x 45 frames) and the test's time down; the context
    // still has to cover it.
    o.torso_lean_half_window = 45;
    SequenceLiftReport whole_report, chunk_report;
    const LiftResult whole = LiftSequenceRobust(s.keypoints, sk, cam, o, &whole_report);
    o.chunk_frames = 400;  // three chunks: two joins, one interior chunk
    o.chunk_margin_frames = 150;
    LiftSummary summary;
    const std::vector<LiftedFrame> chunked = LiftInChunks(s, sk, cam, o, &summary, &chunk_report);
    ASSERT_EQ(chunked.size(), whole.frames.size());
    int sign_changes = 0;
    double worst = 0;
    for (int t = 0; t < n; ++t) {
      ASSERT_EQ(chunked[t].index, whole.frames[t].index);
      for (int j = 0; j < kNumJoints; ++j) {
        const JointEstimate& a = whole.frames[t].joints[j];
        const JointEstimate& b = chunked[t].joints[j];
        ASSERT_EQ(a.sign, b.sign) << "frame " << t << " joint " << JointName(j);
        ASSERT_EQ(a.rule, b.rule) << "frame " << t << " joint " << JointName(j);
        worst = std::max(worst, (a.camera - b.camera).norm());
        if (t > 0) sign_changes += a.sign != whole.frames[t - 1].joints[j].sign;
      }
    }
    EXPECT_LT(worst, 1e-6);
    EXPECT_GT(sign_changes, 50);  // the signs do change: a real test of the chunks' joins
    EXPECT_EQ(summary.frames, whole.summary.frames);
    EXPECT_EQ(summary.clamped_joints, whole.summary.clamped_joints);
    EXPECT_EQ(summary.missing_joints, whole.summary.missing_joints);
    EXPECT_DOUBLE_EQ(summary.root_scale_first, whole.summary.root_scale_first);
    EXPECT_EQ(chunk_report.decisions, whole_report.decisions);
    EXPECT_EQ(chunk_report.decided_by_anatomy, whole_report.decided_by_anatomy);
    EXPECT_EQ(chunk_report.clamped, whole_report.clamped);
    ASSERT_EQ(chunk_report.root_scales.size(), whole_report.root_scales.size());
    for (int t = 0; t < n; ++t)
      ASSERT_NEAR(chunk_report.root_scales[t], whole_report.root_scales[t], 1e-12) << t;
  }
}

TEST(StreamingLifter, HandsOverTheChunkedLiftingsFramesAsSoonAsTheirContextHasCome) {
  // A stream of frames gives, frame by frame and bit for bit, the frames of
  // LiftSequenceInChunks with the same options, each handed over once its
  // chunk's context after it has come (at most LatencyFrames() late), with
  // no more input held than a chunk and two contexts; with nobody in some
  // chunks (left empty) and the first chunks waiting for a root.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 520;
  Synthetic s = LongMotion(sk, cam, n);
  for (int t = 0; t < 90; ++t) s.keypoints.frames[t].joints = Keypoints2D{};
  for (int t = 300; t < 390; ++t) s.keypoints.frames[t].joints = Keypoints2D{};
  for (SequenceLiftOptions o : {SequenceLiftOptions{}, SequenceLiftOptions::Online()}) {
    SCOPED_TRACE(SequenceSignModeName(o.signs));
    o.torso_lean_half_window = 10;
    o.chunk_frames = 30;
    o.chunk_margin_frames = 20;  // context 20 + 3 x 10 = 50 frames
    const int context = o.ChunkContextFrames();
    ASSERT_EQ(context, 50);
    LiftSummary batch_summary;
    SequenceLiftReport batch_report;
    const std::vector<LiftedFrame> batch =
        LiftInChunks(s, sk, cam, o, &batch_summary, &batch_report);
    ASSERT_EQ(batch.size(), static_cast<size_t>(n));

    std::vector<LiftedFrame> streamed;
    std::vector<int> handed_at;  // frames added when each frame came out
    int added = 0;
    SequenceLiftReport report;
    StreamingLifter lifter(sk, cam, o, 640, 480, 30.0, "stream", [&](LiftedFrame&& f) {
      streamed.push_back(std::move(f));
      handed_at.push_back(added);
    }, &report);
    EXPECT_EQ(lifter.LatencyFrames(), 30 + 50 - 1);
    int most_held = 0;
    for (const KeypointFrame& f : s.keypoints.frames) {
      ++added;
      lifter.Add(f);
      most_held = std::max(most_held, lifter.frames_held());
      // Every chunk whose context has come is out (the waiting ones with
      // the first lifted chunk).
      const int complete = std::max(0, (added - context) / 30) * 30;
      if (complete >= 150) EXPECT_EQ(lifter.frames_handed_over(), complete) << added;
    }
    const LiftSummary summary = lifter.Finish();
    EXPECT_LE(most_held, 30 + 2 * context);
    ASSERT_EQ(streamed.size(), static_cast<size_t>(n));
    for (int t = 0; t < n; ++t) {
      ASSERT_EQ(streamed[t].index, batch[t].index);
      ASSERT_EQ(streamed[t].root_scale, batch[t].root_scale) << t;
      for (int j = 0; j < kNumJoints; ++j) {
        const JointEstimate& a = batch[t].joints[j];
        const JointEstimate& b = streamed[t].joints[j];
        ASSERT_EQ(a.valid, b.valid) << t << " " << JointName(j);
        ASSERT_EQ(a.rule, b.rule) << t << " " << JointName(j);
        ASSERT_EQ(a.camera, b.camera) << t << " " << JointName(j);
      }
      // Frames after the first lifted chunk come out within the latency
      // (the ones before it wait for a root: the performer is away).
      if (t >= 90) EXPECT_LE(handed_at[t] - 1 - t, lifter.LatencyFrames()) << t;
    }
    EXPECT_EQ(summary.frames, batch_summary.frames);
    EXPECT_EQ(summary.missing_joints, batch_summary.missing_joints);
    EXPECT_EQ(summary.clamped_joints, batch_summary.clamped_joints);
    EXPECT_EQ(summary.root_scale_first, batch_summary.root_scale_first);
    EXPECT_EQ(report.decisions, batch_report.decisions);
    EXPECT_EQ(report.root_scales, batch_report.root_scales);
    EXPECT_GT(report.decisions, 1000);  // it did lift
  }
}

TEST(StreamingLifter, RefusesWhatCannotBeStreamedAndFramesOutOfOrder) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const auto sink = [](LiftedFrame&&) {};
  SequenceLiftOptions continuity;
  continuity.signs = SequenceSignMode::kContinuity;
  EXPECT_THAT(StreamingLifter::Check(continuity), ::testing::HasSubstr("continuity"));
  SequenceLiftOptions given;
  given.root = RootDepthMode::kGiven;
  given.given_root_scales.assign(10, 0.2);
  EXPECT_THAT(StreamingLifter::Check(given), ::testing::HasSubstr("given root"));
  SequenceLiftOptions no_chunk;
  no_chunk.chunk_frames = 0;
  EXPECT_THAT(StreamingLifter::Check(no_chunk), ::testing::HasSubstr("chunk_frames"));
  EXPECT_EQ(StreamingLifter::Check(SequenceLiftOptions{}), "");
  EXPECT_THROW(StreamingLifter(sk, cam, continuity, 640, 480, 30, "s", sink), InputError);

  const Synthetic s = LongMotion(sk, cam, 10);
  StreamingLifter lifter(sk, cam, SequenceLiftOptions{}, 640, 480, 30, "live", sink);
  lifter.Add(s.keypoints.frames[5]);
  try {
    lifter.Add(s.keypoints.frames[3]);
    FAIL() << "a frame out of order was taken";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::AllOf(::testing::HasSubstr("live"),
                                           ::testing::HasSubstr("index 3"),
                                           ::testing::HasSubstr("index 5")));
  }
}

TEST(StreamingLifter, AStreamWithNobodyInItIsAnInputError) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const auto sink = [](LiftedFrame&&) { FAIL() << "a frame was handed over"; };
  {
    StreamingLifter lifter(sk, cam, SequenceLiftOptions{}, 640, 480, 30, "empty", sink);
    EXPECT_THAT([&] { lifter.Finish(); },
                ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("holds no frame")));
  }
  StreamingLifter lifter(sk, cam, SequenceLiftOptions{}, 640, 480, 30, "nobody", sink);
  for (int t = 0; t < 700; ++t) {
    KeypointFrame f;
    f.index = t;
    lifter.Add(f);
  }
  EXPECT_THAT([&] { lifter.Finish(); },
              ::testing::ThrowsMessage<InputError>(::testing::AllOf(
                  ::testing::HasSubstr("nobody: nobody to lift"),
                  ::testing::HasSubstr("700 frames has a joint"))));
}

TEST(SequenceLifter, ChunksWithNobodyInThemAreLeftEmpty) {
  // The performer away for longer than a chunk and its context (at the
  // start, and in the middle): those chunks' frames come out without joints
  // at the nearest lifted root scale; the rest is lifted as before.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const int n = 1000;
  Synthetic s = LongMotion(sk, cam, n);
  const auto away = [](int t) { return t < 300 || (t >= 520 && t < 800); };
  for (int t = 0; t < n; ++t)
    if (away(t)) s.keypoints.frames[t].joints = Keypoints2D{};
  // A stray point in the middle gap (a detector's false head) sets no
  // root depth: its chunk is left empty too.
  s.keypoints.frames[650].joints[kHead] = Keypoint{Eigen::Vector2d(100, 100), 0.9};
  SequenceLiftOptions o;
  o.torso_lean_half_window = 10;
  o.chunk_frames = 100;
  o.chunk_margin_frames = 20;  // context 20 + 3 x 10 frames: chunks 0-1 and 6 have nobody
  LiftSummary summary;
  SequenceLiftReport report;
  const std::vector<LiftedFrame> frames = LiftInChunks(s, sk, cam, o, &summary, &report);
  ASSERT_EQ(frames.size(), static_cast<size_t>(n));
  ASSERT_EQ(report.root_scales.size(), static_cast<size_t>(n));
  int lifted = 0;
  for (int t = 0; t < n; ++t) {
    ASSERT_EQ(frames[t].index, t);
    EXPECT_GT(frames[t].root_scale, 0) << t;
    EXPECT_EQ(frames[t].root_scale, report.root_scales[t]) << t;
    const bool valid = frames[t].joints[kPelvis].valid;
    EXPECT_EQ(valid, !away(t)) << t;
    lifted += valid;
  }
  EXPECT_EQ(lifted, 420);
  EXPECT_EQ(summary.frames, n);
  EXPECT_EQ(summary.missing_joints, 580 * kNumJoints);
  // Frames 0-199 wait for the first lifted chunk (200-299, whose context
  // reaches 350) and take its first frame with someone in it, 300.
  EXPECT_NEAR(frames[0].root_scale, frames[300].root_scale, 1e-9);
  EXPECT_EQ(frames[199].root_scale, frames[0].root_scale);  // chunks 0-1 waited
  EXPECT_EQ(summary.root_scale_first, frames[0].root_scale);
  // Given root scales: the skipped chunks' frames keep theirs.
  SequenceLiftOptions given = o;
  given.root = RootDepthMode::kGiven;
  given.given_root_scales.assign(n, 0.0);
  for (int t = 0; t < n; ++t) given.given_root_scales[t] = 0.2 + 1e-4 * t;
  const std::vector<LiftedFrame> with_given = LiftInChunks(s, sk, cam, given, &summary, &report);
  ASSERT_EQ(with_given.size(), static_cast<size_t>(n));
  for (int t : {0, 150, 299, 700}) EXPECT_EQ(with_given[t].root_scale, 0.2 + 1e-4 * t) << t;
  EXPECT_EQ(summary.root_scale_first, 0.2);
  // Nobody at all is an error naming the input.
  for (auto& f : s.keypoints.frames) f.joints = Keypoints2D{};
  s.keypoints.source = "nobody.json";
  for (const int chunk : {0, 100}) {
    o.chunk_frames = chunk;
    try {
      LiftInChunks(s, sk, cam, o, &summary, &report);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("nobody.json: nobody to lift: none of its 1000 "
                                                 "frames has a joint"));
    }
  }
}

TEST(SequenceLifter, ThreadCountDoesNotChangeTheResult) {
  // Every parallel loop writes only its own frames' outputs: the same bits
  // for one thread and for several (the ranges split differently).
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  // 400 frames: every loop still splits over 2 and 3 threads (at least 64
  // or 128 frames per range).
  const Synthetic s = LongMotion(sk, cam, 400);
  SequenceLiftOptions likelihood;
  likelihood.root_estimate.UseEstimatedLengths();
  SequenceLiftOptions ortho;
  ortho.model = ProjectionModel::kScaledOrthographic;
  for (SequenceLiftOptions o :
       {SequenceLiftOptions{}, SequenceLiftOptions::Online(), likelihood, ortho}) {
    SCOPED_TRACE(SequenceSignModeName(o.signs) + " " + ProjectionModelName(o.model) + " " +
                 RootRefinementName(o.root_estimate.refinement));
    o.num_threads = 1;
    SequenceLiftReport one_report;
    const LiftResult one = LiftSequenceRobust(s.keypoints, sk, cam, o, &one_report);
    for (int threads : {2, 3}) {
      o.num_threads = threads;
      SequenceLiftReport report;
      const LiftResult many = LiftSequenceRobust(s.keypoints, sk, cam, o, &report);
      ASSERT_EQ(many.frames.size(), one.frames.size());
      for (size_t t = 0; t < one.frames.size(); ++t) {
        ASSERT_EQ(many.frames[t].root_scale, one.frames[t].root_scale) << t;
        for (int j = 0; j < kNumJoints; ++j) {
          const JointEstimate& a = one.frames[t].joints[j];
          const JointEstimate& b = many.frames[t].joints[j];
          ASSERT_EQ(a.camera, b.camera) << "frame " << t << " joint " << JointName(j);
          ASSERT_EQ(a.sign, b.sign);
          ASSERT_EQ(a.rule, b.rule);
          ASSERT_EQ(a.margin, b.margin);
        }
        for (int g = 0; g < kNumSegments; ++g) {
          ASSERT_EQ(one.frames[t].angles[g].alpha, many.frames[t].angles[g].alpha);
          ASSERT_EQ(one.frames[t].angles[g].beta, many.frames[t].angles[g].beta);
          ASSERT_EQ(one.frames[t].angles[g].gamma, many.frames[t].angles[g].gamma);
        }
      }
      EXPECT_EQ(report.decisions, one_report.decisions);
      EXPECT_EQ(report.decided_by_anatomy, one_report.decided_by_anatomy);
      EXPECT_EQ(report.clamped, one_report.clamped);
      EXPECT_EQ(report.path_cost, one_report.path_cost);
    }
  }
  SequenceLiftOptions bad;
  bad.num_threads = 0;
  EXPECT_NE(bad.Check(), "");
}

TEST(SequenceLifter, ChunksWithoutContextDiffer) {
  // With no margin the joins are lifted blind, and some frame near one
  // differs: the margin is what makes chunking exact (the test above can fail).
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const Synthetic s = LongMotion(sk, cam, 600);
  SequenceLiftOptions o;
  o.torso_lean_weight = 0;  // no lean windows: the context is the margin alone
  o.chunk_frames = 0;
  LiftSummary summary;
  SequenceLiftReport report;
  const std::vector<LiftedFrame> whole = LiftInChunks(s, sk, cam, o, &summary, &report);
  o.chunk_frames = 100;
  o.chunk_margin_frames = 0;
  ASSERT_EQ(o.ChunkContextFrames(), 0);
  const std::vector<LiftedFrame> blind = LiftInChunks(s, sk, cam, o, &summary, &report);
  ASSERT_EQ(blind.size(), whole.size());
  double worst = 0;
  for (size_t t = 0; t < whole.size(); ++t)
    for (int j = 0; j < kNumJoints; ++j)
      worst = std::max(worst, (whole[t].joints[j].camera - blind[t].joints[j].camera).norm());
  EXPECT_GT(worst, 1e-3);
}

TEST(SequenceLifter, ChunkOptionsAreChecked) {
  SequenceLiftOptions o;
  o.chunk_frames = -1;
  EXPECT_NE(o.Check(), "");
  o = SequenceLiftOptions{};
  o.chunk_margin_frames = -1;
  EXPECT_NE(o.Check(), "");
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const Synthetic s = LongMotion(sk, cam, 50);
  EXPECT_THROW(LiftSequenceInChunks(s.keypoints, sk, cam, o, [](LiftedFrame&&) {}), InputError);
}

TEST(SequenceLifter, OptionsAreChecked) {
  SequenceLiftOptions o;
  o.root = RootDepthMode::kGiven;
  EXPECT_NE(o.Check(), "");
  o = SequenceLiftOptions{};
  o.root_estimate.window = 0;
  EXPECT_NE(o.Check(), "");
  EXPECT_EQ(SequenceLiftOptions{}.Check(), "");
}

}  // namespace
}  // namespace monocap
