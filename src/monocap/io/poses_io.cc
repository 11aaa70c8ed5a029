#include "monocap/io/poses_io.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "monocap/io/atomic_file.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/io/json_util.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

using namespace json_util;

using json = nlohmann::json;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;





// A number for a file: non-finite values become null.
json Number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

// Shortest text that reads back to the same double (std::to_chars).
std::string CsvNumber(double value) {
  if (!std::isfinite(value)) return "";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// ---------------------------------------------------------------------------
// Reading helpers: each returns the value or throws naming the place.

const json& Required(const json& object, const char* key, const std::string& source,
                     const std::string& place, const char* expected) {
  const auto it = object.find(key);
  if (it == object.end()) Fail(source, place + "." + key, "missing; expected ", expected);
  return *it;
}

double FiniteNumber(const json& value, const std::string& source, const std::string& place) {
  if (!IsFiniteNumber(value))
    Fail(source, place, "expected a finite number, got ", Describe(value));
  return value.get<double>();
}

template <int N>
Eigen::Matrix<double, N, 1> FiniteVector(const json& value, const std::string& source,
                                         const std::string& place, const char* expected) {
  if (!value.is_array() || value.size() != N ||
      !std::all_of(value.begin(), value.end(), IsFiniteNumber))
    Fail(source, place, "expected ", expected, " of finite numbers, got ", Describe(value));
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = value[i].get<double>();
  return out;
}

bool Boolean(const json& value, const std::string& source, const std::string& place) {
  if (!value.is_boolean()) Fail(source, place, "expected true or false, got ", Describe(value));
  return value.get<bool>();
}

// Whether the file says it is a poses file (metadata.format "monocap-poses").
bool DeclaresPosesFormat(const json& root) {
  const auto metadata = root.find("metadata");
  if (metadata == root.end() || !metadata->is_object()) return false;
  const auto format = metadata->find("format");
  return format != metadata->end() && format->is_string() && *format == "monocap-poses";
}

JointEstimate ParseJoint(const json& value, const std::string& source,
                         const std::string& place) {
  if (value.is_array() && (value.size() == 2 || value.size() == 3))
    Fail(source, place, "a 2D keypoint [x, y(, confidence)]: this is a keypoints file; expected "
         "a poses file, whose joints are objects {\"valid\", \"image\", \"camera\", ...} "
         "(monocap lift turns keypoints into one)");
  if (!value.is_object())
    Fail(source, place, "expected a joint object {\"valid\", \"image\", \"camera\", ...}, got ",
         Describe(value));
  JointEstimate joint;
  joint.valid = Boolean(Required(value, "valid", source, place, "true or false"), source,
                        place + ".valid");
  if (const auto rule = value.find("rule"); rule != value.end() && !rule->is_null()) {
    if (!rule->is_string())
      Fail(source, place + ".rule", "expected a string, got ", Describe(*rule));
    joint.rule = rule->get<std::string>();
  }
  if (!joint.valid) return joint;  // positions are null
  joint.image = FiniteVector<2>(Required(value, "image", source, place, "[x, y]"), source,
                                place + ".image", "[x, y]");
  joint.camera = FiniteVector<3>(Required(value, "camera", source, place, "[X, Y, Z]"), source,
                                 place + ".camera", "[X, Y, Z]");
  // Far beyond any filmed body in metres or the skeleton's relative units,
  // and small enough that differences, norms and plot ranges of these
  // values stay finite downstream (eval, report).
  constexpr double kMaxCoordinate = 1e6, kMaxPixel = 1e7;
  if (joint.camera.cwiseAbs().maxCoeff() > kMaxCoordinate)
    Fail(source, place + ".camera", "expected [X, Y, Z] within +-", kMaxCoordinate,
         " (the camera frame's units), got ", Describe(value["camera"]));
  if (joint.image.cwiseAbs().maxCoeff() > kMaxPixel)
    Fail(source, place + ".image", "expected [x, y] within +-", kMaxPixel, " pixels, got ",
         Describe(value["image"]));
  joint.scale = FiniteNumber(Required(value, "scale", source, place, "a number"), source,
                             place + ".scale");
  joint.dz = FiniteNumber(Required(value, "dz", source, place, "a number"), source,
                          place + ".dz");
  const json& sign = Required(value, "sign", source, place, "-1, 0 or 1");
  const auto sign_value = AsInteger(sign);
  if (!sign_value || *sign_value < -1 || *sign_value > 1)
    Fail(source, place + ".sign", "expected -1, 0 or 1, got ", Describe(sign));
  joint.sign = static_cast<int>(*sign_value);
  if (const auto margin = value.find("margin"); margin != value.end()) {
    // null marks a margin that was not finite.
    joint.margin = margin->is_null() ? std::numeric_limits<double>::infinity()
                                     : FiniteNumber(*margin, source, place + ".margin");
  }
  if (const auto clamped = value.find("clamped"); clamped != value.end())
    joint.clamped = Boolean(*clamped, source, place + ".clamped");
  if (const auto confidence = value.find("confidence");
      confidence != value.end() && !confidence->is_null())
    joint.confidence = FiniteNumber(*confidence, source, place + ".confidence");
  return joint;
}

LiftedFrame ParseFrame(const json& value, const std::string& source, const std::string& place) {
  if (!value.is_object())
    Fail(source, place, "expected a frame object {\"index\", \"joints\", \"segments\"}, got ",
         Describe(value));
  LiftedFrame frame;
  const json& index = Required(value, "index", source, place, "a non-negative frame number");
  const auto index_value = AsInteger(index);
  if (!index_value || *index_value < 0 || *index_value > INT_MAX)
    Fail(source, place + ".index", "expected a non-negative integer frame number, got ",
         Describe(index));
  frame.index = static_cast<int>(*index_value);
  if (const auto root_scale = value.find("root_scale");
      root_scale != value.end() && !root_scale->is_null())
    frame.root_scale = FiniteNumber(*root_scale, source, place + ".root_scale");

  const json& joints = Required(value, "joints", source, place, "an object of joints");
  if (!joints.is_object())
    Fail(source, place + ".joints", "expected an object mapping joint names to joints, got ",
         Describe(joints));
  for (const auto& [name, joint_json] : joints.items()) {
    const std::string joint_place = place + ".joints." + name;
    const int joint = JointFromName(name);
    if (joint < 0)
      Fail(source, joint_place, "unknown joint name \"", name, "\"; valid names: ",
           JointNameList());
    frame.joints[joint] = ParseJoint(joint_json, source, joint_place);
  }

  if (const auto segments = value.find("segments");
      segments != value.end() && !segments->is_null()) {
    if (!segments->is_object())
      Fail(source, place + ".segments",
           "expected an object mapping segment names to angles, got ", Describe(*segments));
    for (const auto& [name, segment_json] : segments->items()) {
      const std::string segment_place = place + ".segments." + name;
      const int segment = SegmentFromName(name);
      if (segment < 0)
        Fail(source, segment_place, "unknown segment name \"", name, "\"; valid names: ",
             SegmentNameList());
      if (!segment_json.is_object())
        Fail(source, segment_place, "expected {\"euler_zyx_deg\": [alpha, beta, gamma]}, got ",
             Describe(segment_json));
      const auto angles = segment_json.find("euler_zyx_deg");
      if (angles == segment_json.end() || angles->is_null()) continue;  // unknown: zero
      const Eigen::Vector3d deg = FiniteVector<3>(*angles, source, segment_place + ".euler_zyx_deg",
                                                  "[alpha, beta, gamma] in degrees");
      frame.angles[segment] = EulerZYX{deg[0] / kDegPerRad, deg[1] / kDegPerRad,
                                       deg[2] / kDegPerRad};
    }
  }
  return frame;
}

}  // namespace

