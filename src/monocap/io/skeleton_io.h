// The skeleton file: {"lengths": {"<segment>": value, ...}} with all 15
// segments, optionally {"units": "m" | "relative"} (default "m"), or
// relative lengths plus a metric scale: {"lengths": {...}, "units":
// "relative", "height_m": 1.75} or {"scale": {"segment": "<segment>",
// "length_m": 0.26}}. docs/formats.md documents it.
//
// Reading: with "units": "m" all 15 segments are required; with "relative"
// missing segments take Table 2's relative lengths, and without height_m or
// scale the skeleton is non-metric (Skeleton(lengths, false)); height_m and
// scale convert it to metres (Skeleton::WithHeightMetres /
// WithSegmentMetres) and apply only to relative lengths. Lengths must be
// finite and > 0; unknown segment names are errors. Errors are InputError
// "<source>: <place>: <what>", e.g. "body.json: lengths.left_leg: expected a
// positive number (metres), got -0.4". Other top-level fields are ignored.
// Writing emits {"units": "m" | "relative", "lengths": {...}} (atomically).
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
