#include "monocap/io/skeleton_io.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/io/atomic_file.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/json_util.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

using namespace json_util;

using json = nlohmann::json;




// A finite positive number, else InputError naming the place and the value.
double PositiveNumber(const json& value, const std::string& source, const std::string& place,
                      const char* what) {
  if (!value.is_number())
    Fail(source, place, "expected a positive number (", what, "), got ", Describe(value));
  const double number = value.get<double>();
  if (!(std::isfinite(number) && number > 0))
    Fail(source, place, "expected a positive number (", what, "), got ", number);
  return number;
}

}  // namespace

Skeleton SkeletonFromJson(const json& root, const std::string& source) {
  if (!root.is_object())
    Fail(source, "", "expected a skeleton object {\"units\": \"m\", \"lengths\": {...}}, got ",
         Describe(root));

  bool metric = true;
  if (const auto units = root.find("units"); units != root.end()) {
    if (!units->is_string() || (*units != "m" && *units != "relative"))
      Fail(source, "units", "expected \"m\" or \"relative\", got ", Describe(*units));
    metric = *units == "m";
  }
  const char* unit_text = metric ? "metres" : "relative units";

  const auto lengths_json = root.find("lengths");
  if (lengths_json == root.end())
    Fail(source, "lengths", "missing; expected an object mapping each segment name to its "
         "length");
  if (!lengths_json->is_object())
    Fail(source, "lengths", "expected an object mapping segment names to lengths, got ",
         Describe(*lengths_json));

  // Relative lengths default to Table 2; metric ones must all be given.
  std::array<double, kNumSegments> lengths = DefaultRelativeLengths();
  std::array<bool, kNumSegments> given{};
  for (const auto& [name, value] : lengths_json->items()) {
    const std::string place = "lengths." + name;
    const int segment = SegmentFromName(name);
    if (segment < 0)
      Fail(source, place, "unknown segment name \"", name, "\"; valid names: ",
           SegmentNameList());
    lengths[segment] = PositiveNumber(value, source, place, unit_text);
    given[segment] = true;
  }
  if (metric) {
    std::string missing;
    for (int s = 0; s < kNumSegments; ++s) {
      if (given[s]) continue;
      if (!missing.empty()) missing += ", ";
      missing += SegmentName(s);
    }
    if (!missing.empty())
      Fail(source, "lengths", "missing segment(s) ", missing,
           "; a skeleton in metres needs all 15 segments (", SegmentNameList(),
           "), or use \"units\": \"relative\" with \"height_m\" or \"scale\"");
  }

  const auto height = root.find("height_m");
  const auto scale = root.find("scale");
  const bool has_height = height != root.end() && !height->is_null();
  const bool has_scale = scale != root.end() && !scale->is_null();
  if (metric && (has_height || has_scale))
    Fail(source, has_height ? "height_m" : "scale",
         "only applies to \"units\": \"relative\"; these lengths are already in metres");
  if (has_height && has_scale)
    Fail(source, "scale", "give either height_m or scale, not both");

  // Scaling (height_m, scale) can underflow or overflow a length when the
  // given lengths span hundreds of orders of magnitude; every length of the
  // result must be a normal positive number.
  const auto checked = [&](const Skeleton& sk, const char* how) {
    for (int s = 0; s < kNumSegments; ++s) {
      const double v = sk.Length(s);
      if (!(std::isfinite(v) && v >= std::numeric_limits<double>::min()))
        Fail(source, std::string("lengths.") + std::string(SegmentName(s)),
             "is ", v, how, "; expected a positive number: the lengths span too many orders "
             "of magnitude");
    }
    return sk;
  };
  // The segments of one body: a length a thousand times another's is a typo
  // or a unit mix-up, and would lift to non-finite depths.
  {
    const auto [lo, hi] = std::minmax_element(lengths.begin(), lengths.end());
    constexpr double kMaxRatio = 1000;
    if (*hi > kMaxRatio * *lo)
      Fail(source, std::string("lengths.") + std::string(SegmentName(int(hi - lengths.begin()))),
           "is ", *hi, ", ", *hi / *lo, " times lengths.", SegmentName(int(lo - lengths.begin())),
           " (", *lo, "); expected the segments of one body, within a factor of ", kMaxRatio,
           " of each other");
  }
  const Skeleton skeleton = checked(Skeleton(lengths, metric), "");
  if (has_height) {
    const double h = PositiveNumber(*height, source, "height_m", "the performer's height in metres");
    // As --height-m: outside 0.2-3 m is a typo or a unit mix-up.
    if (const std::string e = Skeleton::CheckHeightMetres(h); !e.empty())
      Fail(source, "height_m", "is ", e);
    return checked(skeleton.WithHeightMetres(h), " after scaling to height_m");
  }
  if (has_scale) {
    if (!scale->is_object())
      Fail(source, "scale",
           "expected {\"segment\": \"<segment>\", \"length_m\": <metres>}, got ",
           Describe(*scale));
    const auto segment_json = scale->find("segment");
    if (segment_json == scale->end())
      Fail(source, "scale.segment", "missing; expected the name of the measured segment");
    if (!segment_json->is_string())
      Fail(source, "scale.segment", "expected a segment name, got ", Describe(*segment_json));
    const int segment = SegmentFromName(segment_json->get<std::string>());
    if (segment < 0)
      Fail(source, "scale.segment", "unknown segment name ", Describe(*segment_json),
           "; valid names: ", SegmentNameList());
    const auto length_m = scale->find("length_m");
    if (length_m == scale->end())
      Fail(source, "scale.length_m", "missing; expected the segment's length in metres");
    return checked(skeleton.WithSegmentMetres(
                       segment, PositiveNumber(*length_m, source, "scale.length_m", "metres")),
                   " after scaling to scale.length_m");
  }
  return skeleton;
}

Skeleton ReadSkeletonFile(const std::filesystem::path& path) {
  return SkeletonFromJson(ReadJsonFile(path), path.string());
}

json SkeletonToJson(const Skeleton& skeleton) {
  json lengths = json::object();
  for (int s = 0; s < kNumSegments; ++s)
    lengths[std::string(SegmentName(s))] = skeleton.Length(s);
  return {{"units", skeleton.IsMetric() ? "m" : "relative"}, {"lengths", std::move(lengths)}};
}

void WriteSkeletonFile(const std::filesystem::path& path, const Skeleton& skeleton) {
  const std::string problem = skeleton.Validate();
  MONOCAP_CHECK(problem.empty(), problem);
  WriteFileAtomically(path, SkeletonToJson(skeleton).dump(2) + "\n");
}

}  // namespace monocap