namespace {

// The text standing for streamed array i in the metadata until it is
// written (a string no metadata holds: it starts with a control character).
std::string StreamedArrayPlaceholder(size_t i) {
  return StrCat("\x01monocap-streamed-array-", i, "\x01");
}

// metadata of poses.json (docs/formats.md), extra merged in last, then the
// streamed arrays: whole when `placeholders` is false, else each as
// StreamedArrayPlaceholder(i) (WritePosesJson writes them in their place).
json MetadataJson(size_t num_frames, const LiftSummary& summary, const PosesMetadata& metadata,
                  bool placeholders) {
  const Camera& camera = metadata.camera;
  json meta = {
      {"format", "monocap-poses"},
      {"format_version", 1},
      {"units", metadata.skeleton.IsMetric() ? "m" : "relative"},
      {"source", metadata.source},
      {"fps", Number(metadata.fps)},
      {"complete", metadata.complete},
      {"projection_model", metadata.projection_model},
      {"sign_policy", metadata.sign_policy},
      {"root_scale_mode", metadata.root_scale_mode},
      {"camera",
       {{"image_size", {camera.width, camera.height}},
        {"principal_point", {Number(camera.cx), Number(camera.cy)}},
        {"focal_px", camera.k > 0 ? Number(camera.FocalPx()) : json(nullptr)},
        {"k", Number(camera.k)}}},
      {"skeleton", SkeletonToJson(metadata.skeleton)},
      {"num_frames", num_frames},
      {"summary",
       {{"frames", summary.frames},
        {"clamped_joints", summary.clamped_joints},
        {"missing_joints", summary.missing_joints},
        {"root_scale_first", Number(summary.root_scale_first)}}},
  };
  if (metadata.extra.is_object()) meta.update(metadata.extra, /*merge_objects=*/true);
  for (size_t i = 0; i < metadata.streamed_arrays.size(); ++i) {
    const PosesMetadata::StreamedArray& streamed = metadata.streamed_arrays[i];
    json& place = meta[json::json_pointer(streamed.pointer)];
    if (placeholders) {
      place = StreamedArrayPlaceholder(i);
      continue;
    }
    place = json::array();
    for (size_t k = 0; k < streamed.size; ++k) place.push_back(streamed.element(k));
  }
  return meta;
}

// One element of poses.json's "frames".
json FrameJson(const LiftedFrame& frame) {
  json joints = json::object();
  for (int j = 0; j < kNumJoints; ++j) {
    const JointEstimate& e = frame.joints[j];
    json joint;
    joint["valid"] = e.valid;
    joint["rule"] = e.rule;
    if (e.valid) {
      joint["image"] = {Number(e.image.x()), Number(e.image.y())};
      joint["camera"] = {Number(e.camera.x()), Number(e.camera.y()), Number(e.camera.z())};
      joint["scale"] = Number(e.scale);
      joint["dz"] = Number(e.dz);
      joint["sign"] = e.sign;
      joint["margin"] = Number(e.margin);
      joint["clamped"] = e.clamped;
      joint["confidence"] = Number(e.confidence);
    } else {
      joint["image"] = nullptr;
      joint["camera"] = nullptr;
      joint["scale"] = nullptr;
      joint["dz"] = nullptr;
      joint["sign"] = 0;
      joint["margin"] = nullptr;
      joint["clamped"] = false;
      joint["confidence"] = nullptr;
    }
    joints[std::string(JointName(j))] = std::move(joint);
  }
  json segments = json::object();
  for (int s = 0; s < kNumSegments; ++s) {
    const EulerZYX& a = frame.angles[s];
    json angles = nullptr;  // no angles when the segment's child joint is not placed
    if (frame.joints[ChildJoint(s)].valid)
      angles = {Number(a.alpha * kDegPerRad), Number(a.beta * kDegPerRad),
                Number(a.gamma * kDegPerRad)};
    segments[std::string(SegmentName(s))] = {{"euler_zyx_deg", std::move(angles)}};
  }
  return {{"index", frame.index},
          {"root_scale", Number(frame.root_scale)},
          {"joints", std::move(joints)},
          {"segments", std::move(segments)}};
}

// `value` as json::dump(indent_step, ' ', false, replace) would write it,
// straight into `out` (no whole string), every line after the first
// indented by `current_indent` more spaces.
void DumpJson(std::ostream& out, const json& value, int indent_step, unsigned current_indent) {
  nlohmann::detail::serializer<json> serializer(nlohmann::detail::output_adapter<char>(out), ' ',
                                                json::error_handler_t::replace);
  if (indent_step >= 0)
    serializer.dump(value, /*pretty_print=*/true, /*ensure_ascii=*/false,
                    static_cast<unsigned>(indent_step), current_indent);
  else
    serializer.dump(value, false, false, 0);
}

}  // namespace

