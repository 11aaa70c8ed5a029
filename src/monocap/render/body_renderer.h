// A synthetic clothed person rendered from the 16 joints: test videos with
// exact ground truth for the tracker (`monocap synth`, docs/synth.md).
//
// Conventions:
// - Joints are in camera axes (camera.h: X right, Y down, Z forward, the
//   camera at the origin), in the skeleton's units (metres for the metric
//   skeletons of mocap and of the arm spiral). The shape scales with the
//   skeleton, so the units only have to agree with it.
// - Pixels as Camera::Project; a cv::Mat pixel (x, y) has its centre at the
//   integer coordinates (x, y), so a joint projecting to (x, y) is drawn on
//   that pixel. Images are 8-bit BGR, camera.width x camera.height.
// - The body is a union of solids, one per segment plus head, hands and
//   feet: sphere-swept tapered cylinders ("capsules") whose cross-section
//   may be elliptical (the torso, the hands) and whose end caps may be
//   flattened. Each joint has one radius, shared by the two segments meeting
//   there, so elbows and knees stay round when they bend. Radii are
//   anthropometric fractions of the stature estimated from the segment
//   lengths (BodyAppearance).
// - Each solid has a frame fixed to the body: its axis is the segment, its
//   "forward" comes from the hips (lower torso, legs) or the shoulders (upper
//   torso, arms, head), carried down the limbs by the smallest rotation. The
//   cloth texture (plaid shirt, denim trousers) is painted in that frame in
//   metres, so it moves with the body.
// - Rendering: a triangle rasteriser with a per-sample z-buffer (correct
//   self-occlusion), perspective-correct texture coordinates, Lambert shading
//   from interpolated normals (a key light plus a fill light from the camera
//   and ambient), `supersampling`^2 samples per pixel for anti-aliased edges,
//   composited over the background.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "monocap/camera/camera.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct BodyAppearance {
  // Colours, BGR 0..255.
  cv::Vec3b shirt{40, 36, 172};         // crimson plaid shirt: torso and upper arms
  cv::Vec3b shirt_check{70, 34, 26};    // its navy checks
  cv::Vec3b shirt_line{170, 215, 230};  // its thin cream lines
  cv::Vec3b skin{120, 152, 212};        // forearms, hands, neck, face
  cv::Vec3b trousers{112, 70, 36};      // denim: hips, thighs, legs
  cv::Vec3b seam{80, 160, 200};         // stitching on the trousers' side seams
  cv::Vec3b belt{28, 42, 70};
  cv::Vec3b hair{24, 30, 46};
  cv::Vec3b shoes{34, 32, 36};
  cv::Vec3b soles{150, 150, 146};

  // Sizes as fractions of the performer's stature H, estimated from the leg
  // segments (H = (thigh + leg) / 0.47, the anthropometric ratio; the legs
  // are the most consistent segments across skeletons: Table 2 and the CMU
  // files agree on them, not on the spine). Radii are per joint, shared by
  // the segments meeting there; torso sizes are half-widths (side to side),
  // its depth (front to back) torso_depth_ratio of them. A joint radius is
  // also capped at max_radius_of_segment x the shortest segment it ends, so
  // unusual skeletons stay plausible.
  double shoulder_radius = 0.031;
  double elbow_radius = 0.024;
  double wrist_radius = 0.0175;
  double hip_radius = 0.048;  // top of the thigh
  double knee_radius = 0.032;
  double ankle_radius = 0.025;
  double pelvis_half_width = 0.097;
  double chest_half_width = 0.086;
  double neck_base_half_width = 0.094;
  double torso_depth_ratio = 0.62;
  double clavicle_radius = 0.032;  // at the neck base
  double neck_radius = 0.031;
  double head_radius = 0.053;
  double hand_length = 0.085;     // beyond the wrist
  double foot_length = 0.15;      // behind the heel to the toe
  double max_radius_of_segment = 0.75;
  // Short sleeves end at this fraction of the upper arm; the belt sits this
  // far above the pelvis (fraction of H).
  double sleeve_end = 0.82;
  double belt_height = 0.035;

  // Lighting: unit direction toward the key light in camera axes (up-left,
  // in front of the subject), and the ambient and fill (from the camera)
  // weights.
  Eigen::Vector3d light_direction{-0.45, -0.75, -0.5};
  double ambient = 0.30;
  double key = 0.62;
  double fill = 0.22;
  // Samples per pixel along each axis (1 = aliased edges).
  int supersampling = 2;

  std::string Check() const;
};

class BodyRenderer {
 public:
  // `skeleton`: the performer's segment lengths (e.g. MeanSegmentLengths of
  // the motion), fixing the radii for the whole sequence. InputError if the
  // appearance or the skeleton is invalid.
  explicit BodyRenderer(const Skeleton& skeleton, const BodyAppearance& appearance = {});

  // The body over a copy of `background` (CV_8UC3, the camera's size).
  // `coverage` (optional) receives the body's coverage, CV_8U, 0..255.
  // InputError if the background does not match the camera.
  cv::Mat Render(const JointPositions& joints_in_camera, const Camera& camera,
                 const cv::Mat& background, cv::Mat* coverage = nullptr) const;

  // For each segment, the projected width in pixels of its solid at its
  // midpoint (the diameter across the segment; the torso's side-to-side
  // width; for the neck, the head's width): the appearance model's
  // rectangle widths for the initialisation file.
  std::array<double, kNumSegments> SegmentWidthsPx(const JointPositions& joints_in_camera,
                                                   const Camera& camera) const;

  // Distance from an ankle joint down to the sole of the shoe, skeleton
  // units (to place a floor under the feet).
  double AnkleToSole() const;

  // A soft contact shadow on the floor under the feet and the body, darkening
  // `image` in place (call before Render). The floor is the plane
  // {p : floor_normal . p = floor_offset} in camera axes, floor_normal a unit
  // vector pointing up (out of the floor).
  void DrawContactShadow(cv::Mat& image, const JointPositions& joints_in_camera,
                         const Camera& camera, const Eigen::Vector3d& floor_normal,
                         double floor_offset) const;

  const BodyAppearance& appearance() const { return appearance_; }
  const Skeleton& skeleton() const { return skeleton_; }

 private:
  Skeleton skeleton_;
  BodyAppearance appearance_;
};

// One-off conveniences: the skeleton is measured from the joints themselves.
cv::Mat RenderBody(const JointPositions& joints_in_camera, const Camera& camera,
                   const cv::Mat& background, const BodyAppearance& appearance = {});
std::array<double, kNumSegments> BodySegmentWidthsPx(const JointPositions& joints_in_camera,
                                                     const Camera& camera,
                                                     const BodyAppearance& appearance = {});

}  // namespace monocap
