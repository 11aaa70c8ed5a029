// Lifting 2D joints to 3D, frame by frame, in depth-first order (paper §3.3.3).
//
// Conventions: camera axes and scale factors as in camera.h; 3D in the
// skeleton's units (metres when the skeleton is metric). The root's scale
// factor s_root (pelvis depth Z = s_root / k) comes from a RootScaleMode:
// constant from the first frame as in the paper (§4.1, §5), or given per
// frame (evaluation references). Each joint's depth follows from its
// parent's by Eq. 5 (perspective) or with the root's scale for every joint
// (scaled orthographic, §6.4); a DepthSignPolicy picks the root.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monocap/camera/camera.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/lifting/sign_policy.h"
#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

enum class ProjectionModel { kPerspective, kScaledOrthographic };
std::string ProjectionModelName(ProjectionModel model);  // "perspective" / "orthographic"
ProjectionModel ProjectionModelFromName(const std::string& name);  // InputError if neither

enum class RootScaleMode {
  // The paper (§4.1): s = L_ref / |ref'| of the first frame's reference
  // segment (the right lower arm), held for the whole sequence.
  kFirstFrameReference,
  // Same, from all segments of the first frame: the least-squares fit of a
  // body parallel to the image, s = sum L_i |L_i'| / sum |L_i'|^2.
  kFirstFrameAllSegments,
  // One scale factor per frame, supplied in LiftOptions::root_scales.
  kGiven,
};
std::string RootScaleModeName(RootScaleMode mode);

struct LiftOptions {
  ProjectionModel model = ProjectionModel::kPerspective;
  RootScaleMode root_scale = RootScaleMode::kFirstFrameReference;
  int root_reference_segment = kRightLowerArm;
  std::vector<double> root_scales;  // kGiven: one per frame of the sequence
  // Empty if valid, else what is wrong.
  std::string Check() const;
};

struct JointEstimate {
  bool valid = false;          // false when the joint (or an ancestor) is missing
  Eigen::Vector2d image = Eigen::Vector2d::Zero();   // pixels, as given
  Eigen::Vector3d camera = Eigen::Vector3d::Zero();  // camera axes, skeleton units
  double scale = 0.0;          // s of this joint
  double dz = 0.0;             // Z - Z_parent (0 for the root)
  int sign = 0;                // -1 nearer, +1 farther, 0 root
  std::string rule;            // which rule chose the sign ("root" for the pelvis)
  double margin = 0.0;
  bool clamped = false;        // Eq. 5 had no real root: the child is placed
                               // at the segment's length along the closest
                               // direction (off its image ray)
  double confidence = 1.0;     // from the 2D input
};

struct LiftedFrame {
  int index = 0;  // source frame number
  double root_scale = 0.0;
  std::array<JointEstimate, kNumJoints> joints;
  SegmentAngles angles{};  // Z-Y-X Euler angles by IK (kinematics.h)
  int NumClamped() const;
  JointPositions Positions() const;
};

struct LiftSummary {
  int frames = 0;
  int clamped_joints = 0;
  int missing_joints = 0;
  double root_scale_first = 0.0;
  std::string BriefReport() const;
};

struct LiftResult {
  std::vector<LiftedFrame> frames;
  LiftSummary summary;
};