std::optional<std::pair<double, double>> PosesFile::ImageSize() const {
  const json& m = metadata_json;
  if (!m.is_object() || !m.contains("camera") || !m["camera"].is_object()) return std::nullopt;
  const json& wh = m["camera"].value("image_size", json());
  if (!wh.is_array() || wh.size() != 2 || !wh[0].is_number() || !wh[1].is_number() ||
      !(wh[0].get<double>() > 0 && wh[1].get<double>() > 0))
    return std::nullopt;
  return std::make_pair(wh[0].get<double>(), wh[1].get<double>());
}

PosesMetadata PosesMetadata::GroundTruth(std::string source, const Camera& camera,
                                         const Skeleton& skeleton, double fps) {
  PosesMetadata meta;
  meta.source = std::move(source);
  meta.camera = camera;
  meta.skeleton = skeleton;
  meta.projection_model = "perspective";
  meta.sign_policy = "truth";
  meta.root_scale_mode = "truth";
  meta.fps = fps;
  meta.extra["ground_truth"] = true;
  return meta;
}

json PosesToJson(const LiftResult& result, const PosesMetadata& metadata) {
  json frames = json::array();
  for (const LiftedFrame& frame : result.frames) frames.push_back(FrameJson(frame));
  return {{"metadata", MetadataJson(result.frames.size(), result.summary, metadata, false)},
          {"frames", std::move(frames)}};
}

