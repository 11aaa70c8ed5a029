#include "monocap/io/calibration_io.h"

#include "monocap/io/atomic_file.h"
#include "monocap/io/json_util.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

nlohmann::json Common(const CalibrationSource& from, double k) {
  return {{"source", from.source},
          {"skeleton_source", from.skeleton_source},
          {"image_size", {from.width, from.height}},
          {"k", k},
          {"focal_px", 1.0 / k},
          {"marking_sigma_px", from.marking_sigma_px}};
}

}  // namespace

nlohmann::json CalibrationToJson(const KCalibration& c, int frame, const LinkedSegments& segments,
                                 const CalibrationSource& from) {
  nlohmann::json out = Common(from, c.k);
  out["method"] = "three linked segments, one frame (paper 3.3.2)";
  out["frame"] = frame;
  out["segments"] = segments.Name();
  out["k_sigma"] = c.k_sigma;
  out["dz"] = c.dz;
  out["s_ab"] = c.s_ab;
  out["s_cd"] = c.s_cd;
  return out;
}

nlohmann::json CalibrationToJson(const RobustKSummary& s, const CalibrationSource& from) {
  nlohmann::json out = Common(from, s.k);
  out["method"] = "robust combination of frames and segment triples";
  out["k_sigma"] = s.k_sigma;
  out["k_median"] = s.k_median;
  out["spread_sigma"] = s.spread_sigma;
  out["observations"] = s.observations;
  out["inliers"] = s.inliers;
  out["cannot_calibrate"] = s.cannot_calibrate;
  out["ill_conditioned"] = s.ill_conditioned;
  out["outliers"] = s.outliers;
  return out;
}

void WriteCalibrationFile(const std::filesystem::path& path, const nlohmann::json& calibration) {
  WriteFileAtomically(path, calibration.dump(2) + "\n");
}

Camera ReadCalibrationCamera(const std::filesystem::path& path, int width, int height) {
  const std::string name = path.string();
  // ReadJsonFile: malformed or too deeply nested JSON is an input error
  // naming the file and the place.
  const nlohmann::json j = ReadJsonFile(path);
  if (!j.is_object() || !j.contains("k") || !j["k"].is_number())
    ThrowInputError(name, ": expected a number \"k\" (from `monocap calibrate`)");
  // The calibration's image: k is 1 / f in its pixels, so another size (or
  // a resized video) would give another focal length.
  if (const auto size = j.find("image_size"); size != j.end()) {
    const bool pair = size->is_array() && size->size() == 2;
    const auto w = pair ? json_util::AsInteger((*size)[0]) : std::nullopt;
    const auto h = pair ? json_util::AsInteger((*size)[1]) : std::nullopt;
    if (!w || !h || *w <= 0 || *h <= 0)
      ThrowInputError(name, ": image_size: expected [width, height] of two positive integers, "
                      "got ", size->dump());
    if (*w != width || *h != height)
      ThrowInputError(name, ": image_size: the calibration is of a ", *w, "x", *h,
                      " image; expected the input's ", width, "x", height,
                      " (calibrate on the same video size)");
  }
  Camera cam;
  try {
    cam = Camera::FromK(width, height, j["k"].get<double>());
  } catch (const InputError& e) {
    ThrowInputError(name, ": k: ", e.what());
  }
  if (const std::string e = cam.Validate(); !e.empty()) ThrowInputError(name, ": k: ", e);
  return cam;
}

}  // namespace monocap
