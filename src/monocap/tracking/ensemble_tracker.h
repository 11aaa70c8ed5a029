// Several trackers over one video, combined frame by frame (`monocap track
// --ensemble K`, docs/tracking.md §3.3).
//
// Conventions: image points in pixels (as Tracker). The members are Trackers
// with the same options but for the fast search's coarse pixel budget
// (member 0 keeps the given options; the others take
// EnsembleOptions::pixel_budgets in order, skipping a budget already used),
// each run on its own from the marked frame (no member sees
// another's result). Per frame the members' image points are combined by
// the per-joint median, and the member whose 16 points lie nearest it (the
// smallest sum of distances; ties to the lower index) gives the frame: its
// 2D, 3D, angles and match figures, so every output frame is one tracker's
// consistent skeleton. Why: the tracker's path through a video is chaotic
// (a pixel's difference on one frame can end in another basin later), so
// members that differ only in which pixels the coarse search samples lose
// their joints on different frames, and the frame nearest their median is
// right more often than any one member (docs/tracking.md §3.3, §4.1).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "monocap/tracking/tracker.h"

namespace monocap {

struct EnsembleOptions {
  int members = 1;  // 1: the single tracker, unchanged; not 2 (see Check)
  // Coarse pixel budgets per segment (TrackerOptions::pixel_budget) for
  // members 1, 2, ...: taken in order, a budget already used skipped;
  // member 0 keeps the tracker options' own. At least `members` entries.
  std::vector<int> pixel_budgets = {64, 96, 128, 160, 256, 48, 80, 112, 192};
  int num_threads = -1;  // members tracked in parallel (-1: every core)
  std::string Check() const;
};

// How one frame was combined.
struct EnsembleChoice {
  int chosen = 0;  // the member whose frame was taken
  // Per joint: the members' mean distance to their median, pixels (how much
  // they disagree; 0 with one member).
  std::array<double, kNumJoints> spread_px{};
};

class EnsembleTracker {
 public:
  // Builds every member on the marked frame; InputError as Tracker's, or
  // for options that fail EnsembleOptions::Check().
  EnsembleTracker(const cv::Mat& first_frame, const InitFile& init, const Camera& camera,
                  const TrackerOptions& options = {}, const InitialBodyOptions& body_options = {},
                  const EnsembleOptions& ensemble = {});

  const TrackedFrame& InitialFrame() const { return members_.front().InitialFrame(); }
  // Tracks the next frame with every member and returns the combined one.
  // After an exception (e.g. a frame of another size) the members may be
  // out of step: do not track further with this object.
  TrackedFrame Track(const cv::Mat& frame, int index, EnsembleChoice* choice = nullptr);

  int size() const { return static_cast<int>(members_.size()); }
  const Tracker& member(int k) const { return members_[k]; }
  // Member 0's skeleton, camera and options (every member has the same
  // skeleton and camera; only the pixel budget differs).
  const Skeleton& skeleton() const { return members_.front().skeleton(); }
  const TrackerOptions& options() const { return members_.front().options(); }
  // The budgets the members use, member 0 first.
  std::vector<int> PixelBudgets() const;
  // Over the returned frames: frames, poor joints, mean match distance (as
  // Tracker::summary() over its own frames); candidates summed over the
  // members; member 0's first root scale.
  TrackSummary summary() const;

 private:
  std::vector<Tracker> members_;
  EnsembleOptions ensemble_;
  int frames_ = 0, poor_joints_ = 0;
  double distance_sum_ = 0;  // sum over the returned frames of their mean match distance
};

}  // namespace monocap
