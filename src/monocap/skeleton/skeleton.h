// The 16-joint, 15-segment stick skeleton of Zou et al. 2009 (§3.1, Tables 1-2).
//
// Conventions:
// - Joints are numbered 0..15 in the paper's order J1..J16 (pelvis = J1 = 0,
//   head = J16 = 15). Segment s (0..14) is the paper's L(s+1); its child joint
//   is joint s+1 and its parent joint is Parent(s+1).
// - The depth-first order used by lifting and tracking is the paper's
//   (Fig. 4): J1 J2 J3 J4 J5 J6 J7 J8 J9 J16 J10 J11 J12 J13 J14 J15.
// - Rest directions are given in the body's base frame: X toward the image's
//   right (the subject's left, the subject facing the camera), Y up, Z toward
//   the camera (the subject's forward). See kinematics.h for how this frame
//   sits in camera axes.
// - Lengths are in "skeleton units": Table 2's relative units (roughly
//   centimetres) unless the skeleton is metric, in which case they are metres.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace monocap {

inline constexpr int kNumJoints = 16;
inline constexpr int kNumSegments = 15;

enum Joint : int {
  kPelvis = 0,
  kChest,
  kNeckBase,
  kRightShoulder,
  kRightElbow,
  kRightWrist,
  kLeftShoulder,
  kLeftElbow,
  kLeftWrist,
  kRightHip,
  kRightKnee,
  kRightAnkle,
  kLeftHip,
  kLeftKnee,
  kLeftAnkle,
  kHead,
};

enum Segment : int {
  kLowerTorso = 0,
  kUpperTorso,
  kRightClavicle,
  kRightUpperArm,
  kRightLowerArm,
  kLeftClavicle,
  kLeftUpperArm,
  kLeftLowerArm,
  kRightHipSegment,
  kRightThigh,
  kRightLeg,
  kLeftHipSegment,
  kLeftThigh,
  kLeftLeg,
  kNeck,
};

// Fixed file-format names (docs/formats.md).
std::string_view JointName(int joint);
std::string_view SegmentName(int segment);
// Which side of the body a joint is on, from its name: 0 the trunk (pelvis,
// neck, head), 1 the performer's right, 2 the left.
int JointSide(int joint);
// -1 when the name is unknown.
int JointFromName(std::string_view name);
int SegmentFromName(std::string_view name);
// Every joint's (segment's) name, comma-separated, for error messages.
std::string JointNameList();
std::string SegmentNameList();

// Parent joint of `joint`; -1 for the pelvis.
int ParentJoint(int joint);
inline int ChildJoint(int segment) { return segment + 1; }
inline int ParentJointOfSegment(int segment) { return ParentJoint(segment + 1); }
// The segment ending at `joint` (joint - 1); -1 for the pelvis.
inline int SegmentEndingAt(int joint) { return joint - 1; }
// The segment whose frame is the parent frame of `segment`: the segment
// ending at its parent joint, or -1 when the parent joint is the pelvis.
int ParentSegment(int segment);
// Joints in the paper's depth-first order (pelvis first).
const std::array<int, kNumJoints>& DepthFirstJoints();
// Segments in depth-first order (the segment ending at each non-root joint).
const std::array<int, kNumSegments>& DepthFirstSegments();
// Mirror image (right <-> left); itself for central joints/segments.
int MirrorJoint(int joint);
int MirrorSegment(int segment);

// Rest direction of a segment in the base frame (a unit axis: ±X or ±Y).
Eigen::Vector3d RestDirection(int segment);
// True for segments at rest along ±Y (rotated by Rz Rx), false for ±X
// (rotated by Rz Ry): METHOD.md §4.
bool IsVerticalSegment(int segment);

// Table 2 relative lengths.
const std::array<double, kNumSegments>& DefaultRelativeLengths();

class Skeleton {
 public:
  // Table 2 lengths, relative units.
  Skeleton();
  explicit Skeleton(const std::array<double, kNumSegments>& lengths, bool metric = false);

  double Length(int segment) const { return lengths_[segment]; }
  const std::array<double, kNumSegments>& Lengths() const { return lengths_; }
  void SetLength(int segment, double length);
  bool IsMetric() const { return metric_; }

  // Standing height of the rest pose: head to ankles (the pelvis-to-head
  // chain plus the longer leg chain). The same units as the lengths.
  double StandingHeight() const;

  // Returns a copy rescaled so that lengths are in metres, given either the
  // performer's standing height (kMinHeightM to kMaxHeightM: outside, a
  // typo or a unit mix-up such as centimetres; InputError) or one segment's
  // length in metres.
  static constexpr double kMinHeightM = 0.2, kMaxHeightM = 3.0;
  // "" when `height_m` is a standing height in metres, else what is wrong.
  static std::string CheckHeightMetres(double height_m);
  Skeleton WithHeightMetres(double height_m) const;
  Skeleton WithSegmentMetres(int segment, double length_m) const;

  // Error text, empty if valid (every length finite and > 0).
  std::string Validate() const;

 private:
  std::array<double, kNumSegments> lengths_{};
  bool metric_ = false;
};

// 2D joint positions of one frame, in pixels (top-left origin). A joint may be
// missing (nullopt) or carry a confidence.
struct Keypoint {
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  double confidence = 1.0;
};
using Keypoints2D = std::array<std::optional<Keypoint>, kNumJoints>;

// Estimate the performer's segment lengths from a frame in which the body is
// parallel to the image plane (paper §4.1): every joint shares one scale s =
// L_ref / |ref'|, and L_i = s |L_i'|. `reference` defaults to the right lower
// arm (L5) with the reference length from Table 2 (or `reference_length`).
// Throws InputError naming the joint when a joint is missing or the reference
// segment has zero image length.
struct LengthsFromFrameOptions {
  int reference = kRightLowerArm;
  std::optional<double> reference_length;  // default: Table 2 value
  // Average left and right segments (the performer is assumed symmetric).
  bool symmetric = true;
  std::string Check() const;
};
Skeleton EstimateLengthsFromParallelFrame(const Keypoints2D& frame,
                                          const LengthsFromFrameOptions& options = {});

}  // namespace monocap
