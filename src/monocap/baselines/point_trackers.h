// Baseline 2D trackers for the 16 joints (the tracking issue's comparison):
// every joint is tracked on its own from the first frame's marks, with no
// skeleton, no appearance model and no 3D. docs/baselines.md.
//
// Conventions:
// - Pixels as skeleton.h (origin top-left). Frames are 8-bit BGR; the point
//   trackers convert to grey themselves (inside the timed update).
// - Methods:
//   csrt  — one cv::TrackerCSRT per joint on a square box of side
//           box_fraction x the person's height (PersonHeightPx of the init
//           joints, at least min_box_px) centred on the joint; the joint is
//           the box's centre plus the initial offset when the box had to be
//           shifted to fit the image.
//   kcf   — the same with cv::TrackerKCF, Params::detect_thresh = 0 (its
//           default 0.5 declares nearly every joint lost and freezes it).
//   lk    — pyramidal Lucas-Kanade (cv::calcOpticalFlowPyrLK) frame to frame.
//   dis   — dense DIS optical flow (cv::DISOpticalFlow, preset MEDIUM or FAST)
//           frame to frame, bilinearly sampled at each joint.
//   still — the first frame's joints held ("standing still").
// - When a tracker reports failure for a joint (CSRT/KCF update false, LK
//   status 0, a point leaving the image) the joint keeps its last position
//   and is flagged `lost` in that frame; the tracker keeps running.
// - Timing (ms) of the tracker's update for all 16 joints, decoding
//   excluded: wall clock, and the calling thread's CPU time
//   (CLOCK_THREAD_CPUTIME_ID), which a busy machine inflates much less and
//   which equals the wall time on an idle one when cv::setNumThreads(1) (the
//   caller sets the threads). Decoding: wall and process CPU time (FFmpeg
//   decodes on its own threads).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "monocap/eval/metrics.h"
#include "monocap/io/init_io.h"
#include "monocap/video/video_source.h"

namespace monocap {

enum class BaselineMethod { kCsrt, kKcf, kLucasKanade, kDis, kStill };
std::string BaselineName(BaselineMethod method);  // "csrt", "kcf", "lk", "dis", "still"
// InputError naming the value and the valid names when unknown.
BaselineMethod BaselineFromName(const std::string& name);
// "csrt,kcf,lk" -> methods, in order, without repeats; InputError on unknown names.
std::vector<BaselineMethod> ParseBaselineList(const std::string& comma_separated);
const std::vector<BaselineMethod>& AllBaselines();

struct BaselineOptions {
  // csrt / kcf
  double box_fraction = 0.08;
  int min_box_px = 12;
  // lk
  int lk_window_px = 31;
  int lk_levels = 3;
  int lk_iterations = 30;
  double lk_epsilon = 0.01;
  // dis: "medium" or "fast" (or "ultrafast")
  std::string dis_preset = "medium";
  std::string Check() const;  // empty if valid
};

using JointFlags = std::array<bool, kNumJoints>;

class JointTracker {
 public:
  virtual ~JointTracker() = default;
  // The first frame and its joints; InputError naming the joint when its box
  // cannot be placed (joint outside the image).
  virtual void Init(const cv::Mat& frame, const ImagePoints& joints) = 0;
  // The joints in the next frame; *lost (may be null) flags joints that the
  // tracker lost in this frame.
  virtual ImagePoints Update(const cv::Mat& frame, JointFlags* lost) = 0;
};

// The CSRT/KCF box side comes from the init joints (PersonHeightPx, at Init).
std::unique_ptr<JointTracker> MakeJointTracker(BaselineMethod method,
                                               const BaselineOptions& options);

// One method's output on a video.
struct BaselineTrack {
  std::string name;
  std::vector<int> frame_indices;
  std::vector<ImagePoints> points;
  std::vector<JointFlags> lost;
  double init_ms = 0.0;
  double ms_per_frame = 0.0;      // mean update wall time over frames after the first
  double cpu_ms_per_frame = 0.0;  // the same, the thread's CPU time
};

struct BaselineRunOptions {
  std::vector<BaselineMethod> methods = AllBaselines();
  BaselineOptions trackers;
  // Frames (and the init joints) are resized by this factor before tracking
  // (cv::INTER_AREA); points are reported in the video's own pixels.
  double scale = 1.0;
  int max_frames = -1;  // frames from the init frame on; -1 = all
  std::string Check() const;
};

struct BaselineRunResult {
  std::vector<BaselineTrack> tracks;  // in the order of `methods`
  int width = 0, height = 0;          // the video's
  int tracked_width = 0, tracked_height = 0;  // after `scale`
  int frames = 0;                      // tracked frames, the init frame included
  double decode_ms_per_frame = 0.0;    // VideoSource::Next alone, every frame read
  double decode_cpu_ms_per_frame = 0.0;  // the same, process CPU time (all threads)
  double resize_ms_per_frame = 0.0;    // 0 when scale == 1
};

// Decodes the video once and runs every method in lock step on each frame
// from init.frame on (earlier frames are decoded and skipped); `progress`,
// when given, after each frame (frames done, the total expected or -1).
// InputError when the video ends before init.frame, or init's image size
// differs from the video's.
BaselineRunResult RunBaselines(VideoSource& video, const InitFile& init,
                               const BaselineRunOptions& options,
                               const std::function<void(int done, int total)>& progress = {});

// A track as poses.json: only `image` is meaningful. Every joint is valid
// (a lost joint holds its position; "rule": "lost" marks it, else
// "tracked"), camera/scale/dz are 0, and metadata has "image_only": true,
// "projection_model": "none", "method", "ms_per_frame", "cpu_ms_per_frame",
// "init_ms" and a
// camera with k = 0 (focal_px null).
void WriteImageOnlyPoses(const std::filesystem::path& path, const BaselineTrack& track, int width,
                         int height, double fps, const std::string& source,
                         const nlohmann::json& extra = nlohmann::json::object());

}  // namespace monocap
