// INIT.json (docs/formats.md, "Initialisation file"): the joints marked on
// the first tracked frame and, optionally, the rectangle widths.
//
// Reading is strict about names and values, so a typo in a joint or segment
// name fails loudly instead of silently falling back:
// - "image_size": [W, H], positive integers, required;
// - "frame": a non-negative integer, optional (default 0);
// - "joints": an object with all 16 joint names, each [x, y] of finite
//   numbers inside the image (0 <= x <= W, 0 <= y <= H, pixels, top-left
//   origin); unknown names are errors;
// - "widths": optional object of segment names to positive finite pixels;
//   null (or an absent segment) takes the default proportions;
// - other keys are ignored (docs/formats.md: unknown fields are ignored
//   everywhere, unknown joint and segment names are errors).
// Messages are "<source>: <JSON place>: <what was expected>, got <value>".
#include "monocap/io/init_io.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "monocap/io/atomic_file.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/json_util.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

using namespace json_util;

using json = nlohmann::json;





std::string Pixels(const Eigen::Vector2d& p) {
  return StrCat("(", p.x(), ", ", p.y(), ")");
}

// Inside the image (edges included), finite.
std::string CheckJoint(const Eigen::Vector2d& p, int width, int height) {
  if (!p.allFinite()) return "not finite";
  if (p.x() < 0 || p.y() < 0 || p.x() > width || p.y() > height)
    return StrCat(Pixels(p), " is outside the ", width, "x", height, " image");
  return {};
}

}  // namespace

InitFile InitFromJson(const json& root, const std::string& source) {
  if (!root.is_object())
    Fail(source, "",
         "expected an initialisation object {\"image_size\": [W, H], \"frame\": 0, \"joints\": "
         "{...}, \"widths\": {...}}, got ",
         Describe(root));
  InitFile init;

  const auto size = root.find("image_size");
  if (size == root.end()) Fail(source, "image_size", "missing; expected [W, H] in pixels");
  if (!size->is_array() || size->size() != 2)
    Fail(source, "image_size", "expected [W, H], two positive integers, got ", Describe(*size));
  const auto w = AsInteger((*size)[0]), h = AsInteger((*size)[1]);
  if (!w || !h || *w <= 0 || *h <= 0 || *w > INT_MAX || *h > INT_MAX)
    Fail(source, "image_size", "expected [W, H], two positive integers, got ", Describe(*size));
  init.width = static_cast<int>(*w);
  init.height = static_cast<int>(*h);

  if (const auto frame = root.find("frame"); frame != root.end()) {
    const auto f = AsInteger(*frame);
    if (!f || *f < 0 || *f > INT_MAX)
      Fail(source, "frame", "expected a non-negative integer frame number, got ",
           Describe(*frame));
    init.frame = static_cast<int>(*f);
  }

  const auto joints = root.find("joints");
  if (joints == root.end())
    Fail(source, "joints", "missing; expected an object mapping all 16 joint names to [x, y]");
  if (!joints->is_object())
    Fail(source, "joints", "expected an object mapping joint names to [x, y], got ",
         Describe(*joints));
  std::array<bool, kNumJoints> seen{};
  for (const auto& [name, value] : joints->items()) {
    const std::string place = "joints." + name;
    const int j = JointFromName(name);
    if (j < 0) Fail(source, place, "unknown joint name; expected one of ", JointNameList());
    if (!value.is_array() || value.size() != 2 ||
        !std::all_of(value.begin(), value.end(), IsFiniteNumber))
      Fail(source, place, "expected [x, y] of finite numbers (pixels), got ", Describe(value));
    const Eigen::Vector2d p(value[0].get<double>(), value[1].get<double>());
    if (const std::string e = CheckJoint(p, init.width, init.height); !e.empty())
      Fail(source, place, e, "; expected a point inside the image");
    init.joints[j] = p;
    seen[j] = true;
  }
  std::string missing;
  for (int j = 0; j < kNumJoints; ++j)
    if (!seen[j]) missing += (missing.empty() ? "" : ", ") + std::string(JointName(j));
  if (!missing.empty())
    Fail(source, "joints", "missing ", missing, "; all 16 joints are required");

  if (const auto widths = root.find("widths"); widths != root.end() && !widths->is_null()) {
    if (!widths->is_object())
      Fail(source, "widths", "expected an object mapping segment names to widths in pixels, got ",
           Describe(*widths));
    for (const auto& [name, value] : widths->items()) {
      const std::string place = "widths." + name;
      const int s = SegmentFromName(name);
      if (s < 0) Fail(source, place, "unknown segment name; expected one of ", SegmentNameList());
      if (value.is_null()) continue;  // default proportions
      if (!IsFiniteNumber(value) || !(value.get<double>() > 0))
        Fail(source, place, "expected a positive width in pixels, got ", Describe(value));
      // A rectangle at least a pixel wide and no wider than the image.
      const double max_width = std::max(init.width, init.height);
      if (!(value.get<double>() >= 1 && value.get<double>() <= max_width))
        Fail(source, place, "expected a width from 1 to ", max_width,
             " pixels (the image's larger side), got ", Describe(value));
      init.widths[s] = value.get<double>();
    }
  }
  return init;
}

json InitToJson(const InitFile& init) {
  if (init.width <= 0 || init.height <= 0)
    ThrowInputError("initialisation: image size ", init.width, "x", init.height,
                    " is not positive");
  if (init.frame < 0) ThrowInputError("initialisation: frame ", init.frame, " is negative");
  json out = json::object();
  out["image_size"] = {init.width, init.height};
  out["frame"] = init.frame;
  json joints = json::object();
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d& p = init.joints[j];
    if (const std::string e = CheckJoint(p, init.width, init.height); !e.empty())
      ThrowInputError("initialisation: frame ", init.frame, ": joint ", JointName(j), " ", e,
                      "; every joint must lie inside the image");
    joints[std::string(JointName(j))] = {p.x(), p.y()};
  }
  out["joints"] = std::move(joints);
  json widths = json::object();
  for (int s = 0; s < kNumSegments; ++s) {
    if (!init.widths[s]) continue;
    const double w = *init.widths[s];
    if (!(std::isfinite(w) && w > 0))
      ThrowInputError("initialisation: segment ", SegmentName(s), ": width ", w,
                      " px is not positive");
    widths[std::string(SegmentName(s))] = w;
  }
  if (!widths.empty()) out["widths"] = std::move(widths);
  return out;
}

void WriteInitFile(const std::filesystem::path& path, const InitFile& init) {
  json j;
  try {
    j = InitToJson(init);
  } catch (const InputError& e) {
    ThrowInputError("cannot write ", path.string(), ": ", e.what());
  }
  WriteFileAtomically(path, j.dump(2) + "\n");
}

InitFile ReadInitFile(const std::filesystem::path& path) {
  return InitFromJson(ReadJsonFile(path), path.string());
}

}  // namespace monocap
