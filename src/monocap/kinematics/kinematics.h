// Forward and inverse kinematics of the 16-joint skeleton (paper §5.1-§5.2).
//
// Conventions (METHOD.md §4):
// - Each segment has two degrees of freedom, no twist. Its rotation relative
//   to its parent segment's frame is Z-Y-X Euler angles (alpha, beta, gamma),
//   R = Rz(alpha) Ry(beta) Rx(gamma), right-handed, radians in the API and
//   degrees in files. Vertical segments (rest along ±Y) have beta = 0,
//   R = Rz Rx; horizontal ones (clavicles, hips; rest along ±X) have
//   gamma = 0, R = Rz Ry.
// - A segment's world frame is its parent segment's world frame times R
//   (Eq. 11-12); the segments leaving the pelvis use the base frame as parent.
// - Base frame: X toward the image's right (subject's left), Y up, Z toward
//   the camera. Camera axes (camera.h) are X right, Y down, Z forward, so
//   camera_from_base = Rx(180°) = diag(1, -1, -1).
// - A segment's child joint = parent joint + world_rotation * (length * rest
//   direction).
#pragma once

#include <array>

#include <Eigen/Core>

#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct EulerZYX {
  double alpha = 0.0;  // about Z
  double beta = 0.0;   // about Y
  double gamma = 0.0;  // about X
};

using JointPositions = std::array<Eigen::Vector3d, kNumJoints>;
using SegmentAngles = std::array<EulerZYX, kNumSegments>;
using SegmentRotations = std::array<Eigen::Matrix3d, kNumSegments>;

// Rz(alpha) Ry(beta) Rx(gamma).
Eigen::Matrix3d RotationFromEulerZYX(const EulerZYX& angles);
// camera_from_base = diag(1, -1, -1).
const Eigen::Matrix3d& CameraFromBase();

// Angles of one segment whose direction, expressed in its parent segment's
// frame, is `direction_in_parent` (any length > 0; zero gives zero angles).
EulerZYX SegmentAnglesFromDirection(int segment, const Eigen::Vector3d& direction_in_parent);

// World rotations (camera_from_segment) of every segment, in depth-first order.
SegmentRotations WorldRotations(const SegmentAngles& angles);

// Inverse kinematics: angles of every segment from joint positions in camera
// coordinates. Segment lengths do not matter (directions only).
SegmentAngles InverseKinematics(const JointPositions& joints_in_camera);

// Forward kinematics: joint positions in camera coordinates from the root
// (pelvis) position, the angles and the skeleton's lengths.
JointPositions ForwardKinematics(const Eigen::Vector3d& pelvis_in_camera,
                                 const SegmentAngles& angles, const Skeleton& skeleton);

// The rest pose (all angles zero) with the pelvis at `pelvis_in_camera`.
JointPositions RestPose(const Skeleton& skeleton,
                        const Eigen::Vector3d& pelvis_in_camera = Eigen::Vector3d::Zero());

}  // namespace monocap
