#include "monocap/lifting/lifter.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "monocap/camera/calibration.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

struct Synthetic {
  KeypointSequence keypoints;
  std::vector<JointPositions> truth;
  std::vector<std::array<int, kNumSegments>> signs;
  std::vector<double> root_scales;
};

// Random poses seen by an 850 px camera, pelvis about 350 units away.
Synthetic MakeSequence(const Skeleton& sk, const Camera& cam, int frames, unsigned seed,
                       double max_deg = 60.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> shift(-30.0, 30.0);
  Synthetic out;
  out.keypoints.width = cam.width;
  out.keypoints.height = cam.height;
  for (int i = 0; i < frames; ++i) {
    const Eigen::Vector3d pelvis(shift(rng), shift(rng), 350.0 + shift(rng));
    const JointPositions p = ForwardKinematics(pelvis, testing::RandomAngles(rng, max_deg), sk);
    KeypointFrame f;
    f.index = i;
    std::array<int, kNumSegments> signs{};
    for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{cam.Project(p[j]), 1.0};
    for (int s = 0; s < kNumSegments; ++s)
      signs[s] = TrueRootSign(p[ParentJointOfSegment(s)], p[ChildJoint(s)], cam.k);
    out.keypoints.frames.push_back(f);
    out.truth.push_back(p);
    out.signs.push_back(signs);
    out.root_scales.push_back(cam.ScaleAtDepth(pelvis.z()));
  }
  return out;
}

TEST(SolveChildDepth, RootsAreTheSegmentLength) {
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const Eigen::Vector3d parent(12, -40, 360), child(20, -10, 345);
  const double L = (child - parent).norm();
  const double sp = cam.ScaleAtDepth(parent.z());
  const DepthRoots r = SolveChildDepth(cam.Centre(cam.Project(parent)), sp,
                                       cam.Centre(cam.Project(child)), L, cam.k);
  ASSERT_FALSE(r.clamped);
  EXPECT_NEAR(r.nearer, child.z() - parent.z(), 1e-9);
  // The other root is also at distance L from the parent, on the same ray.
  const double sf = sp + cam.k * r.farther;
  const Eigen::Vector3d other = cam.Backproject(cam.Project(child), sf);
  EXPECT_NEAR((other - parent).norm(), L, 1e-9);
  EXPECT_GT(r.farther, 0.0);
}

TEST(SolveChildDepth, TooLongSegmentIsClamped) {
  const DepthRoots r = SolveChildDepth({0, 0}, 0.4, {100, 0}, 10.0, 1.0 / 850);
  EXPECT_TRUE(r.clamped);
  EXPECT_EQ(r.nearer, r.farther);
  EXPECT_LT(r.discriminant, 0.0);
}

TEST(Lifter, ExactRecoveryWithTrueSigns) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const Synthetic syn = MakeSequence(sk, cam, 50, 11);
  LiftOptions opt;
  opt.root_scale = RootScaleMode::kGiven;
  opt.root_scales = syn.root_scales;
  Lifter lifter(sk, cam, opt, std::make_unique<GivenSignPolicy>(syn.signs, "truth"));
  const LiftResult res = lifter.LiftSequence(syn.keypoints);
  ASSERT_EQ(res.frames.size(), syn.truth.size());
  for (size_t i = 0; i < res.frames.size(); ++i) {
    for (int j = 0; j < kNumJoints; ++j) {
      const double err = (res.frames[i].joints[j].camera - syn.truth[i][j]).norm();
      EXPECT_LT(err / syn.truth[i][j].norm(), 1e-6) << "frame " << i << " " << JointName(j);
      EXPECT_FALSE(res.frames[i].joints[j].clamped);
    }
    // The angles reproduce the pose through FK.
    const JointPositions fk =
        ForwardKinematics(res.frames[i].joints[kPelvis].camera, res.frames[i].angles, sk);
    for (int j = 0; j < kNumJoints; ++j) EXPECT_LT((fk[j] - syn.truth[i][j]).norm(), 1e-6);
  }
  EXPECT_EQ(res.summary.clamped_joints, 0);
}

TEST(Lifter, WrongSignMovesTheJoint) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  Synthetic syn = MakeSequence(sk, cam, 1, 5);
  auto flipped = syn.signs;
  flipped[0][kLeftLowerArm] *= -1;
  LiftOptions opt;
  opt.root_scale = RootScaleMode::kGiven;
  opt.root_scales = syn.root_scales;
  Lifter lifter(sk, cam, opt, std::make_unique<GivenSignPolicy>(flipped, "flipped"));
  const LiftResult res = lifter.LiftSequence(syn.keypoints);
  EXPECT_GT((res.frames[0].joints[kLeftWrist].camera - syn.truth[0][kLeftWrist]).norm(), 1.0);
  EXPECT_LT((res.frames[0].joints[kLeftElbow].camera - syn.truth[0][kLeftElbow]).norm(), 1e-6);
  EXPECT_EQ(res.frames[0].joints[kLeftWrist].rule, "flipped");
}