void WritePosesJson(const std::filesystem::path& path, const LiftResult& result,
                    const PosesMetadata& metadata) {
  WritePosesJson(path, LiftedFrameSource::Of(result.frames), result.summary, metadata);
}

void WritePosesJson(const std::filesystem::path& path, const LiftedFrameSource& frames,
                    const LiftSummary& summary, const PosesMetadata& metadata) {
  // Metadata first and indented, then one frame per line, each frame's JSON
  // built, written and dropped in turn (the file is never whole in memory).
  // The metadata's text is made with placeholders for the streamed arrays,
  // which are written element by element where their placeholder stands.
  std::string meta_text;
  {
    const json meta = MetadataJson(frames.size, summary, metadata, true);
    nlohmann::detail::serializer<json> serializer(
        nlohmann::detail::output_adapter<char>(meta_text), ' ', json::error_handler_t::replace);
    serializer.dump(meta, true, false, 2, 2);
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "{\n  \"metadata\": ";
    // Where each placeholder stands, in the text's order (keys are sorted).
    std::vector<std::pair<size_t, size_t>> places;  // (position, array)
    for (size_t i = 0; i < metadata.streamed_arrays.size(); ++i) {
      const size_t at = meta_text.find(json(StreamedArrayPlaceholder(i)).dump());
      MONOCAP_CHECK(at != std::string::npos, "streamed array ", metadata.streamed_arrays[i].pointer,
                    " has no place in the metadata");
      places.emplace_back(at, i);
    }
    std::sort(places.begin(), places.end());
    size_t done = 0;
    for (const auto& [at, i] : places) {
      const std::string quoted = json(StreamedArrayPlaceholder(i)).dump();
      out.write(meta_text.data() + done, static_cast<std::streamsize>(at - done));
      // Pretty-printed as the serializer would at this line's indentation.
      const size_t line = meta_text.rfind('\n', at);
      const size_t line_start = line == std::string::npos ? 0 : line + 1;
      unsigned indent = 0;
      while (meta_text[line_start + indent] == ' ') ++indent;
      const PosesMetadata::StreamedArray& streamed = metadata.streamed_arrays[i];
      if (streamed.size == 0) {
        out << "[]";
      } else {
        out << "[\n";
        const std::string spaces(indent + 2, ' ');
        for (size_t k = 0; k < streamed.size; ++k) {
          if (k > 0) out << ",\n";
          out << spaces;
          DumpJson(out, streamed.element(k), 2, indent + 2);
        }
        out << '\n' << std::string(indent, ' ') << ']';
      }
      done = at + quoted.size();
    }
    out.write(meta_text.data() + done, static_cast<std::streamsize>(meta_text.size() - done));
    out << ",\n  \"frames\": [";
    bool first = true;
    frames.for_each([&](const LiftedFrame& frame) {
      out << (first ? "\n    " : ",\n    ");
      first = false;
      DumpJson(out, FrameJson(frame), -1, 0);
    });
    out << (first ? "]\n}\n" : "\n  ]\n}\n");
  });
}

