// Drawing on frames: the skeleton, the appearance model's projected
// rectangles (the paper's Fig. 14(b)), flags for poorly matched joints.
//
// Conventions: pixels, BGR images, drawn in place; anti-aliased lines.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct OverlayStyle {
  int line_px = 2;
  int joint_radius_px = 3;
  bool draw_rectangles = true;
  bool draw_labels = false;
};

// Quadrilateral of one segment's projected rectangle (4 corners, pixels).
using SegmentQuad = std::array<Eigen::Vector2d, 4>;

// Draws rectangles (may be empty), the stick skeleton, and a red ring around
// joints flagged in `poor` (may be empty).
void DrawOverlay(cv::Mat& image, const std::array<Eigen::Vector2d, kNumJoints>& joints,
                 const std::vector<SegmentQuad>& rectangles, const std::vector<bool>& poor,
                 const OverlayStyle& style = {});

// The colour of a joint's side (JointSide), used by every drawing of the
// skeleton that tells the sides apart (the marking window, the report's
// views): the performer's right red, left blue, the trunk green (BGR).
cv::Scalar SideColour(int joint);

}  // namespace monocap
