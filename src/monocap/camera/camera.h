// The uncalibrated perspective camera of Zou et al. 2009 (§3.3) as per-point
// scale factors.
//
// Conventions (METHOD.md §2):
// - Pixels (px, py): origin top-left, x right, y down.
// - Centred image coordinates: u = px - cx, v = py - cy; the principal point
//   (cx, cy) is the image centre unless given.
// - Camera axes: X right, Y down, Z forward (away from the camera), right-handed.
// - Projection (Eq. 1): u = X / s, v = Y / s with the scale factor s = Z / f.
//   T(dz) = ds = k dz with k = 1/f (1/pixels), so X = s u, Y = s v, Z = s / k.
//   Lengths (X, Y, Z, s) are in the skeleton's units; k needs no length unit.
#pragma once

#include <string>

#include <Eigen/Core>

namespace monocap {

struct Camera {
  int width = 0;
  int height = 0;
  double cx = 0.0;  // principal point, pixels
  double cy = 0.0;
  double k = 0.0;   // T(dz) = k dz; k = 1 / focal length in pixels

  // Principal point at the image centre.
  static Camera FromFocalPx(int width, int height, double focal_px);
  // Horizontal field of view in degrees.
  static Camera FromFovDeg(int width, int height, double fov_deg);
  // The field of view taken when nothing says what the camera is (monocap
  // lift and track without --focal-px, --fov-deg or --calibration): a
  // common phone or webcam lens.
  static constexpr double kDefaultFovDeg = 60.0;
  static Camera FromK(int width, int height, double k);

  double FocalPx() const { return 1.0 / k; }
  double HorizontalFovDeg() const;

  Eigen::Vector2d Centre(const Eigen::Vector2d& px) const { return {px.x() - cx, px.y() - cy}; }
  Eigen::Vector2d Uncentre(const Eigen::Vector2d& uv) const { return {uv.x() + cx, uv.y() + cy}; }

  // Scale factor of a point at depth Z.
  double ScaleAtDepth(double z) const { return k * z; }
  double DepthAtScale(double s) const { return s / k; }

  // Camera point -> pixel (perspective).
  Eigen::Vector2d Project(const Eigen::Vector3d& point) const;
  // Pixel and scale factor -> camera point (Eq. 6).
  Eigen::Vector3d Backproject(const Eigen::Vector2d& px, double s) const {
    const Eigen::Vector2d uv = Centre(px);
    return {s * uv.x(), s * uv.y(), s / k};
  }

  // Empty if valid, else what is wrong.
  std::string Validate() const;
};

}  // namespace monocap
