// A textured stick figure drawn in memory, for the tracker's tests and
// benchmark (no files, no renderer): each segment is a flat rectangle of
// its own colour with a texture fixed to the segment (it moves, rotates and
// foreshortens with it), over a textured background; hands and feet continue
// the lower arms and legs. Not a body model: rectangles only, drawn torso
// first, then legs, then arms and the head.
//
// Conventions: pixels and camera as camera.h; poses as kinematics.h.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "monocap/camera/camera.h"
#include "monocap/io/init_io.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct StickFigureStyle {
  // Width of each segment's rectangle in pixels (MakeStickFigureSequence
  // sets them from the first frame).
  std::array<double, kNumSegments> width_px{};
  std::array<cv::Vec3b, kNumSegments> colour{};
  // Hands and feet continue the lower arms and legs beyond the wrists and
  // ankles, this fraction of the segment's image length.
  double hand_length = 0.45;
  double foot_length = 0.15;
  cv::Vec3b hand_colour{120, 160, 220};
  cv::Vec3b foot_colour{40, 40, 40};
  double texture_contrast = 0.25;  // relative brightness swing of the texture
  int texture_bands = 5;           // bands along a segment
  static StickFigureStyle Default();
};

// A static textured background (smooth random blobs and stripes).
cv::Mat StickFigureBackground(int width, int height, unsigned seed = 7);

// Draws the figure with joints at `joints` (pixels) on `image` (BGR).
void DrawStickFigure(cv::Mat& image, const std::array<Eigen::Vector2d, kNumJoints>& joints,
                     const StickFigureStyle& style);

struct StickFigureSequence {
  Camera camera;
  Skeleton skeleton;
  std::vector<cv::Mat> frames;
  std::vector<std::array<Eigen::Vector2d, kNumJoints>> truth;  // pixels
  InitFile init;  // frame 0's joints and the rectangles' widths
};

// The pose the tracker's tests start from: standing, the upper arms 25
// degrees and the thighs 6 degrees out from the body in the image plane
// (so no two segments overlap), every other angle zero.
SegmentAngles StickFigureBasePose();

// Renders pelvis positions (camera axes) and angles per frame. The widths
// are width_fraction x each segment's image length in frame 0 (the style's
// widths are overwritten).
StickFigureSequence MakeStickFigureSequence(const std::vector<Eigen::Vector3d>& pelvis,
                                            const std::vector<SegmentAngles>& angles,
                                            const Skeleton& skeleton, const Camera& camera,
                                            StickFigureStyle style = StickFigureStyle::Default(),
                                            unsigned background_seed = 7);

}  // namespace monocap
