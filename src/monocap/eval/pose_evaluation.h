// Comparing a run's poses.json with ground truth in the same format
// (`monocap eval`): the paper's average pixel error per joint (Eq. 19,
// Table 3), MPJPE after root alignment and PA-MPJPE.
//
// Conventions: frames are matched by their index; only frames present in
// both are compared, and only joints valid in both. When the estimate is in
// relative units and the truth in metres, the estimate is first scaled by
// the ratio of their summed segment lengths (reported as scale_aligned).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/eval/metrics.h"
#include "monocap/io/poses_io.h"

namespace monocap {

struct PoseEvaluation {
  // What the figures need said with them (an incomplete run, two frame
  // rates): a title and a sentence each, before the tables (and on stderr
  // from `monocap eval`).
  struct Note {
    std::string title, text;
  };
  std::vector<Note> notes;
  bool estimate_complete = true;            // the estimate's metadata.complete
  std::optional<double> estimate_fps, truth_fps;  // their metadata.fps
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
// The same for files named `estimate_name` and `truth_name` (as `monocap
// eval` scores them): InputError when both say their image size and the
// sizes differ (pixel errors of another video's truth mean nothing); notes
// for an incomplete estimate and for two frame rates.
PoseEvaluation EvaluatePoses(const PosesFile& estimate, const std::string& estimate_name,
                             const PosesFile& truth, const std::string& truth_name);

// A sentence when the two rates are known and differ: frames are matched by
// index, so an index may not be the same instant in both.
std::optional<std::string> FrameRateMismatch(const std::string& estimate_name,
                                             const std::optional<double>& estimate_fps,
                                             const std::string& truth_name,
                                             const std::optional<double>& truth_fps);

}  // namespace monocap
