#include "monocap/kinematics/kinematics.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace monocap {

Eigen::Matrix3d RotationFromEulerZYX(const EulerZYX& a) {
  return (Eigen::AngleAxisd(a.alpha, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(a.beta, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.gamma, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

const Eigen::Matrix3d& CameraFromBase() {
  static const Eigen::Matrix3d m = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return m;
}

EulerZYX SegmentAnglesFromDirection(int segment, const Eigen::Vector3d& direction_in_parent) {
  EulerZYX out;
  const double n = direction_in_parent.norm();
  if (!(n > 0)) return out;
  const Eigen::Vector3d rest = RestDirection(segment);
  // rest = sign * axis; solve R(axis) = sign * q.
  const double sign = rest.sum();
  const Eigen::Vector3d q = sign * direction_in_parent / n;
  if (IsVerticalSegment(segment)) {
    // Rz(a) Rx(g) Y = (-sin a cos g, cos a cos g, sin g)   (Eq. 9, sign fixed)
    out.gamma = std::asin(std::clamp(q.z(), -1.0, 1.0));
    out.alpha = std::atan2(-q.x(), q.y());
  } else {
    // Rz(a) Ry(b) X = (cos a cos b, sin a cos b, -sin b)
    out.beta = std::asin(std::clamp(-q.z(), -1.0, 1.0));
    out.alpha = std::atan2(q.y(), q.x());
  }
  return out;
}

SegmentRotations WorldRotations(const SegmentAngles& angles) {
  SegmentRotations world;
  for (int seg : DepthFirstSegments()) {
    const int parent = ParentSegment(seg);
    const Eigen::Matrix3d& parent_frame = parent < 0 ? CameraFromBase() : world[parent];
    world[seg] = parent_frame * RotationFromEulerZYX(angles[seg]);
  }
  return world;
}

SegmentAngles InverseKinematics(const JointPositions& joints) {
  SegmentAngles angles{};
  SegmentRotations world;
  for (int seg : DepthFirstSegments()) {
    const int parent = ParentSegment(seg);
    const Eigen::Matrix3d& parent_frame = parent < 0 ? CameraFromBase() : world[parent];
    const Eigen::Vector3d d = joints[ChildJoint(seg)] - joints[ParentJointOfSegment(seg)];
    angles[seg] = SegmentAnglesFromDirection(seg, parent_frame.transpose() * d);
    world[seg] = parent_frame * RotationFromEulerZYX(angles[seg]);
  }
  return angles;
}

JointPositions ForwardKinematics(const Eigen::Vector3d& pelvis, const SegmentAngles& angles,
                                 const Skeleton& skeleton) {
  JointPositions joints;
  joints[kPelvis] = pelvis;
  const SegmentRotations world = WorldRotations(angles);
  for (int seg : DepthFirstSegments()) {
    joints[ChildJoint(seg)] = joints[ParentJointOfSegment(seg)] +
                              world[seg] * (skeleton.Length(seg) * RestDirection(seg));
  }
  return joints;
}

JointPositions RestPose(const Skeleton& skeleton, const Eigen::Vector3d& pelvis) {
  return ForwardKinematics(pelvis, SegmentAngles{}, skeleton);
}

}  // namespace monocap
