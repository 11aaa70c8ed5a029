// The comparison table of 2D tracking runs against 2D truth (a Table-3-like
// table of the paper, §6.4): rows = joints, columns = runs (the baselines of
// point_trackers.h and any poses.json, e.g. `monocap track` output).
//
// Conventions:
// - Frames are matched by index; the evaluation uses the truth frames that
//   the run also has (a run lacking some truth frames is evaluated on the
//   rest; `frames` says how many). A joint a run marks invalid in a frame
//   takes its last valid position (the first frame's for a leading gap; a
//   joint never valid is an InputError) — what a held tracker would show.
// - Per joint: the average pixel error over frames (Eq. 19, EvaluatePixels)
//   and the frames it is "lost" in, an error above lost_fraction x the
//   person's height (default 15%), with the longest run of consecutive lost
//   frames. Limb mean: over elbows, wrists, knees, ankles (LimbJoints), also
//   as a percentage of the person's height.
// - Timing fields are optional (a run read back from a file takes its
//   metadata's "ms_per_frame" / "cpu_ms_per_frame" when present, else the
//   wall time 1000 / metadata.tracking.summary.tracking_fps of `monocap
//   track`).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/eval/metrics.h"
#include "monocap/io/poses_io.h"

namespace monocap {

struct NamedRun {
  std::string name;
  std::vector<int> frame_indices;
  std::vector<ImagePoints> points;
  std::vector<std::array<bool, kNumJoints>> valid;  // empty: all valid
  std::optional<double> ms_per_frame;      // wall
  std::optional<double> init_ms;
  std::string source;  // file or method, for the report
  std::optional<double> cpu_ms_per_frame;  // the tracking thread's CPU time
};

// A run from a poses.json (image positions and valid flags).
NamedRun RunFromPoses(const std::string& name, const PosesFile& poses, const std::string& source);

struct RunEvaluation {
  std::string name, source;
  int frames = 0;
  PixelErrorReport pixels;
  double all_mean = 0.0;       // mean of the 16 joints' averages
  double limb_mean_pct = 0.0;  // pixels.limb_mean / height x 100
  std::array<int, kNumJoints> lost_frames{};
  std::array<int, kNumJoints> longest_lost_run{};
  int limb_lost_frames = 0;    // summed over the limb joints
  int longest_lost_limb = 0;   // worst limb joint's longest run
  std::optional<double> ms_per_frame, init_ms, cpu_ms_per_frame;
};

struct BaselineTableOptions {
  double person_height_px = 0.0;  // required (> 0)
  double lost_fraction = 0.15;
  std::string title = "2D tracking against ground truth";
  std::optional<double> decode_ms_per_frame;      // wall
  std::optional<double> decode_cpu_ms_per_frame;  // process CPU (decoder threads)
  std::vector<std::string> notes;  // printed under the title
  std::string Check() const;
};

struct BaselineReport {
  BaselineTableOptions options;
  int truth_frames = 0;
  std::vector<RunEvaluation> runs;
  double LostThresholdPx() const { return options.lost_fraction * options.person_height_px; }
  std::string ToMarkdown() const;
  nlohmann::json ToJson() const;
};

// InputError naming the run when it shares no frame with the truth, or a
// joint is never valid.
BaselineReport EvaluateRuns(const std::vector<NamedRun>& runs, const std::vector<int>& truth_frames,
                            const std::vector<ImagePoints>& truth,
                            const BaselineTableOptions& options);

}  // namespace monocap
