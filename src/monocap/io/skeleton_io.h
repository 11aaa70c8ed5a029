// The skeleton file: {"lengths": {"<segment>": value, ...}} with all 15
// segments, optionally {"units": "m" | "relative"} (default "m"), or
// relative lengths plus a metric scale: {"lengths": {...}, "units":
// "relative", "height_m": 1.75} or {"scale": {"segment": "<segment>",
// "length_m": 0.26}}. docs/formats.md documents it.
#pragma once

#include <filesystem>

#include <nlohmann/json_fwd.hpp>

#include "monocap/skeleton/skeleton.h"

namespace monocap {

Skeleton ReadSkeletonFile(const std::filesystem::path& path);
Skeleton SkeletonFromJson(const nlohmann::json& json, const std::string& source);
nlohmann::json SkeletonToJson(const Skeleton& skeleton);
void WriteSkeletonFile(const std::filesystem::path& path, const Skeleton& skeleton);

}  // namespace monocap
