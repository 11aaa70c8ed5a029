#include "monocap/camera/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "monocap/util/error.h"

namespace monocap {

Camera Camera::FromK(int width, int height, double k) {
  Camera c;
  c.width = width;
  c.height = height;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  c.k = k;
  if (const std::string e = c.Validate(); !e.empty()) ThrowInputError("camera: ", e);
  return c;
}

Camera Camera::FromFocalPx(int width, int height, double focal_px) {
  if (!(std::isfinite(focal_px) && focal_px > 0))
    ThrowInputError("focal length must be a positive number of pixels, got ", focal_px);
  return FromK(width, height, 1.0 / focal_px);
}

Camera Camera::FromFovDeg(int width, int height, double fov_deg) {
  if (!(std::isfinite(fov_deg) && fov_deg > 0 && fov_deg < 180))
    ThrowInputError("field of view must be between 0 and 180 degrees, got ", fov_deg);
  if (width <= 0) ThrowInputError("image width must be positive to use a field of view");
  const double f = 0.5 * width / std::tan(0.5 * fov_deg * std::numbers::pi / 180.0);
  return FromFocalPx(width, height, f);
}

double Camera::HorizontalFovDeg() const {
  return 2.0 * std::atan(0.5 * width * k) * 180.0 / std::numbers::pi;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& point) const {
  const double s = k * point.z();
  return {point.x() / s + cx, point.y() / s + cy};
}

std::string Camera::Validate() const {
  if (width <= 0 || height <= 0)
    return StrCat("image size must be positive, got ", width, "x", height);
  if (!(std::isfinite(k) && k > 0))
    return StrCat("k = 1/f must be positive and finite, got ", k);
  if (!std::isfinite(cx) || !std::isfinite(cy)) return "principal point is not finite";
  // A real lens: a horizontal field of view between about 0.06 and 179
  // degrees, and the principal point near the image (within one image size
  // of it); beyond these the projected body is a point or the 3D overflows.
  const double side = std::max(width, height), f = 1.0 / k;
  if (f > 1000 * side || f < 0.005 * side)
    return StrCat("focal length ", f, " px for a ", width, "x", height,
                            " image; expected ", 0.005 * side, " to ", 1000 * side,
                            " px (a field of view between about 0.06 and 179 degrees)");
  if (cx < -width || cx > 2.0 * width || cy < -height || cy > 2.0 * height)
    return StrCat("principal point (", cx, ", ", cy, ") for a ", width, "x", height,
                            " image; expected it within one image size of the image");
  return {};
}

}  // namespace monocap
