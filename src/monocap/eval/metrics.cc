#include "monocap/eval/metrics.h"

#include <algorithm>
#include <numeric>

#include <Eigen/Geometry>

#include "monocap/util/error.h"

namespace monocap {

double RootAlignedError(const JointPositions& e, const JointPositions& t) {
  double sum = 0;
  for (int j = 0; j < kNumJoints; ++j) sum += ((e[j] - e[kPelvis]) - (t[j] - t[kPelvis])).norm();
  return sum / kNumJoints;
}

double ProcrustesAlignedError(const JointPositions& e, const JointPositions& t) {
  Eigen::Matrix<double, 3, kNumJoints> src, dst;
  for (int j = 0; j < kNumJoints; ++j) {
    src.col(j) = e[j];
    dst.col(j) = t[j];
  }
  const Eigen::Matrix4d m = Eigen::umeyama(src, dst, true);
  double sum = 0;
  for (int j = 0; j < kNumJoints; ++j)
    sum += ((m.topLeftCorner<3, 3>() * src.col(j) + m.topRightCorner<3, 1>()) - dst.col(j)).norm();
  return sum / kNumJoints;
}

ErrorStats Summarise(std::vector<double> v) {
  ErrorStats s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  std::sort(v.begin(), v.end());
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.max = v.back();
  return s;
}

PoseErrorReport Evaluate3D(const std::vector<JointPositions>& est,
                           const std::vector<JointPositions>& truth) {
  if (est.size() != truth.size())
    ThrowInputError("evaluation: ", est.size(), " estimated frames but ", truth.size(),
                    " ground-truth frames");
  PoseErrorReport r;
  std::vector<double> m, pa;
  for (size_t i = 0; i < est.size(); ++i) {
    m.push_back(RootAlignedError(est[i], truth[i]));
    pa.push_back(ProcrustesAlignedError(est[i], truth[i]));
    for (int j = 0; j < kNumJoints; ++j)
      r.per_joint_mpjpe[j] +=
          ((est[i][j] - est[i][kPelvis]) - (truth[i][j] - truth[i][kPelvis])).norm() / est.size();
  }
  r.mpjpe = Summarise(m);
  r.pa_mpjpe = Summarise(pa);
  return r;
}

const std::array<int, 8>& LimbJoints() {
  static const std::array<int, 8> j = {kRightElbow, kRightWrist, kRightKnee, kRightAnkle,
                                       kLeftElbow,  kLeftWrist,  kLeftKnee,  kLeftAnkle};
  return j;
}

PixelErrorReport EvaluatePixels(const std::vector<ImagePoints>& est,
                                const std::vector<ImagePoints>& truth) {
  if (est.size() != truth.size())
    ThrowInputError("evaluation: ", est.size(), " estimated frames but ", truth.size(),
                    " ground-truth frames");
  PixelErrorReport r;
  r.frames = static_cast<int>(est.size());
  if (est.empty()) return r;
  for (size_t i = 0; i < est.size(); ++i)
    for (int j = 0; j < kNumJoints; ++j) {
      const double d = (est[i][j] - truth[i][j]).norm();
      r.average[j] += d / est.size();
      r.max[j] = std::max(r.max[j], d);
    }
  for (int j : LimbJoints()) r.limb_mean += r.average[j] / LimbJoints().size();
  return r;
}

}  // namespace monocap
