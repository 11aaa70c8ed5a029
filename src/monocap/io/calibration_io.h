// calibration.json: what `monocap calibrate` writes and `--calibration`
// reads (docs/formats.md, "calibration.json").
//
// Conventions: k = 1 / f per pixel of the calibrated image (image_size
// [width, height]); the principal point is the image centre unless the
// reader of a camera sets it.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "monocap/camera/calibration.h"
#include "monocap/camera/camera.h"

namespace monocap {

// Where a calibration came from, for its file.
struct CalibrationSource {
  std::string source;            // the keypoint file
  std::string skeleton_source;   // how the lengths were set
  int width = 0, height = 0;     // the calibrated image
  double marking_sigma_px = 1.0; // the marking noise the uncertainty assumes
};

// The file's object for one frame and one triple (paper §3.3.2) and for the
// robust estimate over many.
nlohmann::json CalibrationToJson(const KCalibration& calibration, int frame,
                                 const LinkedSegments& segments, const CalibrationSource& from);
nlohmann::json CalibrationToJson(const RobustKSummary& summary, const CalibrationSource& from);

// Written atomically, with two-space indentation.
void WriteCalibrationFile(const std::filesystem::path& path, const nlohmann::json& calibration);

// The camera of a width x height image from a calibration file: InputError
// naming the file when it is malformed, has no number "k", a k no lens
// has, or an image_size other than width x height (k is in its pixels).
Camera ReadCalibrationCamera(const std::filesystem::path& path, int width, int height);

}  // namespace monocap
