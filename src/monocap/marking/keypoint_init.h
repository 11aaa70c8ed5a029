// Automatic initialisation from another detector's keypoints: the tracking
// initialisation file (io/init_io.h) made from a frame of 2D keypoints
// (OpenPose, COCO or monocap's own JSON, io/keypoints_io.h) instead of the
// joints being clicked on (marking_session.h).
//
// Conventions: pixel coordinates of the frame (x right, y down, origin at the
// top-left pixel's corner); a frame is named by its `index` (the video frame
// number the keypoints carry), never by its position in the sequence. A
// joint counts as detected when it is present with confidence >=
// `min_confidence` and lies inside the image (edges included), as an
// initialisation file's joints must. Widths are left to the appearance
// model's defaults (DefaultWidthFractions of each segment's image length).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "monocap/io/init_io.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/skeleton/keypoints.h"

namespace monocap {

// How far outside the image ReadInitSource lets the keypoint reader accept a
// point (pixels); such a point still keeps its frame from starting the
// tracking.
inline constexpr double kInitOutsideTolerancePx = 1e6;

struct KeypointInitOptions {
  // The keypoint frame (its index) to start from; unset: the first frame in
  // which all 16 joints are detected.
  std::optional<int> frame;
  // Detector confidence a joint needs (OpenPose's and COCO results' scores,
  // monocap's own JSON's third number, 1 when absent; COCO annotations give
  // 1). Tracking from a badly
  // placed joint goes wrong from the first frame, so this is stricter than
  // the reader's own threshold (KeypointReadOptions::min_confidence 0.05).
  double min_confidence = 0.3;
  std::string Check() const;
};

struct KeypointInit {
  InitFile init;
  // Frames in which all 16 joints are detected.
  int complete_frames = 0;
  // How the frame was chosen: "given frame" or "first complete frame".
  std::string rule;
};

// InputError naming the keypoints' source, the frame and the joints that
// fail: no frame with all 16 joints detected, a given frame that is not in
// the keypoints or lacks a joint (missing, below min_confidence, outside
// the image), an image size that is not positive.
KeypointInit InitFromKeypoints(const KeypointSequence& keypoints,
                               const KeypointInitOptions& options = {});

// Whether `path` holds keypoints rather than an initialisation file, by
// content: a folder (per-frame files), a .txt file (YOLO pose labels), a
// JSON array (COCO results, MMPose's and OpenPifPaf's predictions), or an
// object with "frames", "people", "annotations", "images", "instance_info"
// (MMPose's demo scripts) or "predictions" (the first of OpenPifPaf's video
// lines) and no "joints" is keypoints; anything else (also a file that cannot be
// read or parsed, whose reader then says why) is an initialisation file. The
// file is scanned, not built in memory.
bool IsKeypointInput(const std::filesystem::path& path);

// An initialisation given either way: an initialisation file (INIT.json,
// ReadInitFile), or keypoints in any format ReadKeypoints reads (an OpenPose
// folder or file, COCO JSON, monocap's keypoints JSON; IsKeypointInput tells
// them apart) turned into one by InitFromKeypoints. `read` gives what some
// keypoint formats lack (the image size, the frame rate, the format); its
// confidence threshold is replaced by options.min_confidence and its
// outside tolerance raised to kInitOutsideTolerancePx. `options` applies to
// keypoints only: options.frame with an initialisation file is an
// InputError.
struct InitSource {
  InitFile init;
  std::optional<KeypointInit> from_keypoints;  // set when made from keypoints
  std::string keypoint_format;  // the format read: "openpose", "coco", "monocap" (keypoints)
  PersonChoiceSummary people;   // which detected person was taken (OpenPose, COCO)
};
InitSource ReadInitSource(const std::filesystem::path& path, const KeypointReadOptions& read = {},
                          const KeypointInitOptions& options = {});
// ReadInitSource's keypoint half, for a `path` already known to hold
// keypoints (IsKeypointInput).
InitSource ReadKeypointInit(const std::filesystem::path& path, const KeypointReadOptions& read = {},
                            const KeypointInitOptions& options = {});

}  // namespace monocap
