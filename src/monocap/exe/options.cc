#include "options.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "monocap/io/atomic_file.h"
#include "monocap/io/calibration_io.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/util/error.h"
#include "monocap/util/format.h"

namespace monocap::cli {

void CameraFlags::Add(CLI::App& app) {
  auto* f = app.add_option("--focal-px", focal_px, "Focal length in pixels (k = 1/f)");
  auto* v = app.add_option("--fov-deg", fov_deg, "Horizontal field of view in degrees");
  auto* c = app.add_option("--calibration", calibration,
                           "calibration.json written by `monocap calibrate`");
  f->excludes(v)->excludes(c);
  v->excludes(c);
  app.add_option("--cx", cx, "Principal point x in pixels (default: image centre)");
  app.add_option("--cy", cy, "Principal point y in pixels (default: image centre)");
}

Camera CameraFlags::Make(int width, int height, std::string* how) const {
  Camera cam;
  if (focal_px) {
    cam = Camera::FromFocalPx(width, height, *focal_px);
    *how = "focal length given";
  } else if (fov_deg) {
    cam = Camera::FromFovDeg(width, height, *fov_deg);
    *how = "field of view given";
  } else if (!calibration.empty()) {
    cam = ReadCalibrationCamera(calibration, width, height);
    *how = "calibrated (" + calibration + ")";
  } else {
    cam = Camera::FromFovDeg(width, height, Camera::kDefaultFovDeg);
    *how = "default field of view (60 deg): give --focal-px, --fov-deg or --calibration";
  }
  if (cx) cam.cx = *cx;
  if (cy) cam.cy = *cy;
  if (const std::string e = cam.Validate(); !e.empty()) ThrowInputError("camera: ", e);
  return cam;
}

void SkeletonFlags::Add(CLI::App& app) {
  auto* s = app.add_option("--skeleton", skeleton_file,
                           "Skeleton file with the performer's segment lengths");
  auto* l = app.add_option("--lengths-from-frame", lengths_from_frame,
                           "Estimate the lengths from this frame, in which the body is parallel "
                           "to the image (paper 4.1, scaled by the lower arm)");
  s->excludes(l);
  app.add_option("--height-m", height_m,
                 "Performer's height in metres: 3D comes out in metres");
}

Skeleton SkeletonFlags::Make(const KeypointSequence& keypoints, std::string* how) const {
  Skeleton sk;
  *how = "Table 2 default lengths";
  if (!skeleton_file.empty()) {
    sk = ReadSkeletonFile(skeleton_file);
    *how = "from " + skeleton_file;
  } else if (lengths_from_frame) {
    const KeypointFrame* frame = nullptr;
    for (const auto& f : keypoints.frames)
      if (f.index == *lengths_from_frame) frame = &f;
    if (!frame)
      ThrowInputError(keypoints.source, ": --lengths-from-frame ", *lengths_from_frame,
                      ": no such frame");
    try {
      sk = EstimateLengthsFromParallelFrame(frame->joints);
    } catch (const InputError& e) {
      ThrowInputError(keypoints.source, ": --lengths-from-frame ", *lengths_from_frame, ": ",
                      e.what());
    }
    *how = "estimated from frame " + std::to_string(*lengths_from_frame);
  }
  if (height_m) {
    if (const std::string e = Skeleton::CheckHeightMetres(*height_m); !e.empty())
      ThrowInputError("--height-m: ", e);
    sk = sk.WithHeightMetres(*height_m);
    *how += ", scaled to a height of " + std::to_string(*height_m) + " m";
  }
  return sk;
}

void KeypointFlags::Add(CLI::App& app, const std::string& help) {
  app.add_option("keypoints", path, help)->required();
  app.add_option("--format", format, "Keypoint format: auto, monocap, openpose, coco, mmpose, yolo, openpifpaf")
      ->capture_default_str();
  app.add_option("--image-size", image_size, "Image size WxH (needed for OpenPose, MMPose, OpenPifPaf, YOLO and COCO results input)");
  app.add_option("--min-confidence", min_confidence,
                 "Joints below this confidence are treated as missing")
      ->capture_default_str();
  app.add_option("--input-fps", fps, "Frame rate for formats that carry none")
      ->capture_default_str();
  app.add_option("--outside-tolerance-px", outside_tolerance_px,
                 "How far outside the image a joint may be before it is an error")
      ->capture_default_str();
  app.add_option("--person", person,
                 "OpenPose/COCO/MMPose/OpenPifPaf/YOLO with several people: follow (the performer, followed from the "
                 "first frame's largest person) or largest (each frame's largest on its own)")
      ->capture_default_str();
}

KeypointReadOptions KeypointFlags::Options() const {
  KeypointReadOptions o;
  o.format = KeypointFormatFromName(format);
  o.people.rule = PersonRuleFlag("--person", person);
  if (!(min_confidence >= 0 && min_confidence <= 1))
    ThrowInputError("--min-confidence: ", min_confidence, "; expected a confidence in [0, 1]");
  o.min_confidence = min_confidence;
  if (!(std::isfinite(fps) && fps > 0 && fps <= kMaxKeypointFps))
    ThrowInputError("--input-fps: ", fps, "; expected a frame rate above 0 and up to ",
                    kMaxKeypointFps);
  o.fps = fps;
  if (!(std::isfinite(outside_tolerance_px) && outside_tolerance_px >= 0 &&
        outside_tolerance_px <= kMaxOutsideTolerancePx))
    ThrowInputError("--outside-tolerance-px: ", outside_tolerance_px,
                    "; expected 0 to ", kMaxOutsideTolerancePx, " pixels");
  o.outside_tolerance_px = outside_tolerance_px;
  if (!image_size.empty()) {
    // Exactly digits, 'x', digits ("640x480x3" and "+640x+480" were read).
    const auto digits = [](std::string_view t) {
      return !t.empty() && t.size() <= 6 && t.find_first_not_of("0123456789") == std::string::npos;
    };
    const size_t x = image_size.find_first_of("xX");
    const std::string_view text(image_size);
    if (x == std::string::npos || !digits(text.substr(0, x)) || !digits(text.substr(x + 1)))
      ThrowInputError("--image-size: expected WxH with positive integers, got '", image_size, "'");
    const int w = std::stoi(image_size.substr(0, x)), h = std::stoi(image_size.substr(x + 1));
    if (w <= 0 || h <= 0)
      ThrowInputError("--image-size: expected WxH with positive integers, got '", image_size, "'");
    o.image_width = w;
    o.image_height = h;
  }
  return o;
}

KeypointSequence KeypointFlags::Read(PersonChoiceSummary* people, KeypointFormat* format) const {
  const KeypointReadOptions o = Options();
  KeypointSequence seq = ReadKeypoints(path, o, format, people);
  // A file that gives its own image size keeps it: a different --image-size
  // is a contradiction, not an override.
  if (o.image_width > 0 && (seq.width != o.image_width || seq.height != o.image_height))
    ThrowInputError(path, ": the file gives the image size ", seq.width, "x", seq.height,
                    ", --image-size gives ", o.image_width, "x", o.image_height,
                    "; expected them to agree (--image-size is for files without a size, such "
                    "as OpenPose's)");
  return seq;
}

void RefuseOverlappingPaths(const std::vector<NamedPath>& outputs,
                            const std::vector<NamedPath>& inputs) {
  namespace fs = std::filesystem;
  const auto resolved = [](const fs::path& p) {
    std::error_code ec;
    fs::path r = fs::weakly_canonical(fs::absolute(p, ec), ec);
    return ec ? fs::absolute(p).lexically_normal() : r;
  };
  for (size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].first.empty()) continue;
    const fs::path out = resolved(outputs[i].first);
    for (const NamedPath& in : inputs)
      if (!in.first.empty() && resolved(in.first) == out)
        ThrowInputError(outputs[i].second, " ", outputs[i].first.string(), " is the ", in.second,
                        " ", in.first.string(), ": writing it would overwrite the input; give "
                        "another path");
    for (size_t j = 0; j < i; ++j)
      if (!outputs[j].first.empty() && resolved(outputs[j].first) == out)
        ThrowInputError(outputs[i].second, " and ", outputs[j].second, " both name ",
                        outputs[i].first.string(), "; give each output its own path");
  }
}