TEST(Lifter, ClampedJointKeepsSegmentLengthAndIsFlagged) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  Synthetic syn = MakeSequence(sk, cam, 1, 9);
  // Stretch the left forearm in the image: no real root.
  auto& wrist = syn.keypoints.frames[0].joints[kLeftWrist]->px;
  const Eigen::Vector2d elbow = syn.keypoints.frames[0].joints[kLeftElbow]->px;
  wrist = elbow + 3.0 * (wrist - elbow).normalized() * 24.0 / syn.root_scales[0];
  LiftOptions opt;
  opt.root_scale = RootScaleMode::kGiven;
  opt.root_scales = syn.root_scales;
  Lifter lifter(sk, cam, opt, std::make_unique<GivenSignPolicy>(syn.signs, "truth"));
  const LiftedFrame f = lifter.LiftSequence(syn.keypoints).frames[0];
  EXPECT_TRUE(f.joints[kLeftWrist].clamped);
  EXPECT_EQ(f.joints[kLeftWrist].rule, "clamped");
  EXPECT_NEAR((f.joints[kLeftWrist].camera - f.joints[kLeftElbow].camera).norm(),
              sk.Length(kLeftLowerArm), 1e-9);
  EXPECT_EQ(f.NumClamped(), 1);
}

TEST(Lifter, ScaledOrthographicIsExactForOrthographicData) {
  // Under true orthography (all points at the root's scale), the orthographic
  // model recovers the pose exactly.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  std::mt19937 rng(4);
  const JointPositions p = ForwardKinematics({0, 0, 350}, testing::RandomAngles(rng, 50), sk);
  const double s = cam.ScaleAtDepth(350);
  KeypointSequence seq;
  seq.width = 640;
  seq.height = 480;
  KeypointFrame f;
  std::array<int, kNumSegments> signs{};
  for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{cam.Uncentre(p[j].head<2>() / s), 1};
  for (int sg = 0; sg < kNumSegments; ++sg)
    signs[sg] = p[ChildJoint(sg)].z() < p[ParentJointOfSegment(sg)].z() ? -1 : 1;
  seq.frames.push_back(f);
  LiftOptions opt;
  opt.model = ProjectionModel::kScaledOrthographic;
  opt.root_scale = RootScaleMode::kGiven;
  opt.root_scales = {s};
  Lifter lifter(sk, cam, opt, std::make_unique<GivenSignPolicy>(
                                  std::vector<std::array<int, kNumSegments>>{signs}, "truth"));
  const LiftedFrame out = lifter.LiftSequence(seq).frames[0];
  for (int j = 0; j < kNumJoints; ++j) EXPECT_LT((out.joints[j].camera - p[j]).norm(), 1e-6);
}

TEST(Lifter, ContinuityFollowsASmoothMotion) {
  // A forearm turning slowly toward the camera keeps its sign frame to frame.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  KeypointSequence seq;
  seq.width = 640;
  seq.height = 480;
  std::vector<JointPositions> truth;
  for (int i = 0; i < 30; ++i) {
    SegmentAngles a{};
    a[kRightLowerArm].gamma = -(0.2 + 0.04 * i);  // wrist moves toward the camera
    a[kRightUpperArm].alpha = -0.3;
    const JointPositions p = ForwardKinematics({0, 0, 350}, a, sk);
    KeypointFrame f;
    f.index = i;
    for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{cam.Project(p[j]), 1};
    seq.frames.push_back(f);
    truth.push_back(p);
  }
  // First frame: the user says the right forearm's wrist is nearer.
  std::array<std::optional<int>, kNumSegments> hint{};
  for (int s = 0; s < kNumSegments; ++s)
    hint[s] = TrueRootSign(truth[0][ParentJointOfSegment(s)], truth[0][ChildJoint(s)], cam.k);
  LiftOptions opt;
  opt.root_scale = RootScaleMode::kGiven;
  opt.root_scales.assign(30, cam.ScaleAtDepth(350));
  Lifter lifter(sk, cam, opt,
                std::make_unique<ContinuitySignPolicy>(PaperSignPolicy(hint)));
  const LiftResult res = lifter.LiftSequence(seq);
  for (int i = 0; i < 30; ++i) {
    EXPECT_LT((res.frames[i].joints[kRightWrist].camera - truth[i][kRightWrist]).norm(), 1e-6)
        << "frame " << i;
    if (i > 0) EXPECT_EQ(res.frames[i].joints[kRightWrist].rule, "continuity");
  }
}

TEST(Lifter, RootScaleFromParallelFrame) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const JointPositions rest = RestPose(sk, {0, 0, 400});
  KeypointFrame f;
  for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{cam.Project(rest[j]), 1};
  const double s = cam.ScaleAtDepth(400);
  EXPECT_NEAR(RootScaleFromFrame(f, sk, RootScaleMode::kFirstFrameReference), s, 1e-9);
  EXPECT_NEAR(RootScaleFromFrame(f, sk, RootScaleMode::kFirstFrameAllSegments), s, 1e-9);
  f.joints[kRightWrist].reset();
  EXPECT_THROW(RootScaleFromFrame(f, sk, RootScaleMode::kFirstFrameReference), InputError);
}

