// Helpers shared by the JSON readers (keypoints, skeleton, poses, init):
// messages of the form "<source>: <place>: <what>", and value checks.
// Internal to the io module.
#pragma once

#include <climits>
#include <cmath>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "monocap/skeleton/skeleton.h"
#include "monocap/util/error.h"

namespace monocap::json_util {

// A JSON value as it would appear in the file, shortened for messages.
inline std::string Describe(const nlohmann::json& value) {
  std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

// Throws "<source>: <place>: <what>" (no place when empty).
template <typename... Args>
[[noreturn]] void Fail(const std::string& source, const std::string& place, const Args&... what) {
  if (place.empty()) ThrowInputError(source, ": ", what...);
  ThrowInputError(source, ": ", place, ": ", what...);
}

inline bool IsFiniteNumber(const nlohmann::json& value) {
  return value.is_number() && std::isfinite(value.get<double>());
}

// An integral number (also 3.0), or nullopt.
inline std::optional<long long> AsInteger(const nlohmann::json& value) {
  if (value.is_number_unsigned()) {
    const auto u = value.get<unsigned long long>();
    if (u <= static_cast<unsigned long long>(LLONG_MAX)) return static_cast<long long>(u);
    return std::nullopt;
  }
  if (value.is_number_integer()) return value.get<long long>();
  if (value.is_number_float()) {
    const double d = value.get<double>();
    if (std::isfinite(d) && std::floor(d) == d && std::fabs(d) < 9e18)
      return static_cast<long long>(d);
  }
  return std::nullopt;
}

inline std::string ValidJointNames() {
  std::string names;
  for (int j = 0; j < kNumJoints; ++j) (names += j ? ", " : "") += JointName(j);
  return names;
}

inline std::string ValidSegmentNames() {
  std::string names;
  for (int s = 0; s < kNumSegments; ++s) (names += s ? ", " : "") += SegmentName(s);
  return names;
}

}  // namespace monocap::json_util
