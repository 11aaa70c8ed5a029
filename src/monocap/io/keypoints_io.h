// Reading 2D keypoints: the project's own JSON, OpenPose output folders
// (BODY_25 and COCO-18, `pose_keypoints_2d`) and COCO keypoint JSON (17
// joints). docs/formats.md documents each and the mapping to our 16 joints.
//
// Conventions: pixels, origin top-left; a joint absent, or with a confidence
// below the threshold, is std::nullopt. Every reader rejects malformed input
// with an InputError naming the file and the place in it (frame, joint,
// JSON path) and what was expected; coordinates outside the image (beyond
// `outside_tolerance_px`) and non-finite values are errors too.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "monocap/skeleton/keypoints.h"

namespace monocap {

enum class KeypointFormat { kAuto, kMonocap, kOpenPose, kCoco };
// "auto", "monocap", "openpose", "coco".
KeypointFormat KeypointFormatFromName(const std::string& name);

struct KeypointReadOptions {
  KeypointFormat format = KeypointFormat::kAuto;
  // Joints with a lower confidence are treated as missing.
  double min_confidence = 0.05;
  // Image size for formats that do not carry one (OpenPose); 0 = unknown,
  // which is an error for OpenPose input.
  int image_width = 0;
  int image_height = 0;
  // Frame rate for formats that do not carry one (OpenPose, COCO).
  double fps = 30.0;
  // How far outside the image a coordinate may lie before it is an error.
  double outside_tolerance_px = 0.0;
  std::string Check() const;
};

// `path` is a file (own JSON or COCO JSON) or a folder (OpenPose per-frame
// files *_keypoints.json, in frame-number order). kAuto looks at the content.
KeypointSequence ReadKeypoints(const std::filesystem::path& path,
                               const KeypointReadOptions& options = {});

// The project's own format (docs/formats.md), written atomically.
void WriteKeypointsJson(const std::filesystem::path& path, const KeypointSequence& sequence);
nlohmann::json KeypointsToJson(const KeypointSequence& sequence);
// Parses the project's own format from JSON already read; `source` names it in messages.
KeypointSequence KeypointsFromJson(const nlohmann::json& json, const std::string& source,
                                   const KeypointReadOptions& options = {});

}  // namespace monocap
