// The tracking initialisation file (paper §4: the joints marked on the
// first frame): {"image_size": [W, H], "frame": 0, "joints": {"<joint>":
// [x, y], ...}, "widths": {"<segment>": pixels, ...}} — `widths` optional
// (rectangle widths of the appearance model; missing segments take default
// proportions). All 16 joints are required, inside the image, in pixels as
// the keypoint files' (origin at the image's top-left corner, x right, y
// down; 0 <= x <= W, 0 <= y <= H). Names and shape fixed (tracking issue);
// docs/formats.md.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct InitFile {
  int width = 0, height = 0;
  int frame = 0;
  std::array<Eigen::Vector2d, kNumJoints> joints;  // pixels
  std::array<std::optional<double>, kNumSegments> widths;  // pixels
};

InitFile ReadInitFile(const std::filesystem::path& path);
InitFile InitFromJson(const nlohmann::json& json, const std::string& source);
nlohmann::json InitToJson(const InitFile& init);
void WriteInitFile(const std::filesystem::path& path, const InitFile& init);

}  // namespace monocap
