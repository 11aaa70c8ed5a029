// Acclaim ASF (skeleton) and AMC (motion) reading and forward kinematics,
// plus the mapping of CMU's ASF bones to our 16 joints.
//
// Conventions:
// - An Euler triple with order "XYZ" (ASF `axis`, root `axis`/`order`, the
//   rotation dofs of a bone in the order `dof` lists them) is the rotation
//   R = R3 * R2 * R1 for axes listed 1 2 3: the first listed axis is applied
//   first (fixed axes), as CMU's own viewer does.
// - Per bone, C = rotation of its `axis`; its local rotation at a frame is
//   L = C * M * C^-1 with M the frame's rotation dofs; world(bone) =
//   world(parent) * L; end(bone) = end(parent) + world(bone) * direction *
//   length. The root: position = root position + (TX TY TZ), world(root) =
//   C_root * M_root * C_root^-1 with C_root from the root's orientation.
// - Lengths in the file's units: 1 unit = (1 / length) inch (":units length
//   0.45" is CMU's 0.056444 m); positions returned in metres, in the file's
//   axes (CMU: Y up).
// - Angles: ASF ":units angle deg|rad" for axis/orientation; AMC ":DEGREES"
//   (default) or ":RADIANS" for the motion.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monocap/kinematics/kinematics.h"

namespace monocap {

enum class AsfDof { kTx, kTy, kTz, kRx, kRy, kRz, kL };

struct AsfBone {
  std::string name;  // as in the file ("root" for the root)
  int parent = -1;   // index into AsfSkeleton::bones, -1 for the root
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, file axes
  double length = 0;                                    // file units
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();   // C
  std::vector<AsfDof> dofs;  // the AMC's value order for this bone
};

struct AsfSkeleton {
  std::vector<AsfBone> bones;  // bones[0] is the root; parents before children
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();  // file units
  double metres_per_unit = 0.0254 / 0.45;
  bool degrees = true;  // the ASF's angle unit
  std::string source;   // for messages
  int FindBone(const std::string& name) const;  // -1 if absent
};

// One frame: per bone (index as AsfSkeleton::bones) its dof values, in its
// dof order (empty for bones without dofs or absent from the frame).
using AmcFrame = std::vector<std::vector<double>>;

struct AmcMotion {
  std::vector<AmcFrame> frames;  // in file order; angles converted to degrees
  std::vector<int> frame_numbers;
  std::string source;
};

// Parse; InputError naming the source and line on malformed input (unknown
// section or keyword, bad number, unknown dof or axis order, a bone missing
// its direction/length, unknown bone in the hierarchy or motion, wrong value
// count, a bone with two parents, bones not reached from the root, AMC frame
// numbers that are not consecutive from the first one: 1, 2, 4 or 1, 2, 2).
AsfSkeleton ParseAsf(const std::string& text, const std::string& source);
AsfSkeleton ReadAsf(const std::filesystem::path& path);
AmcMotion ParseAmc(const std::string& text, const std::string& source, const AsfSkeleton& asf);
AmcMotion ReadAmc(const std::filesystem::path& path, const AsfSkeleton& asf);

// World position of every bone's end (the root's position for the root), in
// metres, file axes, by bone index.
std::vector<Eigen::Vector3d> AsfBoneEndPositions(const AsfSkeleton& asf, const AmcFrame& frame);

// Our 16 joints from CMU's bone names, in metres, file axes: pelvis = root;
// hip = end of l/rhipjoint; knee = end of l/rfemur; ankle = end of
// l/rtibia; chest = end of lowerback (as BVH conversions' Spine/Chest);
// neck base = end of thorax (where the clavicles start); shoulder = end of
// l/rclavicle; elbow = end of l/rhumerus; wrist = end of l/rradius; head =
// end of upperneck (as the BVH conversions' Head). InputError naming missing
// bones.
JointPositions AsfMappedJointPositions(const AsfSkeleton& asf, const AmcFrame& frame);

}  // namespace monocap
