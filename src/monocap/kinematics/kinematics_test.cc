#include "monocap/kinematics/kinematics.h"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "test_support.h"

namespace monocap {
namespace {

TEST(Kinematics, RestPoseMatchesTable2Directions) {
  const Skeleton sk;
  const JointPositions p = RestPose(sk);
  // Camera axes: Y down. The chest is above the pelvis (smaller Y).
  EXPECT_NEAR(p[kChest].y(), -20.0, 1e-12);
  EXPECT_NEAR(p[kNeckBase].y(), -54.0, 1e-12);
  // The subject's right shoulder is on the image's left (smaller X).
  EXPECT_NEAR(p[kRightShoulder].x(), -21.0, 1e-12);
  EXPECT_NEAR(p[kLeftShoulder].x(), 21.0, 1e-12);
  EXPECT_NEAR(p[kRightWrist].y(), -54.0 + 45.0, 1e-12);
  EXPECT_NEAR(p[kLeftAnkle].y(), 66.0, 1e-12);
  EXPECT_NEAR(p[kHead].y(), -74.0, 1e-12);
  for (const auto& j : p) EXPECT_NEAR(j.z(), 0.0, 1e-12);
}

TEST(Kinematics, EulerZYXIsRzRyRx) {
  const EulerZYX a{0.3, -0.2, 0.7};
  const Eigen::Matrix3d r = RotationFromEulerZYX(a);
  const double ca = std::cos(0.3), sa = std::sin(0.3);
  const double cg = std::cos(0.7), sg = std::sin(0.7);
  // beta = -0.2
  const double cb = std::cos(-0.2), sb = std::sin(-0.2);
  Eigen::Matrix3d rz, ry, rx;
  rz << ca, -sa, 0, sa, ca, 0, 0, 0, 1;
  ry << cb, 0, sb, 0, 1, 0, -sb, 0, cb;
  rx << 1, 0, 0, 0, cg, -sg, 0, sg, cg;
  EXPECT_TRUE(r.isApprox(rz * ry * rx, 1e-14));
}

TEST(Kinematics, Eq9SignFixForVerticalSegment) {
  // Lower torso leaning toward the image's right: in the base frame the
  // direction is (+x, +y); Eq. 9 fixed: -sin(a) cos(g) = x  => a < 0.
  const EulerZYX a = SegmentAnglesFromDirection(kLowerTorso, Eigen::Vector3d(0.5, 1.0, 0.0));
  EXPECT_LT(a.alpha, 0.0);
  EXPECT_NEAR(a.gamma, 0.0, 1e-15);
  // Full circle: pointing down (in base frame) is alpha = 180 deg.
  const EulerZYX b = SegmentAnglesFromDirection(kLowerTorso, Eigen::Vector3d(0.0, -1.0, 0.0));
  EXPECT_NEAR(std::abs(b.alpha), std::numbers::pi, 1e-12);
}

TEST(Kinematics, ForwardOfInverseIsIdentity) {
  std::mt19937 rng(7);
  const Skeleton sk;
  for (int trial = 0; trial < 200; ++trial) {
    const SegmentAngles truth = testing::RandomAngles(rng, 85.0);
    const Eigen::Vector3d pelvis(10.0 * trial, -5.0, 350.0);
    const JointPositions joints = ForwardKinematics(pelvis, truth, sk);
    const SegmentAngles ik = InverseKinematics(joints);
    const JointPositions again = ForwardKinematics(pelvis, ik, sk);
    for (int j = 0; j < kNumJoints; ++j)
      EXPECT_LT((again[j] - joints[j]).norm(), 1e-9) << "joint " << JointName(j);
    // Within +-85 deg the angles themselves are recovered (no gimbal flip).
    for (int s = 0; s < kNumSegments; ++s) {
      EXPECT_NEAR(ik[s].alpha, truth[s].alpha, 1e-9) << SegmentName(s);
      EXPECT_NEAR(ik[s].beta, truth[s].beta, 1e-9) << SegmentName(s);
      EXPECT_NEAR(ik[s].gamma, truth[s].gamma, 1e-9) << SegmentName(s);
    }
  }
}

TEST(Kinematics, WorldRotationsAreOrthonormal) {
  std::mt19937 rng(3);
  const SegmentRotations w = WorldRotations(testing::RandomAngles(rng, 170.0));
  for (const auto& r : w) {
    EXPECT_TRUE((r.transpose() * r).isIdentity(1e-12));
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace monocap