namespace lifting_internal {
// The arithmetic of ChildDepthRoots and PlaceChildJoint on the parent's
// position and scale only, inline for the sequence lifter's inner loops
// (both public functions are written with these, so the results are the
// same bits).
inline DepthRoots ChildDepthRoots(const Eigen::Vector3d& parent_camera, double parent_scale,
                                  const Eigen::Vector2d& child_px, double length,
                                  const Camera& camera, ProjectionModel model, double root_scale) {
  // The parent's centred image point as its 3D position projects (not its
  // marked pixel: a clamped parent sits off its ray), so that the child is
  // exactly `length` from where the parent really is.
  const bool ortho = model == ProjectionModel::kScaledOrthographic;
  const Eigen::Vector2d puv = parent_camera.head<2>() / (ortho ? root_scale : parent_scale);
  const Eigen::Vector2d uv = camera.Centre(child_px);
  return ortho ? SolveChildDepthOrthographic(puv, uv, length, root_scale)
               : SolveChildDepth(puv, parent_scale, uv, length, camera.k);
}

// The child's position, scale and dz (PlaceChildJoint without the record).
struct ChildPlacement {
  Eigen::Vector3d camera;
  double scale;
  double dz;
};
inline ChildPlacement PlaceChild(const Eigen::Vector3d& pe_camera, double pe_scale,
                                 const Eigen::Vector2d& child_px, const DepthRoots& roots,
                                 int sign, double length, const Camera& camera,
                                 ProjectionModel model, double root_scale) {
  ChildPlacement est;
  est.dz = roots.clamped ? roots.nearer : roots.ForSign(sign < 0 ? -1 : 1);
  const Eigen::Vector2d uv = camera.Centre(child_px);
  const bool ortho = model == ProjectionModel::kScaledOrthographic;
  if (ortho) {
    est.scale = root_scale;
    est.camera = Eigen::Vector3d(root_scale * uv.x(), root_scale * uv.y(), pe_camera.z() + est.dz);
  } else {
    est.scale = pe_scale + camera.k * est.dz;
    est.camera = camera.Backproject(child_px, est.scale);
  }
  if (roots.clamped) {
    // No point on the child's ray is L from the parent: keep the closest
    // direction but the segment's true length, so that the 3D body stays
    // a rigid skeleton (FK of the IK angles reproduces it exactly).
    const Eigen::Vector3d d = est.camera - pe_camera;
    if (d.norm() > 0) est.camera = pe_camera + length * d.normalized();
    est.dz = est.camera.z() - pe_camera.z();
    if (!ortho) est.scale = camera.ScaleAtDepth(est.camera.z());
  }
  return est;
}
}  // namespace lifting_internal

// Places a child joint given its parent's estimate and the chosen root
// (sign -1/+1; ignored when clamped): scale factor, camera position, dz; a
// clamped child keeps the segment's length along the closest direction.
// `root_scale` is used by the scaled-orthographic model only.
JointEstimate PlaceChildJoint(const JointEstimate& parent, const Keypoint& child,
                              const DepthRoots& roots, int sign, double length,
                              const Camera& camera, ProjectionModel model, double root_scale);
// The roots of Eq. 5 (or the orthographic model) for a child of `parent`.
DepthRoots ChildDepthRoots(const JointEstimate& parent, const Eigen::Vector2d& child_px,
                           double length, const Camera& camera, ProjectionModel model,
                           double root_scale);
// The root joint of a frame at a given scale factor.
JointEstimate PlaceRootJoint(const Keypoint& pelvis, double root_scale, const Camera& camera);

// InputError naming `sequence.source` when it has no frame, or no frame
// with any joint (a detector's output with nobody in it): what every
// lifter checks first.
void RequireSomeoneToLift(const KeypointSequence& sequence);
// The same from what a stream saw: `frames` read from `source`, whether any
// had a joint.
void RequireSomeoneToLift(const std::string& source, size_t frames, bool any_joint);
// Whether a frame has any joint.
bool HasAnyJoint(const KeypointFrame& frame);

// Root scale of one frame as RootScaleMode kFirstFrameReference /
// kFirstFrameAllSegments compute it. Throws InputError naming the frame when
// the needed joints are missing or coincide.
double RootScaleFromFrame(const KeypointFrame& frame, const Skeleton& skeleton,
                          RootScaleMode mode, int reference_segment = kRightLowerArm);

class Lifter {
 public:
  Lifter(Skeleton skeleton, Camera camera, LiftOptions options,
         std::unique_ptr<DepthSignPolicy> sign_policy);

  // Lifts one frame with a known root scale; `position` is the frame's place
  // in the sequence (for the sign policy). Keeps per-segment dz history for
  // the sign policy.
  LiftedFrame LiftFrame(const KeypointFrame& frame, double root_scale, int position);

  // Lifts a whole sequence (resets the sign policy first).
  LiftResult LiftSequence(const KeypointSequence& sequence);

  const Skeleton& skeleton() const { return skeleton_; }
  const Camera& camera() const { return camera_; }
  const LiftOptions& options() const { return options_; }
  DepthSignPolicy& sign_policy() { return *policy_; }

 private:
  Skeleton skeleton_;
  Camera camera_;
  LiftOptions options_;
  std::unique_ptr<DepthSignPolicy> policy_;
  std::array<std::vector<double>, kNumSegments> history_;
  int last_position_ = -2;
};

}  // namespace monocap
