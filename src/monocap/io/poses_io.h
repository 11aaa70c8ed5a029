// Writing and reading lifted motion: poses.json and poses.csv
// (docs/formats.md). Shapes fixed by the lifting issue:
//   {"frames": [{"index": i,
//                "joints": {"<joint>": {"image": [x, y], "camera": [X, Y, Z],
//                                       "scale": s, "dz": dz, "sign": -1|0|1,
//                                       "rule": "...", "margin": m,
//                                       "clamped": bool, "valid": bool}, ...},
//                "segments": {"<segment>": {"euler_zyx_deg": [a, b, g]}, ...},
//                "root_scale": s}, ...],
//    "metadata": {...}}
// `camera` is in metres when the skeleton is metric (metadata.units = "m"),
// else in the skeleton's relative units ("relative"). Files are written
// atomically; `complete` false marks a run that stopped early.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/camera/camera.h"
#include "monocap/lifting/lifter.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct PosesMetadata {
  std::string source;            // input file
  Camera camera;
  Skeleton skeleton;
  std::string projection_model;  // "perspective" / "orthographic"
  std::string sign_policy;
  std::string root_scale_mode;
  double fps = 30.0;
  bool complete = true;
  nlohmann::json extra = nlohmann::json::object();  // anything else worth keeping
};

nlohmann::json PosesToJson(const LiftResult& result, const PosesMetadata& metadata);
void WritePosesJson(const std::filesystem::path& path, const LiftResult& result,
                    const PosesMetadata& metadata);
// One row per frame: index, then per joint image_x, image_y, X, Y, Z, scale,
// dz, sign, clamped; then per segment alpha, beta, gamma in degrees. The
// header row names every column "<joint>.<field>" / "<segment>.<angle>_deg".
std::string PosesToCsv(const LiftResult& result);
void WritePosesCsv(const std::filesystem::path& path, const LiftResult& result);

// Reads poses.json back (for eval and the report): the frames with their
// joints' image and camera positions, angles and flags. Metadata fields that
// are present are returned in `metadata_json`.
struct PosesFile {
  std::vector<LiftedFrame> frames;
  nlohmann::json metadata_json;
  bool metric = false;
};
PosesFile ReadPosesJson(const std::filesystem::path& path);

}  // namespace monocap
