#include "monocap/lifting/depth.h"

#include <cmath>

namespace monocap {

int RootClosestTo(const DepthRoots& r, double dz) {
  return std::abs(dz - r.nearer) <= std::abs(dz - r.farther) ? -1 : 1;
}

int TrueRootSign(const Eigen::Vector3d& parent, const Eigen::Vector3d& child, double k) {
  const double sp = k * parent.z(), sc = k * child.z();
  const DepthRoots r = SolveChildDepth(parent.head<2>() / sp, sp, child.head<2>() / sc,
                                       (child - parent).norm(), k);
  return RootClosestTo(r, child.z() - parent.z());
}

DepthRoots SolveChildDepthOrthographic(const Eigen::Vector2d& p, const Eigen::Vector2d& c,
                                       double length, double s) {
  const double d2 = length * length - s * s * (p - c).squaredNorm();
  DepthRoots r;
  r.discriminant = d2;
  if (d2 < 0) {
    r.clamped = true;
    return r;
  }
  const double h = std::sqrt(d2);
  r.nearer = -h;
  r.farther = h;
  return r;
}

}  // namespace monocap
