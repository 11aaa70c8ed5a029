// BVH (Biovision hierarchy) reading, writing and forward kinematics, plus
// the mappings between BVH skeletons and our 16 joints.
//
// Conventions:
// - A BVH joint's channels are applied in the order the file lists them:
//   the local transform is T(offset) * T(position channels) * R1 * R2 * R3
//   for rotation channels listed R1 R2 R3 (degrees), as Blender and three.js
//   read them. Position channels may appear on any joint.
// - World positions are in the file's own axes and units.
// - Our exported BVH (BvhFromLifted) is in the body's base frame: X toward
//   the image's right, Y up, Z toward the camera (kinematics.h), i.e.
//   bvh = diag(1, -1, -1) * camera; units are the skeleton's (metres when
//   metric). Joints at our joints carry our joint names; a branching joint's
//   segments get zero-offset helper joints "<segment>_seg" carrying each
//   segment's rotation; every end joint gets an End Site.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include "monocap/io/frame_spill.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/lifting/lifter.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  std::string name;
  int parent = -1;  // index into BvhMotion::joints, -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<BvhChannel> channels;
  bool has_end_site = false;
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();
  int channel_offset = 0;  // index of its first channel within a frame's values
};

struct BvhMotion {
  std::vector<BvhJoint> joints;  // parents before children (file order)
  double frame_time = 1.0 / 30.0;
  std::vector<std::vector<double>> frames;  // one value per channel, file order
  std::string source;  // for messages
  int NumChannels() const;
  int FindJoint(const std::string& name) const;  // -1 if absent
};

// Parse; InputError naming the source and line on malformed input (unknown
// keyword, bad channel name, wrong value count in a frame, non-finite value,
// unbalanced braces, frame count mismatch).
BvhMotion ParseBvh(const std::string& text, const std::string& source);
BvhMotion ReadBvh(const std::filesystem::path& path);
std::string FormatBvh(const BvhMotion& motion);
void WriteBvh(const std::filesystem::path& path, const BvhMotion& motion);  // atomic

// World position of every BVH joint (origin of its frame) at a frame.
std::vector<Eigen::Vector3d> BvhJointPositions(const BvhMotion& motion, int frame);

// Which BVH joint stands for each of our joints, and the BVH unit in metres.
struct BvhSkeletonMapping {
  std::string name;  // "cmu-3dsmax", "cmu-motionbuilder", "monocap"
  std::array<std::string, kNumJoints> bvh_joint;
  double metres_per_unit = 1.0;
};
// The mappings of ../shared/data/README.md (CMU 3dsMax names as in
// cmu_131, CMU MotionBuilder names as in cmu_01_11 and xia_styles, both in
// CMU units of 0.056444 m) and our own export. InputError when no mapping
// fits, naming the joints that are missing.
BvhSkeletonMapping DetectBvhMapping(const BvhMotion& motion);
// Our 16 joints at a frame, in metres, in the BVH file's axes.
JointPositions MappedJointPositions(const BvhMotion& motion, const BvhSkeletonMapping& mapping,
                                    int frame);

// Our export: hierarchy from the skeleton, one frame per lifted frame (root
// position from the pelvis, rotations from the lifted angles). A BVH has no
// missing values: what a frame has no estimate for (the pelvis, a segment
// whose joints are not valid) holds its last estimate; the frames before
// the first with a pelvis take that frame's values; a segment not yet
// estimated has zero angles (its rest direction); no pelvis in any frame:
// zeros.
// The BVH's frames follow the video's: frames absent from the input (an
// index skipped: a detector's file missing, a frame with nobody left out)
// are filled, holding the last estimate, so that BVH frame k is input frame
// first_index + k and the motion keeps its timing (BvhTimeline). Not when
// filling would make the file more than ten times longer than the frames
// it has (ids that are not a video's frame numbers), nor when the indices
// do not increase: then one BVH frame per lifted frame, as before 24 Dec.
struct BvhTimeline {
  long long first_index = 0;
  long long frames = 0;      // BVH frames
  long long filled = 0;      // of them, frames absent from the input
  bool gaps_filled = false;  // false: one BVH frame per lifted frame
  nlohmann::json ToJson() const;
};
BvhTimeline PlanBvhTimeline(const LiftedFrameSource& frames);
BvhMotion BvhFromLifted(const std::vector<LiftedFrame>& frames, const Skeleton& skeleton,
                        double fps);
// WriteBvh(path, BvhFromLifted(frames, skeleton, fps)), the same bytes,
// each frame's line made and written in turn (atomic; nothing whole in memory).
void WriteLiftedBvh(const std::filesystem::path& path, const std::vector<LiftedFrame>& frames,
                    const Skeleton& skeleton, double fps);
void WriteLiftedBvh(const std::filesystem::path& path, const LiftedFrameSource& frames,
                    const Skeleton& skeleton, double fps);
// The same with the timeline planned beforehand (PlanBvhTimeline(frames)).
void WriteLiftedBvh(const std::filesystem::path& path, const LiftedFrameSource& frames,
                    const Skeleton& skeleton, double fps, const BvhTimeline& timeline);
// Camera-axis joint positions of our exported BVH's frame (undoing the axis
// change), by our joint names.
JointPositions LiftedPositionsFromBvh(const BvhMotion& motion, int frame);

}  // namespace monocap
