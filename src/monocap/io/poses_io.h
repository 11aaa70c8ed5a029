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
//
// Details (docs/formats.md):
// - A joint with "valid": false has null image, camera, scale, dz, margin and
//   confidence, sign 0 and clamped false. A segment whose child joint is not
//   valid has "euler_zyx_deg": null (read back as zero angles, as the lifter
//   leaves them). Non-finite numbers are written as null.
// - euler_zyx_deg are LiftedFrame::angles (alpha, beta, gamma) in degrees.
// - Joints also carry "confidence" (from the 2D input); frames "root_scale".
// - metadata: {"format": "monocap-poses", "format_version": 1, "units",
//   "source", "fps", "complete", "projection_model", "sign_policy",
//   "root_scale_mode", "camera": {"image_size": [W, H], "principal_point":
//   [cx, cy], "focal_px": f, "k": k}, "skeleton": {"units", "lengths"} (a
//   valid skeleton file), "num_frames", "summary": {LiftSummary}}, with
//   PosesMetadata::extra merged in last (json::update, objects merged), then
//   PosesMetadata::streamed_arrays set. poses.json and poses.csv are written
//   frame by frame (each frame's JSON built, written, dropped).
// - The CSV writes shortest round-trip numbers (std::to_chars); an invalid
//   joint has nine empty cells, a segment without angles three; clamped is
//   0/1.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/camera/camera.h"
#include "monocap/io/frame_spill.h"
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
  // Large arrays of metadata (e.g. per-frame figures) that the writer makes
  // element by element instead of holding them as one JSON tree: the array
  // of `size` elements element(0), element(1), ... at the JSON pointer
  // `pointer` (e.g. "/tracking/match_distance"), set after `extra` is
  // merged. The file is the same as with the array in `extra`.
  struct StreamedArray {
    std::string pointer;
    size_t size = 0;
    std::function<nlohmann::json(size_t)> element;
  };
  std::vector<StreamedArray> streamed_arrays;

  // A ground-truth file's (truth.json of project, synth, demo,
  // pose2sim-truth): the true signs and root through a perspective camera,
  // extra.ground_truth true.
  static PosesMetadata GroundTruth(std::string source, const Camera& camera,
                                   const Skeleton& skeleton, double fps);
};


nlohmann::json PosesToJson(const LiftResult& result, const PosesMetadata& metadata);
void WritePosesJson(const std::filesystem::path& path, const LiftResult& result,
                    const PosesMetadata& metadata);
// The same file from frames streamed from `frames` (metadata.num_frames is
// frames.size, metadata.summary `summary`).
void WritePosesJson(const std::filesystem::path& path, const LiftedFrameSource& frames,
                    const LiftSummary& summary, const PosesMetadata& metadata);
// One frame as one line of JSON Lines (`monocap lift --stream`'s
// poses.jsonl): the object poses.json's "frames" holds for it, written
// compactly as poses.json writes it, then a newline.
void WritePosesFrameLine(std::ostream& out, const LiftedFrame& frame);

// One row per frame: index, then per joint image_x, image_y, X, Y, Z, scale,
// dz, sign, clamped; then per segment alpha, beta, gamma in degrees. The
// header row names every column "<joint>.<field>" / "<segment>.<angle>_deg".
std::string PosesToCsv(const LiftResult& result);
void WritePosesCsv(const std::filesystem::path& path, const LiftResult& result);
void WritePosesCsv(const std::filesystem::path& path, const LiftedFrameSource& frames);

// Reads poses.json back (for eval and the report): the frames with their
// joints' image and camera positions, angles and flags. Metadata fields that
// are present are returned in `metadata_json`.
struct PosesFile {
  std::vector<LiftedFrame> frames;
  nlohmann::json metadata_json;
  bool metric = false;
  bool complete = true;  // metadata.complete: false for a run stopped early
  std::optional<double> fps;  // metadata.fps, when the file has it
  // metadata.camera.image_size [W, H], when the file has two positive numbers there.
  std::optional<std::pair<double, double>> ImageSize() const;
};
// Frames come out sorted by index; InputError "<source>: <place>: <what>"
// (e.g. "poses.json: frames[2].joints.left_knee.camera: expected [X, Y, Z] of
// finite numbers, got null") for malformed JSON, wrong types, missing fields
// (frames, and per frame index and joints; per joint valid; per valid joint image, camera,
// scale, dz, sign), unknown joint or segment names, non-finite numbers and a
// negative or repeated frame index, a metadata.format other than
// "monocap-poses" or a format_version other than 1. A joint absent from a
// frame is invalid.
PosesFile ReadPosesJson(const std::filesystem::path& path);
PosesFile PosesFromJson(const nlohmann::json& json, const std::string& source);

}  // namespace monocap