PersonRule PersonRuleFlag(const char* flag, const std::string& value) {
  try {
    return PersonRuleFromName(value);
  } catch (const InputError& e) {
    ThrowInputError(flag, ": ", e.what());
  }
}

void CheckDetectorConfidence(const char* flag, const std::optional<double>& value) {
  if (value && !(*value >= 0 && *value <= 1))
    ThrowInputError(flag, ": ", *value, "; expected a detector confidence in [0, 1]");
}

void CheckVirtualCameraFlags(const VirtualCameraOptions& c) {
  // VirtualCameraOptions::Check's bounds, said with the flags' names.
  using V = VirtualCameraOptions;
  if (c.width < V::kMinSidePx || c.height < V::kMinSidePx)
    ThrowInputError("--width/--height: ", c.width, "x", c.height, "; expected an image of at least ",
                    V::kMinSidePx, "x", V::kMinSidePx, " pixels");
  if (!(std::isfinite(c.focal_px) && c.focal_px >= 1 && c.focal_px <= V::kMaxFocalPx))
    ThrowInputError("--focal-px: ", c.focal_px, "; expected a focal length of 1 to 1e6 pixels");
  static_assert(V::kMaxFocalPx == 1e6, "the message above");
  if (!(std::isfinite(c.distance_m) && c.distance_m > 0 && c.distance_m <= V::kMaxDistanceM))
    ThrowInputError("--distance-m: ", c.distance_m,
                    "; expected a distance from the camera to the performer of more than 0 and "
                    "at most ", V::kMaxDistanceM, " metres");
  if (c.focal_px * 1.7 / c.distance_m < V::kMinPersonPx)
    ThrowInputError("--distance-m ", c.distance_m, " with --focal-px ", c.focal_px,
                    ": a person 1.7 m tall would be ", c.focal_px * 1.7 / c.distance_m,
                    " px tall; expected at least ", V::kMinPersonPx,
                    " px (a nearer camera or a longer focal length)");
  if (!(std::abs(c.azimuth_deg) <= 360))
    ThrowInputError("--azimuth-deg: ", c.azimuth_deg, "; expected -360 to 360 degrees");
  if (!(std::abs(c.elevation_deg) < 90))
    ThrowInputError("--elevation-deg: ", c.elevation_deg,
                    "; expected more than -90 and less than 90 degrees");
  if (!(c.noise_px >= 0 && c.noise_px <= V::kMaxNoisePx))
    ThrowInputError("--noise-px: ", c.noise_px, "; expected 0 to ", V::kMaxNoisePx, " pixels");
  // Anything else the library refuses (fields without a flag).
  if (const std::string e = c.Check(); !e.empty()) ThrowInputError("camera: ", e);
}

}  // namespace monocap::cli