void WritePosesFrameLine(std::ostream& out, const LiftedFrame& frame) {
  DumpJson(out, FrameJson(frame), -1, 0);
  out << '\n';
}

namespace {

// The header row of poses.csv.
std::string CsvHeader() {
  static constexpr const char* kJointFields[] = {"image_x", "image_y", "X",    "Y",      "Z",
                                                 "scale",   "dz",      "sign", "clamped"};
  static constexpr const char* kAngleFields[] = {"alpha_deg", "beta_deg", "gamma_deg"};
  std::string text = "index";
  for (int j = 0; j < kNumJoints; ++j)
    for (const char* field : kJointFields) text += StrCat(",", JointName(j), ".", field);
  for (int s = 0; s < kNumSegments; ++s)
    for (const char* field : kAngleFields) text += StrCat(",", SegmentName(s), ".", field);
  text += "\n";
  return text;
}

// Appends one frame's row of poses.csv to `text`.
void AppendCsvRow(const LiftedFrame& frame, std::string* text_out) {
  std::string& text = *text_out;
  text += std::to_string(frame.index);
  for (int j = 0; j < kNumJoints; ++j) {
    const JointEstimate& e = frame.joints[j];
    if (!e.valid) {
      text += ",,,,,,,,,";  // nine empty cells
      continue;
    }
    for (double v : {e.image.x(), e.image.y(), e.camera.x(), e.camera.y(), e.camera.z(),
                     e.scale, e.dz}) {
      text += ',';
      text += CsvNumber(v);
    }
    text += StrCat(",", e.sign, ",", e.clamped ? 1 : 0);
  }
  for (int s = 0; s < kNumSegments; ++s) {
    if (!frame.joints[ChildJoint(s)].valid) {
      text += ",,,";
      continue;
    }
    const EulerZYX& a = frame.angles[s];
    for (double v : {a.alpha, a.beta, a.gamma}) {
      text += ',';
      text += CsvNumber(v * kDegPerRad);
    }
  }
  text += "\n";
}

}  // namespace

std::string PosesToCsv(const LiftResult& result) {
  std::string text = CsvHeader();
  for (const LiftedFrame& frame : result.frames) AppendCsvRow(frame, &text);
  return text;
}

void WritePosesCsv(const std::filesystem::path& path, const LiftResult& result) {
  WritePosesCsv(path, LiftedFrameSource::Of(result.frames));
}

