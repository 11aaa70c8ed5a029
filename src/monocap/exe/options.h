// Option groups shared by several commands: the camera, the skeleton, the
// keypoint reader. Each group adds its flags to a CLI11 subcommand and then
// builds the library object, so commands stay thin.
#pragma once

#include <filesystem>
#include <optional>
#include <utility>
#include <vector>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "monocap/camera/camera.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/io/atomic_file.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap::cli {



struct CameraFlags {
  std::optional<double> focal_px;
  std::optional<double> fov_deg;
  std::string calibration;  // calibration.json from `monocap calibrate`
  std::optional<double> cx, cy;
  void Add(CLI::App& app);
  // The camera for an image of this size; `how` says where k came from.
  Camera Make(int width, int height, std::string* how) const;
};

struct SkeletonFlags {
  std::string skeleton_file;
  std::optional<int> lengths_from_frame;  // §4.1: estimate from this frame (parallel body)
  std::optional<double> height_m;
  void Add(CLI::App& app);
  Skeleton Make(const KeypointSequence& keypoints, std::string* how) const;
};

struct KeypointFlags {
  std::string path;
  std::string format = "auto";
  std::string image_size;  // "WxH"
  double min_confidence = 0.05;
  double fps = 30.0;
  double outside_tolerance_px = 0.0;
  std::string person = "follow";
  void Add(CLI::App& app, const std::string& positional_help);
  // `people`, when given, receives what the choice of the performer did.
  KeypointSequence Read(PersonChoiceSummary* people = nullptr,
                        KeypointFormat* format = nullptr) const;
  // The reader's options the flags give (InputError naming a bad flag).
  KeypointReadOptions Options() const;
};

// The person rule a flag names (follow, largest); InputError naming `flag` otherwise.
PersonRule PersonRuleFlag(const char* flag, const std::string& value);
// InputError naming `flag` when a given detector confidence is outside [0, 1].
void CheckDetectorConfidence(const char* flag, const std::optional<double>& value);

// InputError naming the flag (--width/--height, --focal-px, --distance-m,
// --azimuth-deg, --elevation-deg, --noise-px) of project's and synth's
// virtual camera whose value VirtualCameraOptions::Check would refuse.
void CheckVirtualCameraFlags(const VirtualCameraOptions& camera);



// InputError when an output would overwrite an input or another output:
// `outputs` and `inputs` are (path, what it is, e.g. "--json") pairs; empty
// paths are skipped; paths are compared as the system resolves them
// (through links and "..").
using NamedPath = std::pair<std::filesystem::path, std::string>;
void RefuseOverlappingPaths(const std::vector<NamedPath>& outputs,
                            const std::vector<NamedPath>& inputs);

}  // namespace monocap::cli
