// Comparing a run's poses.json with ground truth in the same format
// (`monocap eval`): the paper's average pixel error per joint (Eq. 19,
// Table 3), MPJPE after root alignment and PA-MPJPE.
//
// Conventions: frames are matched by their index; only frames present in
// both are compared, and only joints valid in both. When the estimate is in
// relative units and the truth in metres, the estimate is first scaled by
// the ratio of their summed segment lengths (reported as scale_aligned).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "monocap/eval/metrics.h"
#include "monocap/io/poses_io.h"

namespace monocap {

struct PoseEvaluation {
  int frames = 0;           // scored: in both files, every joint valid in both
  int estimate_frames = 0;  // the run's
  int common_frames = 0;    // the run's with a frame of the truth
  bool scale_aligned = false;
  bool metric = false;  // 3D errors in metres (else the truth's units)
  PoseErrorReport error3d;
  PixelErrorReport pixels;
  std::string ToMarkdown() const;  // a Table-3-like table per joint
  nlohmann::json ToJson() const;
};

PoseEvaluation EvaluatePoses(const PosesFile& estimate, const PosesFile& truth);

}  // namespace monocap