void WritePosesCsv(const std::filesystem::path& path, const LiftedFrameSource& frames) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << CsvHeader();
    std::string row;
    frames.for_each([&](const LiftedFrame& frame) {
      row.clear();
      AppendCsvRow(frame, &row);
      out << row;
    });
  });
}

PosesFile PosesFromJson(const json& root, const std::string& source) {
  if (!root.is_object())
    Fail(source, "", "expected a poses object {\"metadata\": {...}, \"frames\": [...]}, got ",
         Describe(root));
  // monocap's keypoints.json and init.json have image_size at the top, which a
  // poses file never has: 2D input, not a poses file, even when someone has
  // added a metadata object to it (a poses file says so in metadata.format).
  if (root.contains("image_size") && !DeclaresPosesFormat(root))
    Fail(source, "", "a keypoints or initialisation file (image_size at the top); "
         "expected a poses file (poses.json or truth.json: monocap lift turns keypoints into "
         "one)");
  PosesFile file;
  file.metadata_json = json::object();
  if (const auto metadata = root.find("metadata"); metadata != root.end()) {
    if (!metadata->is_object())
      Fail(source, "metadata", "expected an object, got ", Describe(*metadata));
    file.metadata_json = *metadata;
    // Another kind of file (keypoints.json, an init.json with metadata) or a
    // later version of this one is named rather than misread.
    if (const auto format = metadata->find("format"); format != metadata->end()) {
      if (!format->is_string() || *format != "monocap-poses")
        Fail(source, "metadata.format", "expected \"monocap-poses\" (a poses.json written by "
             "monocap lift, track, synth, project or pose2sim-truth), got ", Describe(*format));
    }
    if (const auto version = metadata->find("format_version"); version != metadata->end()) {
      if (!version->is_number() || version->get<double>() != 1.0)
        Fail(source, "metadata.format_version", "expected 1 (the version this monocap reads and "
             "writes), got ", Describe(*version));
    }
    if (const auto fps = metadata->find("fps"); fps != metadata->end() && !fps->is_null()) {
      file.fps = FiniteNumber(*fps, source, "metadata.fps");
      // As the keypoint readers' bound (kMaxKeypointFps).
      if (!(*file.fps > 0 && *file.fps <= 1e5))
        Fail(source, "metadata.fps", "expected a frame rate above 0 and at most 100000, got ",
             Describe(*fps));
    }
    if (const auto units = metadata->find("units"); units != metadata->end()) {
      if (!units->is_string() || (*units != "m" && *units != "relative"))
        Fail(source, "metadata.units", "expected \"m\" or \"relative\", got ",
             Describe(*units));
      file.metric = *units == "m";
    }
    if (const auto complete = metadata->find("complete");
        complete != metadata->end() && !complete->is_null())
      file.complete = Boolean(*complete, source, "metadata.complete");
  }
  const auto frames = root.find("frames");
  if (frames == root.end()) Fail(source, "frames", "missing; expected an array of frames");
  if (!frames->is_array())
    Fail(source, "frames", "expected an array of frames, got ", Describe(*frames));
  std::map<int, size_t> position_of_index;
  for (size_t i = 0; i < frames->size(); ++i) {
    const std::string place = StrCat("frames[", i, "]");
    LiftedFrame frame = ParseFrame((*frames)[i], source, place);
    const auto [it, inserted] = position_of_index.emplace(frame.index, i);
    if (!inserted)
      Fail(source, place + ".index", "frame index ", frame.index, " repeats frames[",
           it->second, "].index; every frame index must be unique");
    file.frames.push_back(std::move(frame));
  }
  std::stable_sort(file.frames.begin(), file.frames.end(),
                   [](const LiftedFrame& a, const LiftedFrame& b) { return a.index < b.index; });
  return file;
}

PosesFile ReadPosesJson(const std::filesystem::path& path) {
  return PosesFromJson(ReadJsonFile(path), path.string());
}

}  // namespace monocap
