// The depth of a child joint from its parent (paper §3.3.3, Eq. 5).
//
// Conventions (METHOD.md §3): centred image coordinates (u, v) (camera.h),
// dz = Z_child - Z_parent in the skeleton's units, s_child = s_parent + k dz.
// Expanding Eq. 5 with a = s_p (u_p - u_c), b = s_p (v_p - v_c):
//   A dz^2 + B dz + C = 0,  A = 1 + k^2 (u_c^2 + v_c^2),
//   B = -2 k (a u_c + b v_c), C = a^2 + b^2 - L^2.
// With a negative discriminant (the segment looks longer than it can be) the
// tangent solution dz = -B / 2A is returned and the result is clamped.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace monocap {

struct DepthRoots {
  double nearer = 0.0;   // the smaller dz: the child nearer the camera
  double farther = 0.0;  // the larger dz
  bool clamped = false;  // no real root: both equal the tangent solution
  double discriminant = 0.0;  // B^2 - 4AC, normalised by 4A^2 (units^2)

  // dz for sign -1 (nearer) or +1 (farther).
  double ForSign(int sign) const { return sign < 0 ? nearer : farther; }
  // Half the gap between the roots (0 when clamped).
  double HalfGap() const { return 0.5 * (farther - nearer); }
};

// Which root (-1 nearer, +1 farther) lies closer to a known dz, e.g. the
// ground truth. Note that under perspective the roots are not symmetric
// about 0, so this is not always the sign of dz.
int RootClosestTo(const DepthRoots& roots, double dz);

// The sign that selects the true child position: roots solved from the
// exact 3D points (camera axes) seen by a camera with scale constant k.
int TrueRootSign(const Eigen::Vector3d& parent, const Eigen::Vector3d& child, double k);

// Perspective (Eq. 5). Inline: the sequence lifter's look-aheads call it
// tens of times per frame.
inline DepthRoots SolveChildDepth(const Eigen::Vector2d& p, double sp, const Eigen::Vector2d& c,
                                  double length, double k) {
  const double a = sp * (p.x() - c.x());
  const double b = sp * (p.y() - c.y());
  const double A = 1.0 + k * k * c.squaredNorm();
  const double B = -2.0 * k * (a * c.x() + b * c.y());
  const double C = a * a + b * b - length * length;
  const double mid = -B / (2.0 * A);
  const double disc = mid * mid - C / A;  // (B^2 - 4AC) / 4A^2
  DepthRoots r;
  r.discriminant = disc;
  if (disc < 0) {
    r.nearer = r.farther = mid;
    r.clamped = true;
    return r;
  }
  const double half = std::sqrt(disc);
  r.nearer = mid - half;
  r.farther = mid + half;
  return r;
}

// Scaled orthographic (§6.4, Taylor 2000): every point has scale `s`,
// dz = ±sqrt(L^2 - s^2 |Δuv|^2), 0 (clamped) when negative.
DepthRoots SolveChildDepthOrthographic(const Eigen::Vector2d& parent_uv,
                                       const Eigen::Vector2d& child_uv, double length,
                                       double s);

}  // namespace monocap