TEST(Skeleton, LengthsFromParallelFrameMatchTheBody) {
  std::array<double, kNumSegments> lengths = DefaultRelativeLengths();
  lengths[kRightThigh] = lengths[kLeftThigh] = 33;
  lengths[kUpperTorso] = 30;
  const Skeleton performer(lengths);
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const JointPositions rest = RestPose(performer, {0, 0, 400});
  Keypoints2D kp;
  for (int j = 0; j < kNumJoints; ++j) kp[j] = Keypoint{cam.Project(rest[j]), 1};
  const Skeleton est = EstimateLengthsFromParallelFrame(kp);
  for (int s = 0; s < kNumSegments; ++s) EXPECT_NEAR(est.Length(s), lengths[s], 1e-9);
  kp[kHead].reset();
  try {
    EstimateLengthsFromParallelFrame(kp);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("head"), std::string::npos);
  }
}

TEST(Skeleton, MetricScale) {
  const Skeleton sk;
  const Skeleton m = sk.WithHeightMetres(1.75);
  EXPECT_TRUE(m.IsMetric());
  EXPECT_NEAR(m.StandingHeight(), 1.75, 1e-12);
  const Skeleton s = sk.WithSegmentMetres(kRightLowerArm, 0.26);
  EXPECT_NEAR(s.Length(kRightLowerArm), 0.26, 1e-12);
  EXPECT_NEAR(s.Length(kUpperTorso), 0.26 * 34 / 24, 1e-12);
  EXPECT_THROW(sk.WithHeightMetres(-1), InputError);
}

// --- Calibration (§3.3.2) -------------------------------------------------

// The paper's calibration gesture: right clavicle and forearm parallel to the
// image, the upper arm pointing toward the camera by `tilt` radians.
KeypointFrame CalibrationFrame(const Skeleton& sk, const Camera& cam, double tilt, double z) {
  SegmentAngles a{};
  a[kRightUpperArm].gamma = -tilt;  // rotate about X: the elbow comes forward
  a[kRightUpperArm].alpha = -0.4;
  // Undo the upper arm's tilt on the forearm so it is parallel to the image.
  a[kRightLowerArm].gamma = tilt;
  const JointPositions p = ForwardKinematics({0, 0, z}, a, sk);
  EXPECT_NEAR(p[kRightWrist].z(), p[kRightElbow].z(), 1e-9);
  EXPECT_NEAR(p[kRightShoulder].z(), p[kNeckBase].z(), 1e-9);
  KeypointFrame f;
  for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{cam.Project(p[j]), 1};
  return f;
}

TEST(Calibration, RecoversKnownK) {
  const Skeleton sk;
  for (double focal : {500.0, 850.0, 1600.0}) {
    const Camera cam = Camera::FromFocalPx(640, 480, focal);
    const KCalibration c = CalibrateK(CalibrationFrame(sk, cam, 0.8, 300), cam, sk);
    EXPECT_NEAR(c.k, 1.0 / focal, 1e-9 / focal) << focal;
    EXPECT_GT(c.k_sigma, 0.0);
  }
}

TEST(Calibration, ParallelFrameCannotCalibrate) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  const JointPositions rest = RestPose(sk, {0, 0, 400});
  KeypointFrame f;
  f.index = 7;
  for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{cam.Project(rest[j]), 1};
  try {
    CalibrateK(f, cam, sk);
    FAIL() << "a frame with the whole arm parallel to the image calibrated";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("frame 7"), std::string::npos) << m;
    EXPECT_NE(m.find("right_upper_arm"), std::string::npos) << m;
  }
}

TEST(Calibration, RobustEstimateOverNoisyFrames) {
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0, 1.0);
  std::vector<KeypointFrame> frames;
  for (int i = 0; i < 60; ++i) {
    KeypointFrame f = CalibrationFrame(sk, cam, 0.5 + 0.01 * i, 250 + i);
    f.index = i;
    for (auto& j : f.joints) j->px += Eigen::Vector2d(noise(rng), noise(rng));
    frames.push_back(f);
  }
  const RobustKSummary s = EstimateKRobust(frames, cam, sk);
  EXPECT_GT(s.inliers, 30);
  EXPECT_NEAR(s.k, 1.0 / 850, 3 * s.k_sigma + 1e-12) << s.BriefReport();
  EXPECT_LT(std::abs(s.k - 1.0 / 850) / (1.0 / 850), 0.25) << s.BriefReport();
  // Single noisy frames scatter far more than the combined estimate.
  EXPECT_LT(s.k_sigma, s.spread_sigma);
}

TEST(Calibration, TriplesMustBeLinked) {
  EXPECT_NO_THROW(ParseLinkedSegments("right_clavicle,right_upper_arm,right_lower_arm"));
  EXPECT_THROW(ParseLinkedSegments("right_clavicle,left_upper_arm,left_lower_arm"), InputError);
  EXPECT_THROW(ParseLinkedSegments("right_clavicle,right_upper_arm"), InputError);
  EXPECT_GE(AllLinkedTriples().size(), 8u);
}

}  // namespace
}  // namespace monocap
