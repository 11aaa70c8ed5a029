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

struct KeypointInitOptions {
  // The keypoint frame (its index) to start from; unset: the first frame in
  // which all 16 joints are detected.
  std::optional<int> frame;
  // Detector confidence a joint needs (OpenPose's and COCO results' scores;
  // monocap's own JSON and COCO annotations give 1). Tracking from a badly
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

// An initialisation given either way: an initialisation file (INIT.json), or
// keypoints in any format ReadKeypoints reads (an OpenPose folder or file,
// COCO JSON, monocap's keypoints JSON), turned into one by
// InitFromKeypoints. Told apart by content: a folder, a JSON array, or an
// object with "frames", "people", "annotations" or "images" is keypoints;
// anything else is read as an initialisation file (and its errors say what
// that format expects). `read` (the image size OpenPose files lack, the
// format) and `options` apply to keypoints only; an initialisation file with
// options.frame set is an InputError.
// Whether `path` holds keypoints (as ReadInitSource tells them apart) rather
// than an initialisation file. InputError when it cannot be read.
bool IsKeypointInput(const std::filesystem::path& path);

struct InitSource {
  InitFile init;
  std::optional<KeypointInit> from_keypoints;  // set when made from keypoints
  std::string keypoint_format;                 // "openpose", "coco", "monocap" (keypoints)
};
InitSource ReadInitSource(const std::filesystem::path& path, const KeypointReadOptions& read = {},
                          const KeypointInitOptions& options = {});

}  // namespace monocap
