// Error measures for lifted and tracked motion.
//
// Conventions: 3D errors are Euclidean distances in the units of the inputs
// (metres for metric data), averaged over the joints given (all 16 unless
// a subset is passed) and then over frames.
// - MPJPE after root alignment: both poses translated so their pelvis is at
//   the origin.
// - PA-MPJPE: the estimate aligned to the truth by the best similarity
//   transform (rotation, translation, scale; Umeyama 1991) per frame.
// - Average pixel error (paper Eq. 19): per joint, the mean over frames of
//   the image distance to the ground truth.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "monocap/kinematics/kinematics.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

double RootAlignedError(const JointPositions& estimate, const JointPositions& truth);
double ProcrustesAlignedError(const JointPositions& estimate, const JointPositions& truth);

struct ErrorStats {
  double mean = 0.0;
  double median = 0.0;
  double max = 0.0;
  int count = 0;
};
ErrorStats Summarise(std::vector<double> values);

struct PoseErrorReport {
  ErrorStats mpjpe;      // root aligned, per frame
  ErrorStats pa_mpjpe;   // similarity aligned, per frame
  std::array<double, kNumJoints> per_joint_mpjpe{};  // mean over frames, root aligned
};
PoseErrorReport Evaluate3D(const std::vector<JointPositions>& estimate,
                           const std::vector<JointPositions>& truth);

using ImagePoints = std::array<Eigen::Vector2d, kNumJoints>;
struct PixelErrorReport {
  std::array<double, kNumJoints> average{};  // Eq. 19 per joint
  std::array<double, kNumJoints> max{};
  double limb_mean = 0.0;  // mean over elbows, wrists, knees, ankles
  int frames = 0;
};
PixelErrorReport EvaluatePixels(const std::vector<ImagePoints>& estimate,
                                const std::vector<ImagePoints>& truth);

// Elbows, wrists, knees, ankles: the joints of the paper's Table 3.
const std::array<int, 8>& LimbJoints();

}  // namespace monocap
