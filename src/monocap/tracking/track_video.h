// Tracking a whole video from one initialised frame, and writing what
// `monocap track` writes: the pipeline behind the command as one library
// call (docs/tracking.md; the files in docs/formats.md).
//
// Conventions: frames are the video's frame numbers (0 = its first); the
// initialisation's frame is the first frame tracked (frames before it are
// skipped) and counts as one of `max_frames`. OUTDIR gets poses.json,
// poses.csv and motion.bvh (WriteMotionOutputs, the per-joint tracking
// figures in metadata.tracking), overlay.mp4 (DrawOverlay on every tracked
// frame) and overlay_NNNNN.png for the frames asked for, and init.json when
// the initialisation was made from keypoints. Nothing is created in OUTDIR
// before the marked frame is found and the appearance model is built, so an
// initialisation that cannot start leaves no folder. Stopped by `stop`, the
// frames done are written with metadata.complete = false.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/camera/camera.h"
#include "monocap/io/init_io.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/tracking/ensemble_tracker.h"
#include "monocap/tracking/tracker.h"
#include "monocap/video/video_source.h"

namespace monocap {

// How the 3D of the tracked frames is made.
enum class TrackLift {
  kTracker,   // the tracker's own (the paper's): each frame's chosen candidates
  kSequence,  // the tracked 2D lifted again by the sequence lifter
};

struct TrackVideoOptions {
  TrackerOptions tracker;
  EnsembleOptions ensemble;
  InitialBodyOptions body;
  int max_frames = 0;  // frames to track, the marked one included (0: all)
  bool write_overlay = true;            // OUTDIR/overlay.mp4
  std::vector<int> overlay_png_frames;  // also OUTDIR/overlay_NNNNN.png (video frame numbers)
  TrackLift lift = TrackLift::kTracker;
  bool lengths_from_video = false;  // kSequence: lengths estimated from the tracked 2D
  std::string Check() const;
};

// What the video and its initialisation are, and how they were obtained
// (recorded in poses.json's metadata).
struct TrackVideoInput {
  std::string video_name;      // metadata.source
  InitFile init;               // the marked frame's joints (and widths)
  std::string init_name;       // metadata.tracking.init: where `init` came from
  // Set when `init` was made from another detector's keypoints: written to
  // OUTDIR/init.json, with this object as metadata.tracking.init_from_keypoints
  // ("init_file" added).
  std::optional<nlohmann::json> init_from_keypoints;
  Camera camera;
  std::string camera_source;    // metadata.camera_source: how the camera was set
  std::string skeleton_source;  // metadata.skeleton_source
};

struct TrackVideoCallbacks {
  // After each frame: frames done and the total expected (-1: unknown).
  std::function<void(int done, int total)> progress;
  // Asked before each frame; true stops the run: while the frames before
  // the marked one are skipped, with Interrupted and nothing written; once
  // tracking has begun, with the frames done written, marked incomplete.
  std::function<bool()> stop;
  // Once, when tracking ends and the outputs are about to be written (a
  // caller stops listening for `stop` there).
  std::function<void()> tracking_ended;
};

struct TrackVideoResult {
  TrackSummary tracking;     // over the frames returned
  int frames = 0;            // tracked, the marked one included
  int first_index = -1, last_index = -1;  // the first (marked) and last frame numbers kept
  double tracking_seconds = 0;  // in the tracker only (decoding and writing excluded)
  double wall_seconds = 0;      // the whole call: skipping, building, tracking, writing
  bool stopped = false;         // by `stop`: the outputs are marked incomplete
  MotionOutputFiles files;
  std::optional<std::filesystem::path> overlay_video;
  std::vector<int> overlay_pngs_written;  // frame numbers
  std::vector<int> overlay_pngs_missing;  // asked for but not tracked
  double TrackingFps() const { return tracking_seconds > 0 ? (frames - 1) / tracking_seconds : 0; }
};

// InputError naming what is wrong: options that fail Check(), an image size
// of `input.init` or `input.camera` other than the video's, a marked frame
// the video lacks, an
// initialisation the appearance model cannot be built from (the message
// starts with input.init_name), an output folder that cannot be made.
TrackVideoResult TrackVideo(VideoSource& video, const TrackVideoInput& input,
                            const TrackVideoOptions& options,
                            const std::filesystem::path& out_dir,
                            const TrackVideoCallbacks& callbacks = {});

}  // namespace monocap
