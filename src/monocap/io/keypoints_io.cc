#include "monocap/io/keypoints_io.h"

#include <algorithm>
#include <sstream>
#include <functional>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <exception>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/io/atomic_file.h"
#include "monocap/io/json_scan.h"
#include "monocap/io/json_util.h"
#include "monocap/io/person_choice.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

using namespace json_util;

namespace fs = std::filesystem;
using json = nlohmann::json;

// ---------------------------------------------------------------------------
// Messages.




// ---------------------------------------------------------------------------
// JSON parsing that remembers where it is: a SAX handler forwarding to
// nlohmann's DOM builder while keeping the path of the value being parsed.

// Receives each element of the top-level "frames" array as soon as it is
// parsed (the element is the last one of `frames`), and may take it out of
// the document; it sees the top-level keys as they come.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void TopLevelKey(const std::string& key) = 0;
  virtual void FrameParsed(const json& root, json& frames, size_t position) = 0;
};

// The deepest nesting of arrays and objects a JSON input may have.
constexpr size_t kMaxJsonDepth = 1000;

// A file parsed as it is read (below); `sink` may be null.
json ParseJsonFileWith(const fs::path& path, const std::string& source, FrameSink* sink);

class PathTrackingSax {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  explicit PathTrackingSax(json& root, FrameSink* sink = nullptr)
      : root_(root), dom_(root, /*allow_exceptions=*/true), sink_(sink) {}

  bool null() { return Value() && dom_.null() && Done(); }
  bool boolean(bool value) { return Value() && dom_.boolean(value) && Done(); }
  bool number_integer(number_integer_t value) {
    return Value() && dom_.number_integer(value) && Done();
  }
  bool number_unsigned(number_unsigned_t value) {
    return Value() && dom_.number_unsigned(value) && Done();
  }
  bool number_float(number_float_t value, const string_t& text) {
    return Value() && dom_.number_float(value, text) && Done();
  }
  bool string(string_t& value) { return Value() && dom_.string(value) && Done(); }
  bool binary(binary_t& value) { return Value() && dom_.binary(value) && Done(); }
  bool start_object(std::size_t size) {
    Value();
    if (TooDeep()) return false;
    stack_.push_back({false, -1, {}});
    return dom_.start_object(size);
  }
  bool key(string_t& key) {
    stack_.back().key = key;
    if (sink_ != nullptr && stack_.size() == 1) sink_->TopLevelKey(key);
    return dom_.key(key);
  }
  bool end_object() {
    stack_.pop_back();
    return dom_.end_object() && Done();
  }
  bool start_array(std::size_t size) {
    Value();
    if (TooDeep()) return false;
    stack_.push_back({true, -1, {}});
    return dom_.start_array(size);
  }
  bool end_array() {
    stack_.pop_back();
    return dom_.end_array() && Done();
  }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& /*token*/,
                   const Exception& error) {
    failed_ = true;
    error_position_ = position;
    error_id_ = error.id;
    error_text_ = error.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix.
    if (!error_text_.empty() && error_text_[0] == '[') {
      const size_t close = error_text_.find("] ");
      if (close != std::string::npos) error_text_ = error_text_.substr(close + 2);
    }
    error_path_ = Path();
    return false;
  }

  bool failed() const { return failed_; }
  // Set when the document nests deeper than kMaxJsonDepth (no byte position:
  // the SAX interface does not give one outside parse errors).
  bool too_deep() const { return too_deep_; }
  std::size_t error_position() const { return error_position_; }
  int error_id() const { return error_id_; }
  const std::string& error_text() const { return error_text_; }
  const std::string& error_path() const { return error_path_; }

 private:
  struct Level {
    bool is_array = false;
    long index = -1;  // last element started (arrays)
    std::string key;  // last key seen (objects)
  };

  bool Value() {
    if (!stack_.empty() && stack_.back().is_array) ++stack_.back().index;
    return true;
  }

  // Every monocap file nests a few levels; a document nested thousands deep
  // would overflow the stack of the recursive code that copies, compares or
  // prints a json value, so it is refused here.
  bool TooDeep() {
    if (stack_.size() < kMaxJsonDepth) return false;
    failed_ = too_deep_ = true;
    error_path_ = Path();
    if (error_path_.size() > 80) error_path_ = error_path_.substr(0, 80) + "...";
    return true;
  }

  // After a value is complete: hands an element of the top-level "frames"
  // array to the sink.
  bool Done() {
    if (sink_ != nullptr && stack_.size() == 2 && !stack_[0].is_array &&
        stack_[0].key == "frames" && stack_[1].is_array && root_.is_object()) {
      const auto frames = root_.find("frames");
      if (frames != root_.end() && frames->is_array() && !frames->empty())
        sink_->FrameParsed(root_, *frames, static_cast<size_t>(stack_[1].index));
    }
    return true;
  }

  // The path of the value being parsed when the error happened: in the
  // innermost array, the element after the last one started.
  std::string Path() const {
    std::string path;
    for (size_t i = 0; i < stack_.size(); ++i) {
      const Level& level = stack_[i];
      if (level.is_array) {
        path += StrCat("[", i + 1 == stack_.size() ? level.index + 1 : level.index, "]");
      } else if (!level.key.empty()) {
        if (!path.empty()) path += ".";
        path += level.key;
      }
    }
    return path.empty() ? "the top level" : path;
  }

  json& root_;
  nlohmann::detail::json_sax_dom_parser<json> dom_;
  FrameSink* sink_;
  std::vector<Level> stack_;
  bool failed_ = false;
  bool too_deep_ = false;
  std::size_t error_position_ = 0;
  int error_id_ = 0;
  std::string error_text_;
  std::string error_path_;
};

// ---------------------------------------------------------------------------
// Value helpers.



// [W, H] of two positive integers.
void ParseImageSize(const json& value, const std::string& source, const std::string& place,
                    int* width, int* height) {
  const auto bad = [&] {
    Fail(source, place, "expected [width, height] of two positive integers (pixels), got ",
         Describe(value));
  };
  if (!value.is_array() || value.size() != 2) bad();
  const auto w = AsInteger(value[0]);
  const auto h = AsInteger(value[1]);
  if (!w || !h || *w <= 0 || *h <= 0 || *w > INT_MAX || *h > INT_MAX) bad();
  *width = static_cast<int>(*w);
  *height = static_cast<int>(*h);
}

// Throws when `point` lies outside the width x height image by more than the
// tolerance.
bool OutsideImage(const Keypoint& point, int width, int height, double tolerance) {
  const double x = point.px.x(), y = point.px.y();
  return x < -tolerance || x > width + tolerance || y < -tolerance || y > height + tolerance;
}

void CheckInsideImage(const Keypoint& point, int width, int height, double tolerance,
                      const std::string& source, const std::string& place, int frame_index,
                      std::string_view joint) {
  const double x = point.px.x();
  const double y = point.px.y();
  // Enough digits to show a point just past the edge (640.0000001, not 640).
  const auto digits = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.10g", v);
    return std::string(text);
  };
  if (OutsideImage(point, width, height, tolerance))
    Fail(source, place, "frame index ", frame_index, ", joint ", joint, ": point (", digits(x), ", ",
         digits(y), ") lies outside the ", width, "x", height, " image by more than ", tolerance,
         " px (allowed: x in [0, ", width, "], y in [0, ", height, "])");
}

void CheckFramesInsideImage(const KeypointFrame& frame, int width, int height,
                            double tolerance, const std::string& source,
                            const std::string& place) {
  for (int j = 0; j < kNumJoints; ++j)
    if (frame.joints[j])
      CheckInsideImage(*frame.joints[j], width, height, tolerance, source, place, frame.index,
                       JointName(j));
}

// Sorts by index; throws on a repeated index (`places` names each frame's
// origin in the input, parallel to `frames`).
// Returns the order taken: sorted position i holds input frame order[i].
std::vector<size_t> SortFrames(std::vector<KeypointFrame>* frames,
                               std::vector<std::string>* places, const std::string& source) {
  std::vector<size_t> order(frames->size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return (*frames)[a].index < (*frames)[b].index; });
  for (size_t i = 1; i < order.size(); ++i) {
    const KeypointFrame& previous = (*frames)[order[i - 1]];
    const KeypointFrame& current = (*frames)[order[i]];
    if (previous.index == current.index) {
      const size_t first = std::min(order[i - 1], order[i]);
      const size_t second = std::max(order[i - 1], order[i]);
      Fail(source, (*places)[second], "frame index ", current.index, " repeats ",
           (*places)[first], "; every frame index must be unique");
    }
  }
  std::vector<KeypointFrame> sorted;
  std::vector<std::string> sorted_places;
  sorted.reserve(order.size());
  for (size_t i : order) {
    sorted.push_back(std::move((*frames)[i]));
    sorted_places.push_back(std::move((*places)[i]));
  }
  *frames = std::move(sorted);
  *places = std::move(sorted_places);
  return order;
}

// ---------------------------------------------------------------------------
// Detector layouts (OpenPose BODY_25 and COCO-18, COCO-17) and their mapping
// to our 16 joints (docs/formats.md).

struct BodyLayout {
  std::string_view name;
  int num_points;
  const std::string_view* point_names;
  // Indices of the points we use; -1 when the layout lacks the point.
  int nose, neck, r_shoulder, r_elbow, r_wrist, l_shoulder, l_elbow, l_wrist, mid_hip, r_hip,
      r_knee, r_ankle, l_hip, l_knee, l_ankle, r_eye, l_eye, r_ear, l_ear;
};

constexpr std::string_view kBody25Names[25] = {
    "Nose",   "Neck",   "RShoulder", "RElbow",   "RWrist",    "LShoulder", "LElbow",
    "LWrist", "MidHip", "RHip",      "RKnee",    "RAnkle",    "LHip",      "LKnee",
    "LAnkle", "REye",   "LEye",      "REar",     "LEar",      "LBigToe",   "LSmallToe",
    "LHeel",  "RBigToe", "RSmallToe", "RHeel"};
constexpr std::string_view kCoco18Names[18] = {
    "Nose", "Neck",  "RShoulder", "RElbow", "RWrist", "LShoulder", "LElbow", "LWrist", "RHip",
    "RKnee", "RAnkle", "LHip",    "LKnee",  "LAnkle", "REye",      "LEye",   "REar",   "LEar"};
constexpr std::string_view kCoco17Names[17] = {
    "nose",       "left_eye",    "right_eye",      "left_ear",        "right_ear",
    "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist",
    "right_wrist", "left_hip",   "right_hip",      "left_knee",       "right_knee",
    "left_ankle", "right_ankle"};

//                                                 nose neck rsh rel rwr lsh lel lwr mhip rhip rkn rank lhip lkn lank reye leye rear lear
constexpr BodyLayout kBody25{"BODY_25", 25, kBody25Names, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18};
constexpr BodyLayout kCoco18{"COCO-18", 18, kCoco18Names, 0, 1, 2, 3, 4, 5, 6, 7, -1, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17};
constexpr BodyLayout kCoco17{"COCO-17", 17, kCoco17Names, 0, -1, 6, 8, 10, 5, 7, 9, -1, 12, 14, 16, 11, 13, 15, 2, 1, 4, 3};

using SourcePoints = std::vector<std::optional<Keypoint>>;

// How a layout's (x, y, third value) triples are read.
enum class TripleKind {
  kConfidence,  // OpenPose, COCO results: (0, 0, 0) or c < min_confidence = missing
  kVisibility,  // COCO annotations: v in {0, 1, 2}, v = 0 missing, else confidence 1
};

SourcePoints ParseTriples(const json& values, const BodyLayout& layout, TripleKind kind,
                          double min_confidence, const std::string& source,
                          const std::string& place) {
  SourcePoints points(layout.num_points);
  for (size_t i = 0; i < values.size(); ++i)
    if (!IsFiniteNumber(values[i]))
      Fail(source, StrCat(place, "[", i, "]"), "expected a finite number (",
           i / 3 < static_cast<size_t>(layout.num_points) ? std::string(layout.point_names[i / 3])
                                                          : StrCat("point ", i / 3),
           " ", "xyc"[i % 3], "), got ", Describe(values[i]));
  for (int p = 0; p < layout.num_points; ++p) {
    const double x = values[3 * p].get<double>();
    const double y = values[3 * p + 1].get<double>();
    const double c = values[3 * p + 2].get<double>();
    if (kind == TripleKind::kVisibility) {
      if (c != 0 && c != 1 && c != 2)
        Fail(source, StrCat(place, "[", 3 * p + 2, "]"), "expected a visibility 0, 1 or 2 (",
             layout.point_names[p], "), got ", Describe(values[3 * p + 2]));
      if (c == 0) continue;
      points[p] = Keypoint{Eigen::Vector2d(x, y), 1.0};
    } else {
      if ((x == 0 && y == 0 && c == 0) || c < min_confidence) continue;
      points[p] = Keypoint{Eigen::Vector2d(x, y), c};
    }
  }
  return points;
}

// Area of the bounding box of the present points; -1 when none is present.
// Ties between people are broken by the number of points, then input order.
std::pair<double, int> BoundingBoxSize(const SourcePoints& points) {
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  int count = 0;
  for (const auto& p : points) {
    if (!p) continue;
    lo = lo.cwiseMin(p->px);
    hi = hi.cwiseMax(p->px);
    ++count;
  }
  if (count == 0) return {-1.0, 0};
  return {(hi - lo).prod(), count};
}

// CheckFramesInsideImage for a frame mapped from `layout`'s points: when a
// joint lies outside the image and an input point does too, the message
// names the input point (a derived joint such as the chest, the shoulders'
// midpoint, is not in the file).
// The layout's points that joint `joint` was made from, as MapToOurJoints
// chooses them for these points (the pelvis from the hips' midpoint where
// the layout has no mid-hip point, the head from the ears, else the nose,
// else the eyes, ...).
std::vector<int> SourcePointsOf(const BodyLayout& l, const SourcePoints& points, int joint) {
  const auto both = [&](int a, int b) {
    return a >= 0 && b >= 0 && points[a] && points[b];
  };
  const auto pelvis = [&]() -> std::vector<int> {
    return l.mid_hip >= 0 ? std::vector<int>{l.mid_hip} : std::vector<int>{l.r_hip, l.l_hip};
  };
  const auto neck = [&]() -> std::vector<int> {
    return l.neck >= 0 ? std::vector<int>{l.neck} : std::vector<int>{l.r_shoulder, l.l_shoulder};
  };
  switch (joint) {
    case kRightShoulder: return {l.r_shoulder};
    case kRightElbow: return {l.r_elbow};
    case kRightWrist: return {l.r_wrist};
    case kLeftShoulder: return {l.l_shoulder};
    case kLeftElbow: return {l.l_elbow};
    case kLeftWrist: return {l.l_wrist};
    case kRightHip: return {l.r_hip};
    case kRightKnee: return {l.r_knee};
    case kRightAnkle: return {l.r_ankle};
    case kLeftHip: return {l.l_hip};
    case kLeftKnee: return {l.l_knee};
    case kLeftAnkle: return {l.l_ankle};
    case kPelvis: return pelvis();
    case kNeckBase: return neck();
    case kChest: {
      std::vector<int> out = pelvis();
      for (int p : neck()) out.push_back(p);
      return out;
    }
    case kHead:
      if (both(l.r_ear, l.l_ear)) return {l.r_ear, l.l_ear};
      if (l.nose >= 0 && points[l.nose]) return {l.nose};
      return {l.r_eye, l.l_eye};
  }
  return {};
}

void CheckMappedFrameInsideImage(const KeypointFrame& frame, const BodyLayout& layout,
                                 const SourcePoints& points, int width, int height,
                                 double tolerance, const std::string& source,
                                 const std::string& place) {
  auto outside = [&](const Keypoint& k) { return OutsideImage(k, width, height, tolerance); };
  for (int j = 0; j < kNumJoints; ++j) {
    if (!frame.joints[j] || !outside(*frame.joints[j])) continue;
    for (int p : SourcePointsOf(layout, points, j))
      if (p >= 0 && points[p] && outside(*points[p]))
        Fail(source, place, "frame index ", frame.index, ", ", layout.name, " keypoint ",
             layout.point_names[p], " (used for joint ", JointName(j), "): point (",
             points[p]->px.x(), ", ", points[p]->px.y(), ") lies outside the ", width, "x",
             height, " image by more than ", tolerance, " px (allowed: x in [0, ", width,
             "], y in [0, ", height, "])");
  }
  CheckFramesInsideImage(frame, width, height, tolerance, source, place);
}

std::optional<Keypoint> Midpoint(const std::optional<Keypoint>& a,
                                 const std::optional<Keypoint>& b) {
  if (!a || !b) return std::nullopt;
  return Keypoint{0.5 * (a->px + b->px), std::min(a->confidence, b->confidence)};
}

Keypoints2D MapToOurJoints(const BodyLayout& layout, const SourcePoints& points) {
  const auto get = [&](int i) -> std::optional<Keypoint> {
    return i < 0 ? std::nullopt : points[i];
  };
  Keypoints2D out;
  out[kRightShoulder] = get(layout.r_shoulder);
  out[kRightElbow] = get(layout.r_elbow);
  out[kRightWrist] = get(layout.r_wrist);
  out[kLeftShoulder] = get(layout.l_shoulder);
  out[kLeftElbow] = get(layout.l_elbow);
  out[kLeftWrist] = get(layout.l_wrist);
  out[kRightHip] = get(layout.r_hip);
  out[kRightKnee] = get(layout.r_knee);
  out[kRightAnkle] = get(layout.r_ankle);
  out[kLeftHip] = get(layout.l_hip);
  out[kLeftKnee] = get(layout.l_knee);
  out[kLeftAnkle] = get(layout.l_ankle);
  out[kPelvis] = layout.mid_hip >= 0 ? get(layout.mid_hip)
                                     : Midpoint(get(layout.r_hip), get(layout.l_hip));
  out[kNeckBase] = layout.neck >= 0 ? get(layout.neck)
                                    : Midpoint(get(layout.r_shoulder), get(layout.l_shoulder));
  if (out[kPelvis] && out[kNeckBase]) {
    const double t = ChestFraction();
    out[kChest] = Keypoint{(1 - t) * out[kPelvis]->px + t * out[kNeckBase]->px,
                           std::min(out[kPelvis]->confidence, out[kNeckBase]->confidence)};
  }
  if (auto ears = Midpoint(get(layout.r_ear), get(layout.l_ear))) {
    out[kHead] = ears;
  } else if (auto nose = get(layout.nose)) {
    out[kHead] = nose;
  } else {
    out[kHead] = Midpoint(get(layout.r_eye), get(layout.l_eye));
  }
  return out;
}

// One person of a frame as read, before the choice of the performer.
struct DetectedPerson {
  SourcePoints points;
  const BodyLayout* layout = nullptr;
  std::string place;  // where in its file
  double prominence = 0;  // PersonRule::kLargest's criterion: box area, or score
  int count = 0;          // present points
  std::optional<long long> track_id;  // the detector's identity, if it tracks people
};

// A detector's identity for a person: `record[key]` as a non-negative
// integer, or an array of one (OpenPose's "person_id": [3]); anything else
// (OpenPose's -1 when it does not track, a missing key) is none.
std::optional<long long> TrackId(const json& record, const char* key) {
  const auto it = record.find(key);
  if (it == record.end()) return std::nullopt;
  const json& v = it->is_array() && it->size() == 1 ? (*it)[0] : *it;
  const auto id = AsInteger(v);
  if (!id || *id < 0) return std::nullopt;
  return id;
}

std::optional<long long> CocoTrackId(const json& record) {
  if (auto id = TrackId(record, "track_id")) return id;
  return TrackId(record, "idx");  // AlphaPose's pose tracking
}

// One frame's performer: `people` (the frame's, in input order, read from
// the file `source`) as candidates for `follower` (a person none of whose
// points maps to one of our joints is none), the one taken mapped to our
// joints into frame->joints and checked against the image.
void ChooseAndMapPerson(const std::vector<DetectedPerson>& people, const std::string& source,
                        PersonFollower* follower, const KeypointReadOptions& options, int width,
                        int height, KeypointFrame* frame) {
  std::vector<PersonCandidate> candidates;
  std::vector<int> person_of;  // candidate -> person
  for (size_t p = 0; p < people.size(); ++p) {
    const DetectedPerson& d = people[p];
    PersonCandidate c{MapToOurJoints(*d.layout, d.points), d.prominence, d.count, d.track_id};
    if (std::none_of(c.joints.begin(), c.joints.end(), [](const auto& j) { return j.has_value(); }))
      continue;  // nothing of ours: no candidate
    candidates.push_back(std::move(c));
    person_of.push_back(static_cast<int>(p));
  }
  const int chosen = follower->Choose(candidates, frame->index);
  if (chosen < 0) return;
  const DetectedPerson& d = people[person_of[chosen]];
  frame->joints = std::move(candidates[chosen].joints);
  CheckMappedFrameInsideImage(*frame, *d.layout, d.points, width, height,
                              options.outside_tolerance_px, source, d.place);
}

// Checks the keypoints array of a COCO record: 51 numbers.
const json& CocoKeypointsArray(const json& record, const std::string& source,
                               const std::string& place) {
  const auto it = record.find("keypoints");
  if (it == record.end())
    Fail(source, place + ".keypoints", "missing; expected 51 numbers (17 x, y, v triples)");
  if (!it->is_array() || it->size() != 51)
    Fail(source, place + ".keypoints", "expected 51 numbers (17 x, y, v triples), got ",
         it->is_array() ? StrCat(it->size(), " values") : Describe(*it));
  return *it;
}

// An image id: an integer or a string; returns its key for maps.
std::string ImageIdKey(const json& value, const std::string& source, const std::string& place) {
  if (AsInteger(value)) return StrCat(*AsInteger(value));
  if (value.is_string()) return "\"" + value.get<std::string>() + "\"";
  Fail(source, place, "expected an image id (an integer or a string), got ", Describe(value));
}

// The frame number a string image id names: its last run of digits
// ("000123.jpg", "frame_12.png", "video3/0045.jpg": 123, 12, 45); nullopt
// without digits or beyond INT_MAX.
std::optional<long long> NumberInImageId(const std::string& id) {
  size_t end = id.find_last_of("0123456789");
  if (end == std::string::npos) return std::nullopt;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(id[begin - 1]))) --begin;
  std::string_view digits(id.data() + begin, end + 1 - begin);
  while (digits.size() > 1 && digits.front() == '0') digits.remove_prefix(1);
  if (digits.size() > 10) return std::nullopt;
  long long n = 0;
  std::from_chars(digits.data(), digits.data() + digits.size(), n);
  if (n > INT_MAX) return std::nullopt;
  return n;
}

// The frame number a file's name names (NumberInImageId of its stem):
// nullopt without digits; InputError naming the file when the number is
// beyond INT_MAX.
std::optional<long long> FileFrameNumber(const fs::path& path) {
  const std::string stem = path.stem().string();
  const auto number = NumberInImageId(stem);
  if (!number && stem.find_first_of("0123456789") != std::string::npos)
    Fail(path.string(), "", "the frame number in the file name is beyond ", INT_MAX,
         "; expected a frame number");
  return number;
}

// Frame index per image: the image id when every id is an integer in
// [0, INT_MAX] (negative ids are errors). Integer ids beyond INT_MAX
// (PoseTrack's 10003420000: 1, the video's number, the frame's in 4 digits)
// are the number each image's file name names when every image has one and
// no two name the same ("images/val/000342_mpii_test/000012.jpg": 12), else
// the frame's digits when every id is PoseTrack's of one video, else their
// offset from the smallest id. When every id is a string naming a
// number (NumberInImageId: AlphaPose's "123.jpg") and no two name the same,
// that number; else the position in `ordered_ids`. `file_names` is empty or
// one per id ("" where the image has none).
std::vector<int> FrameIndicesForImages(const std::vector<json>& ordered_ids,
                                       const std::vector<std::string>& places,
                                       const std::vector<std::string>& file_names,
                                       const std::string& source) {
  const size_t n = ordered_ids.size();
  // The numbers the strings name, when each names one and no two the same.
  const auto distinct_numbers = [&](const auto& text_of) -> std::optional<std::vector<int>> {
    std::vector<int> out(n);
    std::set<long long> seen;
    for (size_t i = 0; i < n; ++i) {
      const std::optional<std::string> text = text_of(i);
      const auto number = text ? NumberInImageId(*text) : std::nullopt;
      if (!number || !seen.insert(*number).second) return std::nullopt;
      out[i] = static_cast<int>(*number);
    }
    return out;
  };
  bool all_integers = true;
  for (const json& id : ordered_ids) all_integers &= AsInteger(id).has_value();
  if (!all_integers) {
    const auto numbered = distinct_numbers([&](size_t i) -> std::optional<std::string> {
      if (!ordered_ids[i].is_string()) return std::nullopt;
      return ordered_ids[i].get<std::string>();
    });
    if (numbered) return *numbered;
    std::vector<int> indices(n);
    for (size_t i = 0; i < n; ++i) indices[i] = static_cast<int>(i);
    return indices;
  }
  std::vector<int> indices(n);
  long long smallest = 0, largest = 0;
  for (size_t i = 0; i < n; ++i) {
    const long long id = *AsInteger(ordered_ids[i]);
    if (id < 0)
      Fail(source, places[i], "image id ", id,
           " cannot be a frame index; expected a non-negative integer");
    smallest = i == 0 ? id : std::min(smallest, id);
    largest = i == 0 ? id : std::max(largest, id);
  }
  if (largest <= INT_MAX) {
    for (size_t i = 0; i < n; ++i) indices[i] = static_cast<int>(*AsInteger(ordered_ids[i]));
    return indices;
  }
  if (file_names.size() == n) {
    const auto named = distinct_numbers([&](size_t i) -> std::optional<std::string> {
      if (file_names[i].empty()) return std::nullopt;
      return file_names[i];
    });
    if (named) return *named;
  }
  // PoseTrack's layout, 1 + the video's six digits + the frame's four
  // (10003420012: video 000342, frame 12), one video: the frame's digits,
  // so that results missing the first frames keep their numbers.
  const bool posetrack = std::all_of(ordered_ids.begin(), ordered_ids.end(), [&](const json& id) {
    const long long v = *AsInteger(id);
    return v >= 10'000'000'000LL && v < 20'000'000'000LL && v / 10000 == smallest / 10000;
  });
  if (posetrack) {
    for (size_t i = 0; i < n; ++i) indices[i] = static_cast<int>(*AsInteger(ordered_ids[i]) % 10000);
    return indices;
  }
  if (largest - smallest > INT_MAX) {
    const size_t at = static_cast<size_t>(
        std::find_if(ordered_ids.begin(), ordered_ids.end(),
                     [&](const json& id) { return *AsInteger(id) == largest; }) -
        ordered_ids.begin());
    Fail(source, places[at], "image id ", largest, " is more than ", INT_MAX,
         " after the smallest, ", smallest,
         "; expected image ids that number frames (or file names that do)");
  }
  for (size_t i = 0; i < n; ++i)
    indices[i] = static_cast<int>(*AsInteger(ordered_ids[i]) - smallest);
  return indices;
}

// COCO's images (ids in input order, with their places) as frames sorted by
// index, each with its performer chosen among `people` (per image).
void MapChosenPeople(const std::vector<json>& ids, const std::vector<std::string>& id_places,
                     const std::vector<std::string>& file_names,
                     std::vector<std::vector<DetectedPerson>> people,
                     const KeypointReadOptions& options, PersonChoiceSummary* summary,
                     KeypointSequence* sequence) {
  const std::vector<int> indices =
      FrameIndicesForImages(ids, id_places, file_names, sequence->source);
  std::vector<KeypointFrame> frames(ids.size());
  std::vector<std::string> places = id_places;
  for (size_t i = 0; i < ids.size(); ++i) frames[i].index = indices[i];
  const std::vector<size_t> order = SortFrames(&frames, &places, sequence->source);
  PersonFollower follower(options.people);
  for (size_t i = 0; i < order.size(); ++i)
    ChooseAndMapPerson(people[order[i]], sequence->source, &follower, options, sequence->width,
                       sequence->height, &frames[i]);
  if (summary) *summary = follower.summary();
  sequence->frames = std::move(frames);
}

KeypointSequence CocoDatasetFromJson(const json& root, const std::string& source,
                                     const KeypointReadOptions& options,
                                     PersonChoiceSummary* summary) {
  KeypointSequence sequence;
  sequence.source = source;
  sequence.fps = options.fps;
  const auto annotations = root.find("annotations");
  if (annotations == root.end())
    Fail(source, "annotations", "missing; expected the COCO \"annotations\" array");
  if (!annotations->is_array())
    Fail(source, "annotations", "expected an array of annotations, got ",
         Describe(*annotations));

  // Images, in the order listed (or of first appearance in the annotations).
  std::vector<json> ids;
  std::vector<std::string> id_places;
  std::vector<std::string> file_names;  // one per image of the list
  std::map<std::string, size_t> slot_of_id;
  std::optional<std::pair<int, int>> size;
  std::string size_place;
  const auto images = root.find("images");
  const bool has_images = images != root.end();
  if (has_images) {
    if (!images->is_array())
      Fail(source, "images", "expected an array of images, got ", Describe(*images));
    for (size_t i = 0; i < images->size(); ++i) {
      const json& image = (*images)[i];
      const std::string place = StrCat("images[", i, "]");
      if (!image.is_object())
        Fail(source, place, "expected an image object {\"id\", \"width\", \"height\"}, got ",
             Describe(image));
      const auto id = image.find("id");
      if (id == image.end()) Fail(source, place + ".id", "missing; every image needs an id");
      const std::string key = ImageIdKey(*id, source, place + ".id");
      if (const auto seen = slot_of_id.find(key); seen != slot_of_id.end())
        Fail(source, place + ".id", "image id ", Describe(*id), " repeats ",
             id_places[seen->second]);
      slot_of_id[key] = ids.size();
      ids.push_back(*id);
      id_places.push_back(place + ".id");
      const auto file_name = image.find("file_name");
      file_names.push_back(file_name != image.end() && file_name->is_string()
                               ? file_name->get<std::string>()
                               : std::string());
      const bool has_w = image.contains("width"), has_h = image.contains("height");
      if (has_w || has_h) {
        int w = 0, h = 0;
        const json pair = json::array({has_w ? image["width"] : json(nullptr),
                                       has_h ? image["height"] : json(nullptr)});
        ParseImageSize(pair, source, place + ".width/height", &w, &h);
        if (size && (size->first != w || size->second != h))
          Fail(source, place, "image size ", w, "x", h, " differs from ", size_place, "'s ",
               size->first, "x", size->second, "; all images must have the same size");
        if (!size) {
          size = std::make_pair(w, h);
          size_place = place;
        }
      }
    }
  }

  // Every annotation's person, per image; the performer is chosen below.
  std::vector<std::vector<DetectedPerson>> people(ids.size());
  for (size_t i = 0; i < annotations->size(); ++i) {
    const json& annotation = (*annotations)[i];
    const std::string place = StrCat("annotations[", i, "]");
    if (!annotation.is_object())
      Fail(source, place, "expected an annotation object {\"image_id\", \"keypoints\"}, got ",
           Describe(annotation));
    const auto image_id = annotation.find("image_id");
    if (image_id == annotation.end())
      Fail(source, place + ".image_id", "missing; every annotation needs an image_id");
    const std::string key = ImageIdKey(*image_id, source, place + ".image_id");
    auto slot = slot_of_id.find(key);
    if (slot == slot_of_id.end()) {
      if (has_images)
        Fail(source, place + ".image_id", "image ", Describe(*image_id),
             " is not in the images list");
      slot = slot_of_id.emplace(key, ids.size()).first;
      ids.push_back(*image_id);
      id_places.push_back(place + ".image_id");
      people.emplace_back();
    }
    if (const auto crowd = annotation.find("iscrowd");
        crowd != annotation.end() && AsInteger(*crowd) == 1)
      continue;  // crowd regions carry no single person
    const json& values = CocoKeypointsArray(annotation, source, place);
    SourcePoints points = ParseTriples(values, kCoco17, TripleKind::kVisibility,
                                       options.min_confidence, source, place + ".keypoints");
    const auto box = BoundingBoxSize(points);
    people[slot->second].push_back({std::move(points), &kCoco17, place, box.first,
                                    box.second, CocoTrackId(annotation)});
  }

  if (size) {
    sequence.width = size->first;
    sequence.height = size->second;
  } else if (options.image_width > 0) {
    sequence.width = options.image_width;
    sequence.height = options.image_height;
  } else {
    Fail(source, "images",
         "no image carries width and height; pass the image size with --image-size WxH");
  }

  MapChosenPeople(ids, id_places, file_names, std::move(people), options, summary, &sequence);
  return sequence;
}

KeypointSequence CocoResultsFromJson(const json& root, const std::string& source,
                                     const KeypointReadOptions& options,
                                     PersonChoiceSummary* summary) {
  KeypointSequence sequence;
  sequence.source = source;
  sequence.fps = options.fps;
  if (options.image_width <= 0)
    Fail(source, "",
         "COCO results carry no image size; pass the image size with --image-size WxH");
  sequence.width = options.image_width;
  sequence.height = options.image_height;

  std::vector<json> ids;
  std::vector<std::string> id_places;
  std::map<std::string, size_t> slot_of_id;
  std::vector<std::vector<DetectedPerson>> people;
  for (size_t i = 0; i < root.size(); ++i) {
    const json& result = root[i];
    const std::string place = StrCat("[", i, "]");
    if (!result.is_object())
      Fail(source, place,
           "expected a result object {\"image_id\", \"keypoints\", \"score\"}, got ",
           Describe(result));
    const auto image_id = result.find("image_id");
    if (image_id == result.end())
      Fail(source, place + ".image_id", "missing; every result needs an image_id");
    const std::string key = ImageIdKey(*image_id, source, place + ".image_id");
    const auto score = result.find("score");
    if (score == result.end())
      Fail(source, place + ".score", "missing; every result needs a score");
    if (!IsFiniteNumber(*score))
      Fail(source, place + ".score", "expected a finite number, got ", Describe(*score));
    const json& values = CocoKeypointsArray(result, source, place);
    SourcePoints points = ParseTriples(values, kCoco17, TripleKind::kConfidence,
                                       options.min_confidence, source, place + ".keypoints");
    auto slot = slot_of_id.find(key);
    if (slot == slot_of_id.end()) {
      slot = slot_of_id.emplace(key, ids.size()).first;
      ids.push_back(*image_id);
      id_places.push_back(place + ".image_id");
      people.emplace_back();
    }
    const int count = BoundingBoxSize(points).second;
    people[slot->second].push_back({std::move(points), &kCoco17, place,
                                    score->get<double>(), count, CocoTrackId(result)});
  }
  MapChosenPeople(ids, id_places, {}, std::move(people), options, summary, &sequence);
  return sequence;
}

// Every person of one OpenPose file (a frame), checked, in the order listed.
std::vector<DetectedPerson> OpenPosePeopleFromJson(const json& root, const std::string& source,
                                                   const KeypointReadOptions& options) {
  if (!root.is_object())
    Fail(source, "", "expected an OpenPose object {\"version\": ..., \"people\": [...]}, got ",
         Describe(root));
  const auto people = root.find("people");
  if (people == root.end())
    Fail(source, "people", "missing; expected the array of detected people");
  if (!people->is_array())
    Fail(source, "people", "expected an array of people, got ", Describe(*people));
  std::vector<DetectedPerson> out;
  for (size_t i = 0; i < people->size(); ++i) {
    const json& person = (*people)[i];
    const std::string place = StrCat("people[", i, "]");
    if (!person.is_object())
      Fail(source, place, "expected a person object with \"pose_keypoints_2d\", got ",
           Describe(person));
    const auto values = person.find("pose_keypoints_2d");
    const std::string values_place = place + ".pose_keypoints_2d";
    if (values == person.end())
      Fail(source, values_place, "missing; expected the person's body keypoints");
    if (!values->is_array())
      Fail(source, values_place, "expected an array of x, y, confidence triples, got ",
           Describe(*values));
    if (values->empty()) continue;  // OpenPose run without the body model
    const BodyLayout* layout = values->size() == 75   ? &kBody25
                               : values->size() == 54 ? &kCoco18
                                                      : nullptr;
    if (layout == nullptr)
      Fail(source, values_place,
           "expected 75 numbers (BODY_25) or 54 numbers (COCO-18: 18 x, y, confidence "
           "triples), got ",
           values->size());
    SourcePoints points = ParseTriples(*values, *layout, TripleKind::kConfidence,
                                       options.min_confidence, source, values_place);
    const auto box = BoundingBoxSize(points);
    out.push_back({std::move(points), layout, place, box.first, box.second,
                   TrackId(person, "person_id")});
  }
  return out;
}

// ---------------------------------------------------------------------------
// OpenPose folders.

constexpr std::string_view kOpenPoseSuffix = "_keypoints.json";

// The frame number of an OpenPose file name "<anything><digits>_keypoints.json"
// (the digits right before the suffix); nullopt when the name does not match.
std::optional<long long> OpenPoseFrameNumber(const std::string& name) {
  if (name.size() <= kOpenPoseSuffix.size() || !name.ends_with(kOpenPoseSuffix))
    return std::nullopt;
  const std::string_view stem(name.data(), name.size() - kOpenPoseSuffix.size());
  size_t begin = stem.size();
  while (begin > 0 && stem[begin - 1] >= '0' && stem[begin - 1] <= '9') --begin;
  if (begin == stem.size()) return std::nullopt;
  std::string_view digits = stem.substr(begin);
  while (digits.size() > 1 && digits.front() == '0') digits.remove_prefix(1);
  if (digits.size() > 18) return LLONG_MAX;
  long long number = 0;
  std::from_chars(digits.data(), digits.data() + digits.size(), number);
  return number;
}

void RequireImageSizeFor(const char* what, const KeypointReadOptions& options,
                         const std::string& source) {
  if (options.image_width <= 0 || options.image_height <= 0)
    Fail(source, "", what,
         " carry no image size; pass the image size with --image-size WxH (e.g. --image-size "
         "1920x1080)");
}

// A file of a folder and the frame number its name names.
struct NumberedFile {
  long long number;
  fs::path path;
  std::string stem;
};

// Sorts numbered files by number; InputError naming a file of the number
// of another.
void SortNumberedFiles(std::vector<NumberedFile>* files) {
  std::vector<NumberedFile>& entries = *files;
  std::sort(entries.begin(), entries.end(), [](const NumberedFile& a, const NumberedFile& b) {
    return a.number != b.number ? a.number < b.number : a.path < b.path;
  });
  for (size_t i = 1; i < entries.size(); ++i)
    if (entries[i].number == entries[i - 1].number)
      Fail(entries[i].path.string(), "", "frame number ", entries[i].number,
           " repeats the one of ", entries[i - 1].path.filename().string());
}

// One file as ReadNumberedFiles' list: numbered by its name (0 without a
// number, and then no stem: no YOLO video rule).
std::vector<NumberedFile> SingleNumberedFile(const fs::path& path) {
  const auto number = FileFrameNumber(path);
  return {{number.value_or(0), path, number ? path.stem().string() : ""}};
}

// A sequence of frames, one per numbered file, each file's people read by
// `people_of` and the performer followed across them.
KeypointSequence ReadNumberedFiles(
    const fs::path& folder, const std::vector<NumberedFile>& files, const char* what,
    const KeypointReadOptions& options, PersonChoiceSummary* summary,
    const std::function<std::vector<DetectedPerson>(const fs::path&)>& people_of,
    long long number_offset = 0) {
  RequireImageSizeFor(what, options, folder.string());
  KeypointSequence sequence;
  sequence.source = folder.string();
  sequence.width = options.image_width;
  sequence.height = options.image_height;
  sequence.fps = options.fps;
  PersonFollower follower(options.people);
  for (const NumberedFile& file : files) {
    KeypointFrame frame;
    frame.index = static_cast<int>(file.number + number_offset);
    const std::string name = file.path.string();
    ChooseAndMapPerson(people_of(file.path), name, &follower, options, sequence.width,
                       sequence.height, &frame);
    sequence.frames.push_back(std::move(frame));
  }
  if (summary) *summary = follower.summary();
  return sequence;
}

KeypointSequence ReadOpenPoseFolder(const fs::path& folder, const KeypointReadOptions& options,
                                    PersonChoiceSummary* summary) {
  const std::string source = folder.string();
  std::vector<NumberedFile> entries;
  std::error_code ec;
  fs::directory_iterator it(folder, ec);
  if (ec) Fail(source, "", "cannot list the folder: ", ec.message());
  for (const fs::directory_entry& entry : it) {
    std::error_code type_ec;
    if (!entry.is_regular_file(type_ec)) continue;
    const std::string name = entry.path().filename().string();
    const auto number = OpenPoseFrameNumber(name);
    if (!number) continue;  // not an OpenPose file: ignored
    if (*number > INT_MAX)
      Fail(entry.path().string(), "", "the frame number in the file name is ",
           *number == LLONG_MAX ? std::string("more than 18 digits long") : std::to_string(*number),
           "; expected at most ", INT_MAX);
    entries.push_back({*number, entry.path(), entry.path().stem().string()});
  }
  if (entries.empty())
    Fail(source, "",
         "no OpenPose files in this folder; expected files named "
         "<name>_<frame number>_keypoints.json (e.g. video_000000000000_keypoints.json)");
  SortNumberedFiles(&entries);
  // The performer followed across the files (OpenPose numbers the people of
  // each file anew), file by file: only the chosen person is kept.
  return ReadNumberedFiles(folder, entries, "OpenPose files", options, summary,
                           [&](const fs::path& path) {
                             return OpenPosePeopleFromJson(ReadJsonFile(path), path.string(),
                                                           options);
                           });
}

// ---------------------------------------------------------------------------
// MMPose (its inferencer's `pred_out_dir`): a video's file (an array of
// {"frame_id", "instances"}), an image's file (an array of instances) and
// a folder of image files.

// The people of one MMPose frame: instances {"keypoints": [[x, y], ...],
// "keypoint_scores": [...]}, COCO-17 or a layout that begins with its 17
// points (Halpe-26, COCO-WholeBody's 133); a point whose score is below
// min_confidence is missing.
std::vector<DetectedPerson> MmposePeopleFromJson(const json& instances, const std::string& source,
                                                 const std::string& place,
                                                 const KeypointReadOptions& options) {
  if (!instances.is_array())
    Fail(source, place, "expected an array of instances {\"keypoints\", \"keypoint_scores\"}, got ",
         Describe(instances));
  std::vector<DetectedPerson> out;
  for (size_t i = 0; i < instances.size(); ++i) {
    const json& instance = instances[i];
    const std::string at = StrCat(place, "[", i, "]");
    if (!instance.is_object())
      Fail(source, at, "expected an instance {\"keypoints\", \"keypoint_scores\"}, got ",
           Describe(instance));
    const auto points_it = instance.find("keypoints");
    const auto scores_it = instance.find("keypoint_scores");
    if (points_it == instance.end())
      Fail(source, at + ".keypoints", "missing; expected the instance's [x, y] points");
    if (scores_it == instance.end())
      Fail(source, at + ".keypoint_scores", "missing; expected one score per point");
    const json& xy = *points_it;
    const json& scores = *scores_it;
    if (!xy.is_array() || (xy.size() != 17 && xy.size() != 26 && xy.size() != 133))
      Fail(source, at + ".keypoints",
           "expected 17 [x, y] points (COCO), 26 (Halpe) or 133 (COCO-WholeBody), whose first "
           "17 are COCO's body; got ",
           xy.is_array() ? StrCat(xy.size(), " points") : Describe(xy));
    if (!scores.is_array() || scores.size() != xy.size())
      Fail(source, at + ".keypoint_scores", "expected ", xy.size(), " scores (one per point), got ",
           scores.is_array() ? StrCat(scores.size(), " values") : Describe(scores));
    SourcePoints points(kCoco17.num_points);
    for (int p = 0; p < kCoco17.num_points; ++p) {
      const json& point = xy[p];
      const std::string point_at = StrCat(at, ".keypoints[", p, "]");
      if (!point.is_array() || point.size() != 2)
        Fail(source, point_at, "expected [x, y] (", kCoco17Names[p], "), got ", Describe(point),
             point.is_array() && point.size() == 3
                 ? " (3D points, as MMPose's 3D inferencer writes, are not 2D keypoints)"
                 : "");
      for (int c = 0; c < 2; ++c)
        if (!IsFiniteNumber(point[c]))
          Fail(source, StrCat(point_at, "[", c, "]"), "expected a finite number (",
               kCoco17Names[p], " ", "xy"[c], "), got ", Describe(point[c]));
      if (!IsFiniteNumber(scores[p]))
        Fail(source, StrCat(at, ".keypoint_scores[", p, "]"), "expected a finite number (",
             kCoco17Names[p], "), got ", Describe(scores[p]));
      const double x = point[0].get<double>(), y = point[1].get<double>();
      const double c = scores[p].get<double>();
      if ((x == 0 && y == 0 && c == 0) || c < options.min_confidence) continue;
      points[p] = Keypoint{Eigen::Vector2d(x, y), c};
    }
    const auto box = BoundingBoxSize(points);
    out.push_back({std::move(points), &kCoco17, at, box.first, box.second,
                   TrackId(instance, "track_id")});
  }
  return out;
}

// An MMPose video's file: [{"frame_id": 0, "instances": [...]}, ...], at
// `place` of the file; frame_id is first_frame_id for frame 0 (the demo
// script counts from 1).
KeypointSequence MmposeVideoFromJson(const json& root, const std::string& source,
                                     const KeypointReadOptions& options,
                                     PersonChoiceSummary* summary,
                                     const std::string& place = "", int first_frame_id = 0) {
  RequireImageSizeFor("MMPose files", options, source);
  KeypointSequence sequence;
  sequence.source = source;
  sequence.width = options.image_width;
  sequence.height = options.image_height;
  sequence.fps = options.fps;
  std::vector<json> ids;
  std::vector<std::string> id_places;
  std::vector<std::vector<DetectedPerson>> people;
  for (size_t i = 0; i < root.size(); ++i) {
    const json& frame = root[i];
    const std::string at = StrCat(place, "[", i, "]");
    if (!frame.is_object())
      Fail(source, at, "expected a frame {\"frame_id\", \"instances\"}, got ", Describe(frame));
    const auto id = frame.find("frame_id");
    if (id == frame.end()) Fail(source, at + ".frame_id", "missing; every frame needs its number");
    const auto number = AsInteger(*id);
    if (!number)
      Fail(source, at + ".frame_id", "expected a frame number (an integer), got ", Describe(*id));
    if (*number < first_frame_id || *number - first_frame_id > INT_MAX)
      Fail(source, at + ".frame_id", "frame ", *number, "; expected a frame number from ",
           first_frame_id, " to ", INT_MAX + static_cast<long long>(first_frame_id),
           first_frame_id == 1 ? " (MMPose's demo script counts frames from 1)" : "");
    const auto instances = frame.find("instances");
    if (instances == frame.end())
      Fail(source, at + ".instances", "missing; expected the frame's array of instances");
    people.push_back(MmposePeopleFromJson(*instances, source, at + ".instances", options));
    ids.push_back(*number - first_frame_id);
    id_places.push_back(at + ".frame_id");
  }
  MapChosenPeople(ids, id_places, {}, std::move(people), options, summary, &sequence);
  return sequence;
}

// One MMPose image's file (an array of instances): one frame, numbered by
// the number its file name names ("000123.json": 123), else 0.
KeypointSequence MmposeImageFromJson(const json& root, const fs::path& path,
                                     const KeypointReadOptions& options,
                                     PersonChoiceSummary* summary,
                                     const std::string& place = "") {
  return ReadNumberedFiles(path, SingleNumberedFile(path), "MMPose files", options, summary,
                           [&](const fs::path&) {
                             return MmposePeopleFromJson(root, path.string(), place, options);
                           });
}

// MMPose's demo scripts (topdown_demo_with_mmdet.py --save-predictions):
// {"meta_info": {...}, "instance_info": ...}. The instances of
// instance_info, checked to be of a COCO-based layout by meta_info's point
// names when it has them.
const json& MmposeDemoInstanceInfo(const json& root, const std::string& source) {
  const auto meta = root.find("meta_info");
  if (meta != root.end() && meta->is_object()) {
    const auto names = meta->find("keypoint_id2name");
    if (names != meta->end() && names->is_object()) {
      const auto dataset = meta->find("dataset_name");
      const std::string dataset_name =
          dataset != meta->end() && dataset->is_string() ? dataset->get<std::string>() : "";
      for (int p = 0; p < kCoco17.num_points; ++p) {
        const auto name = names->find(std::to_string(p));
        if (name == names->end() || !name->is_string() || *name != kCoco17Names[p])
          Fail(source, StrCat("meta_info.keypoint_id2name.", p), "point ", p, " is ",
               name == names->end() ? std::string("not named") : name->dump(),
               "; expected \"", kCoco17Names[p], "\": the first 17 points must be COCO's body "
               "points (COCO, Halpe, COCO-WholeBody models)",
               dataset_name.empty() ? "" : "; the file's dataset is \"" + dataset_name + "\"");
      }
    }
  }
  const auto info = root.find("instance_info");
  if (info == root.end())
    Fail(source, "instance_info", "missing; expected MMPose's predictions under \"instance_info\"");
  if (!info->is_array())
    Fail(source, "instance_info", "expected an array of frames {\"frame_id\", \"instances\"} (a "
         "video's) or of instances (an image's), got ", Describe(*info));
  return *info;
}

// Whether an array of MMPose predictions is a video's (frames).
bool IsMmposeFrames(const json& array) {
  return !array.empty() && array.front().is_object() &&
         (array.front().contains("frame_id") || array.front().contains("instances"));
}

// A demo script's file: a video's frames (frame_id counted from 1) or an
// image's instances (numbered by the file's name, as an image's file).
KeypointSequence MmposeDemoFromJson(const json& root, const fs::path& path,
                                    const KeypointReadOptions& options,
                                    PersonChoiceSummary* summary) {
  const std::string source = path.string();
  const json& info = MmposeDemoInstanceInfo(root, source);
  if (IsMmposeFrames(info))
    return MmposeVideoFromJson(info, source, options, summary, "instance_info", 1);
  return MmposeImageFromJson(info, path, options, summary, "instance_info");
}

// Whether a folder holds OpenPose files (OpenPoseFrameNumber names them).
bool FolderHasOpenPoseFiles(const fs::path& folder) {
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    std::error_code type_ec;
    if (entry.is_regular_file(type_ec) && OpenPoseFrameNumber(entry.path().filename().string()))
      return true;
  }
  return false;
}

// OpenPifPaf's file names: an image's "<image>.predictions.json", a
// video's "<video>.openpifpaf.json" (openpifpaf.video's default).
constexpr std::string_view kOpenPifPafImageSuffix = ".predictions.json";
constexpr std::string_view kOpenPifPafVideoSuffix = ".openpifpaf.json";

bool IsOpenPifPafImageFile(const fs::path& path) {
  return path.filename().string().ends_with(kOpenPifPafImageSuffix);
}

bool IsOpenPifPafName(const fs::path& path) {
  return IsOpenPifPafImageFile(path) ||
         path.filename().string().ends_with(kOpenPifPafVideoSuffix);
}

using NameFilter = bool (*)(const fs::path&);

// The files of `folder` with extension `ext` (and, with `accept`, a name it
// accepts) whose stem names a number (its last run of digits,
// NumberInImageId), sorted by it; others are ignored (as OpenPose's stray
// files). InputError naming a file of the number of another, or the folder
// when there is none (`none`, else a message naming every format's files).
std::vector<NumberedFile> ListNumberedFiles(const fs::path& folder, const std::string& ext,
                                            NameFilter accept = nullptr,
                                            const char* none = nullptr) {
  const std::string source = folder.string();
  std::vector<NumberedFile> entries;
  std::error_code ec;
  fs::directory_iterator it(folder, ec);
  if (ec) Fail(source, "", "cannot list the folder: ", ec.message());
  // A .json without a number is most likely a video's MMPose file (named
  // after the video), a "*.openpifpaf.json" a video's OpenPifPaf file: the
  // message says to pass it itself.
  std::string unnumbered, pifpaf_video;
  for (const fs::directory_entry& entry : it) {
    std::error_code type_ec;
    if (!entry.is_regular_file(type_ec)) continue;
    const fs::path& path = entry.path();
    if (pifpaf_video.empty() && path.filename().string().ends_with(kOpenPifPafVideoSuffix))
      pifpaf_video = path.filename().string();
    if (path.extension() != ext || (accept && !accept(path))) continue;
    if (const auto number = FileFrameNumber(path))
      entries.push_back({*number, path, path.stem().string()});
    else if (unnumbered.empty() && ext == ".json")
      unnumbered = path.filename().string();
  }
  if (entries.empty()) {
    if (none) Fail(source, "", none);
    Fail(source, "",
         "no keypoint files in this folder; expected OpenPose's, named <name>_<frame "
         "number>_keypoints.json (e.g. video_000000000000_keypoints.json), MMPose's, named "
         "after numbered images (e.g. 000012.json), OpenPifPaf's, named <image>.predictions.json "
         "(e.g. 000012.jpg.predictions.json), or YOLO's labels, named after numbered images or "
         "video frames (e.g. 000012.txt, video_12.txt)",
         !pifpaf_video.empty()
             ? "; " + pifpaf_video + " is a video's OpenPifPaf predictions (one file: pass it, "
               "not its folder)"
         : unnumbered.empty() ? std::string()
                              : "; " + unnumbered + " has no number in its name (a video's "
                                "MMPose predictions are one file: pass it, not its folder)");
  }
  SortNumberedFiles(&entries);
  return entries;
}

bool IsNotOpenPifPafName(const fs::path& path) { return !IsOpenPifPafName(path); }

// A folder of MMPose image files, "<image name>.json", each numbered by the
// number its name names (000123.json: frame 123).
KeypointSequence ReadMmposeFolder(const fs::path& folder, const KeypointReadOptions& options,
                                  PersonChoiceSummary* summary) {
  const auto files = ListNumberedFiles(folder, ".json", IsNotOpenPifPafName);
  return ReadNumberedFiles(folder, files, "MMPose files", options, summary,
                           [&](const fs::path& path) {
                             const std::string file = path.string();
                             const json root = ReadJsonFile(path);
                             // The inferencer's array, or a demo script's
                             // {"meta_info", "instance_info"}.
                             const bool demo = root.is_object() && root.contains("instance_info");
                             const json& instances =
                                 demo ? MmposeDemoInstanceInfo(root, file) : root;
                             if (instances.is_array() && IsMmposeFrames(instances))
                               Fail(file, demo ? "instance_info" : "",
                                    "is a video's MMPose predictions (frames with "
                                    "\"frame_id\"), not an image's; pass the file itself");
                             if (!instances.is_array())
                               Fail(file, "", "expected an MMPose image's array of instances "
                                    "{\"keypoints\", \"keypoint_scores\"}, got ", Describe(root));
                             return MmposePeopleFromJson(instances, file,
                                                         demo ? "instance_info" : "", options);
                           });
}

// ---------------------------------------------------------------------------
// OpenPifPaf: an image's predictions (`openpifpaf.predict --json-output`,
// "<image>.predictions.json": an array of annotations), a folder of them, and
// a video's (`openpifpaf.video --json-output`, "<video>.openpifpaf.json": one
// {"frame", "predictions"} object per line, frames counted from 1, in order).

bool StartsWithUtf8Bom(std::string_view text) { return text.starts_with("\xEF\xBB\xBF"); }

// The people of one image: annotations {"keypoints": [x, y, c] x 17 (COCO)
// or x 133 (COCO-WholeBody, whose first 17 are COCO's), "bbox", "score",
// "category_id", "id_" (a tracking decoder's identity)}. OpenPifPaf writes
// a point it did not find as 0, 0, 0.
std::vector<DetectedPerson> OpenPifPafPeopleFromJson(const json& predictions,
                                                     const std::string& source,
                                                     const std::string& place,
                                                     const KeypointReadOptions& options) {
  if (!predictions.is_array())
    Fail(source, place, "expected an array of OpenPifPaf annotations {\"keypoints\", \"bbox\", "
         "\"score\"}, got ", Describe(predictions));
  std::vector<DetectedPerson> out;
  for (size_t i = 0; i < predictions.size(); ++i) {
    const json& annotation = predictions[i];
    const std::string at = StrCat(place, "[", i, "]");
    if (!annotation.is_object())
      Fail(source, at, "expected an annotation {\"keypoints\", \"bbox\", \"score\"}, got ",
           Describe(annotation));
    const auto values = annotation.find("keypoints");
    if (values == annotation.end())
      Fail(source, at + ".keypoints",
           annotation.contains("bbox") ? "missing: this is an object detection (a box without "
                                         "points), not a pose; expected OpenPifPaf's body "
                                         "keypoints (a cocokp or wholebody checkpoint)"
                                       : "missing; expected 51 numbers (17 x, y, confidence "
                                         "triples)");
    if (!values->is_array() || (values->size() != 51 && values->size() != 399))
      Fail(source, at + ".keypoints",
           "expected 51 numbers (17 COCO x, y, confidence triples) or 399 (COCO-WholeBody's "
           "133, whose first 17 are COCO's body), got ",
           values->is_array() ? StrCat(values->size(), " values") : Describe(*values));
    SourcePoints points = ParseTriples(*values, kCoco17, TripleKind::kConfidence,
                                       options.min_confidence, source, at + ".keypoints");
    const auto box = BoundingBoxSize(points);
    out.push_back({std::move(points), &kCoco17, at, box.first, box.second,
                   TrackId(annotation, "id_")});
  }
  return out;
}

}  // namespace

// (Outside the anonymous namespace: KeypointLineReader's Impl holds one.)
namespace keypoints_internal {

// A video's frames, line by line in frame order, each line's performer
// chosen as it comes (the frames are never all held, as a long video's
// people would be).
class OpenPifPafLines {
 public:
  OpenPifPafLines(const std::string& source, const KeypointReadOptions& options)
      : source_(source), options_(options), follower_(options.people) {
    RequireImageSizeFor("OpenPifPaf files", options, source);
    sequence_.source = source;
    sequence_.width = options.image_width;
    sequence_.height = options.image_height;
    sequence_.fps = options.fps;
  }

  // One frame {"frame": n (from 1), "predictions": [...]} from line `line`.
  void Add(const json& frame, long long line) { sequence_.frames.push_back(Make(frame, line)); }

  // The same frame, returned instead of kept.
  KeypointFrame Make(const json& frame, long long line) {
    const std::string at = StrCat("line ", line);
    if (!frame.is_object())
      Fail(source_, at, "expected a frame {\"frame\", \"predictions\"} (one per line, as "
           "openpifpaf.video --json-output writes), got ", Describe(frame));
    const auto id = frame.find("frame");
    if (id == frame.end())
      Fail(source_, at + ": frame", "missing; every line needs its frame number");
    const auto number = AsInteger(*id);
    if (!number)
      Fail(source_, at + ": frame", "expected a frame number (an integer), got ", Describe(*id));
    if (*number < 1 || *number - 1 > INT_MAX)
      Fail(source_, at + ": frame", "frame ", *number, "; expected a frame number from 1 to ",
           INT_MAX + 1LL, " (OpenPifPaf counts the frames it reads from 1)");
    if (last_line_ > 0 && *number <= last_frame_)
      Fail(source_, at + ": frame", "frame ", *number,
           *number == last_frame_ ? StrCat(" repeats line ", last_line_)
                                  : StrCat(" comes after frame ", last_frame_, " (line ",
                                           last_line_, ")"),
           "; expected increasing frame numbers, one line per frame, as openpifpaf.video writes "
           "them");
    const auto predictions = frame.find("predictions");
    if (predictions == frame.end())
      Fail(source_, at + ": predictions", "missing; expected the frame's array of annotations");
    KeypointFrame out;
    out.index = static_cast<int>(*number - 1);
    ChooseAndMapPerson(OpenPifPafPeopleFromJson(*predictions, source_, at + ": predictions",
                                                options_),
                       source_, &follower_, options_, sequence_.width, sequence_.height, &out);
    last_frame_ = *number;
    last_line_ = line;
    return out;
  }

  const PersonChoiceSummary& people() const { return follower_.summary(); }

  KeypointSequence Finish(PersonChoiceSummary* summary) {
    if (summary) *summary = follower_.summary();
    return std::move(sequence_);
  }

 private:
  std::string source_;
  const KeypointReadOptions& options_;
  PersonFollower follower_;
  KeypointSequence sequence_;
  long long last_frame_ = 0, last_line_ = 0;
};

}  // namespace keypoints_internal

namespace {

using keypoints_internal::OpenPifPafLines;

// A video's lines read from `in`: blank lines skipped, a byte order mark
// and Windows line ends accepted. A first line that is not JSON by itself
// may be one frame's object written over several lines (pretty-printed):
// `whole` parses the whole input for it.
KeypointSequence OpenPifPafVideoFromLines(std::istream& in, const std::string& source,
                                          const KeypointReadOptions& options,
                                          PersonChoiceSummary* summary,
                                          const std::function<json()>& whole) {
  OpenPifPafLines lines(source, options);
  std::string line;
  long long number = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && StartsWithUtf8Bom(line)) line.erase(0, 3);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    json frame;
    try {
      frame = ParseJsonText(line, StrCat(source, ": line ", number));
    } catch (const InputError& e) {
      if (first) {
        std::optional<json> one;
        try {
          one = whole();
        } catch (const InputError&) {
        }
        if (one && one->is_object()) {
          lines.Add(*one, number);
          return lines.Finish(summary);
        }
      }
      ThrowInputError(e.what(), " (OpenPifPaf's video output is one {\"frame\", \"predictions\"} "
                      "object per line)");
    }
    lines.Add(frame, number);
    first = false;
  }
  if (in.bad()) ThrowInputError("cannot read ", source, ": read error");
  return lines.Finish(summary);
}

// Whether a parsed file is an OpenPifPaf image's array: annotations whose
// "keypoints" are numbers, without COCO results' "image_id".
bool IsOpenPifPafArray(const json& root) {
  if (!root.is_array() || root.empty() || !root.front().is_object()) return false;
  const json& first = root.front();
  const auto points = first.find("keypoints");
  return !first.contains("image_id") && points != first.end() && points->is_array() &&
         !points->empty() && points->front().is_number();
}

// Whether a parsed document is one frame of OpenPifPaf's video output.
bool IsOpenPifPafFrame(const json& root) {
  return root.is_object() && root.contains("frame") && root.contains("predictions");
}

// An OpenPifPaf document already parsed: an image's array of annotations
// (one frame, numbered by the number its file name names:
// "000123.jpg.predictions.json": 123) or one frame of a video's output.
KeypointSequence OpenPifPafFromJson(const json& root, const fs::path& path,
                                    const KeypointReadOptions& options,
                                    PersonChoiceSummary* summary) {
  const std::string source = path.string();
  if (root.is_object()) {
    OpenPifPafLines lines(source, options);
    lines.Add(root, 1);
    return lines.Finish(summary);
  }
  if (!root.is_array())
    Fail(source, "", "expected OpenPifPaf predictions: an image's array of annotations "
         "{\"keypoints\", \"bbox\", \"score\"} or a video's lines {\"frame\", \"predictions\"}; "
         "got ", Describe(root));
  return ReadNumberedFiles(path, SingleNumberedFile(path), "OpenPifPaf files", options, summary,
                           [&](const fs::path&) {
                             return OpenPifPafPeopleFromJson(root, source, "", options);
                           });
}

// The first character of `in` that is not white space (after a byte order
// mark), left in the stream; EOF when there is none.
int PeekPastSpace(std::istream& in) {
  if (in.peek() == 0xEF) {
    char bom[3];
    if (in.read(bom, 3) && !StartsWithUtf8Bom(std::string_view(bom, 3))) in.seekg(0);
    in.clear();
  }
  while (in.peek() == ' ' || in.peek() == '\t' || in.peek() == '\r' || in.peek() == '\n')
    in.get();
  return in.peek();
}

// Whether a regular file's first line that is not blank (after a byte order
// mark) is one of OpenPifPaf's video lines: an object with "frame" and
// "predictions" (read up to 4 MiB, scanned without building it,
// ScanJsonTopLevel; a longer line is not taken for one: pass --format
// openpifpaf).
bool IsOpenPifPafVideoFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;  // the reader says why
  std::ifstream in(path, std::ios::binary);
  if (!in || PeekPastSpace(in) != '{') return false;
  constexpr size_t kMaxLine = 4 << 20;
  std::string line;
  for (char c = 0; line.size() < kMaxLine && in.get(c) && c != '\n';) line.push_back(c);
  if (line.size() >= kMaxLine) return false;
  const JsonTopLevel top = ScanJsonTopLevel(line);
  return top.complete && top.object && top.keys.count("frame") && top.keys.count("predictions");
}

// An OpenPifPaf file: a video's lines (streamed) or an image's array.
KeypointSequence ReadOpenPifPafFile(const fs::path& path, const KeypointReadOptions& options,
                                    PersonChoiceSummary* summary) {
  const std::string source = path.string();
  std::ifstream in = OpenFileForReading(path);
  if (PeekPastSpace(in) == '{') {
    in.clear();
    in.seekg(0);
    return OpenPifPafVideoFromLines(in, source, options, summary,
                                    [&] { return ParseJsonFileWith(path, source, nullptr); });
  }
  in.close();
  return OpenPifPafFromJson(ParseJsonFileWith(path, source, nullptr), path, options, summary);
}

// A folder of image files ("<image>.predictions.json" naming a number).
KeypointSequence ReadOpenPifPafFolder(const fs::path& folder, const KeypointReadOptions& options,
                                      PersonChoiceSummary* summary) {
  const auto files = ListNumberedFiles(
      folder, ".json", IsOpenPifPafImageFile,
      "no OpenPifPaf files in this folder; expected images' predictions named "
      "<image>.predictions.json after numbered images (e.g. 000012.jpg.predictions.json)");
  return ReadNumberedFiles(folder, files, "OpenPifPaf files", options, summary,
                           [&](const fs::path& path) {
                             const std::string file = path.string();
                             const json root = ReadJsonFile(path);
                             if (!root.is_array())
                               Fail(file, "", "expected an OpenPifPaf image's array of "
                                    "annotations {\"keypoints\", \"bbox\", \"score\"}, got ",
                                    Describe(root));
                             return OpenPifPafPeopleFromJson(root, file, "", options);
                           });
}

// ---------------------------------------------------------------------------
// YOLO pose labels (Ultralytics' `save_txt`): a text file per image, a line
// per person: class, box centre and size, then K keypoints (x, y[,
// confidence]), then the box's confidence (`save_conf`) and a track id
// (tracking), every coordinate normalised by the image's width and height.

// The people of one YOLO label file.
std::vector<DetectedPerson> YoloPeopleFromText(const std::string& text, const std::string& source,
                                               const KeypointReadOptions& options) {
  struct Line {
    std::string at;
    std::vector<double> values;
    int per_point = 0;
    size_t extra = 0;
  };
  std::vector<Line> lines;
  // Labels are ASCII numbers: a NUL, another control byte or a byte of no
  // ASCII character is a binary file (and would cut or garble the message).
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c >= 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      Fail(source, "", "not a text file (byte ", i + 1, " is ", hex,
           "); expected YOLO pose labels, lines of numbers");
    }
  }
  {
    std::istringstream in(text);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      Line l{StrCat("line ", number), {}, 0, 0};
      std::istringstream words(line);
      std::string word;
      while (words >> word) {
        double value = 0;
        const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
        if (ec != std::errc() || end != word.data() + word.size() || !std::isfinite(value))
          Fail(source, l.at, "value ", l.values.size() + 1, " is \"", word,
               "\"; expected a finite number");
        l.values.push_back(value);
      }
      if (l.values.empty()) continue;  // a blank line
      // 17 keypoints as (x, y, confidence) or (x, y), then up to two more.
      const size_t n = l.values.size();
      l.per_point = n >= 56 && n <= 58 ? 3 : n >= 39 && n <= 41 ? 2 : 0;
      if (l.per_point == 0)
        Fail(source, l.at, "expected a COCO pose label: class, box (4), 17 keypoints as x y "
             "confidence (56 numbers) or x y (39), optionally the box's confidence and a track "
             "id; got ", n, " numbers");
      l.extra = n - (5 + 17 * static_cast<size_t>(l.per_point));
      lines.push_back(std::move(l));
    }
  }
  // One extra value is the box's confidence (save_conf) or the track id
  // (tracking without save_conf), the same for every line of a file: ids
  // when every such value is a whole number (trackers count from 1), else
  // confidences. Two extra values: the confidence, then the id.
  bool single_is_id = true;
  for (const Line& l : lines)
    if (l.extra == 1 && l.values.back() != std::floor(l.values.back())) single_is_id = false;
  std::vector<DetectedPerson> out;
  for (const Line& l : lines) {
    const std::vector<double>& v = l.values;
    std::optional<long long> track_id;
    if (l.extra == 2 || (l.extra == 1 && single_is_id)) {
      const double id = v.back();
      if (!(id >= 0 && id < 9e18 && id == std::floor(id)))
        Fail(source, l.at, "the track id (value ", v.size(), ") is ", id,
             "; expected a whole number >= 0");
      track_id = static_cast<long long>(id);
    }
    const int per_point = l.per_point;
    SourcePoints points(kCoco17.num_points);
    for (int p = 0; p < 17; ++p) {
      const double x = v[5 + per_point * p] * options.image_width;
      const double y = v[6 + per_point * p] * options.image_height;
      const double c = per_point == 3 ? v[7 + per_point * p] : 1.0;
      // Ultralytics writes a point it does not see at (0, 0).
      if ((v[5 + per_point * p] == 0 && v[6 + per_point * p] == 0) || c < options.min_confidence)
        continue;
      points[p] = Keypoint{Eigen::Vector2d(x, y), c};
    }
    const auto box = BoundingBoxSize(points);
    out.push_back({std::move(points), &kCoco17, l.at, box.first, box.second, track_id});
  }
  return out;
}

// YOLO's label files of a video are "<video name>_<frame>.txt" with its
// frames numbered from 1 (Ultralytics' counter); an image's are named after
// it. Video labels: every name one stem, "_" and a number without leading
// zeros. Their frame index is the number less 1, an image's the number.
bool AreYoloVideoLabels(const std::vector<NumberedFile>& files) {
  // Ultralytics saves what it annotated beside labels/ (save=True): an
  // image there named as a label says the labels are an image folder's
  // (img_7.jpg), whatever their names.
  if (!files.empty()) {
    const fs::path beside = files.front().path.parent_path().parent_path();
    std::error_code ec;
    for (const fs::directory_entry& entry : fs::directory_iterator(beside, ec)) {
      if (entry.path().stem() != files.front().stem) continue;
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      std::error_code type_ec;
      if (entry.is_regular_file(type_ec) &&
          (ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" ||
           ext == ".webp" || ext == ".tif" || ext == ".tiff"))
        return false;
    }
  }
  std::string common;
  for (const NumberedFile& file : files) {
    const size_t underscore = file.stem.rfind('_');
    if (underscore == std::string::npos || underscore + 1 >= file.stem.size()) return false;
    const std::string digits = file.stem.substr(underscore + 1);
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits[0] == '0')
      return false;
    const std::string stem = file.stem.substr(0, underscore);
    if (&file == &files.front()) common = stem;
    if (stem != common) return false;
  }
  return !files.empty();
}

// `text_of` gives a file's text (ReadTextFile, or text already read).
KeypointSequence ReadYoloFiles(
    const fs::path& source_path, std::vector<NumberedFile> files,
    const KeypointReadOptions& options, PersonChoiceSummary* summary,
    const std::function<std::string(const fs::path&)>& text_of = ReadTextFile) {
  const long long offset = AreYoloVideoLabels(files) ? -1 : 0;
  return ReadNumberedFiles(source_path, files, "YOLO labels", options, summary,
                           [&](const fs::path& path) {
                             return YoloPeopleFromText(text_of(path), path.string(), options);
                           },
                           offset);
}

// Whether a folder holds files with extension `ext` (and, with `accept`, a
// name it accepts) whose name has a number (a stray classes.json does not
// make a folder MMPose's).
bool FolderHasNumberedFiles(const fs::path& folder, const std::string& ext,
                            NameFilter accept = nullptr) {
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    std::error_code type_ec;
    if (entry.is_regular_file(type_ec) && entry.path().extension() == ext &&
        (!accept || accept(entry.path())) &&
        entry.path().stem().string().find_first_of("0123456789") != std::string::npos)
      return true;
  }
  return false;
}

// An array is MMPose's when its first element is a frame {"frame_id",
// "instances"} or an instance (with "keypoint_scores", or "keypoints" as
// [x, y] pairs); else COCO results.
bool IsMmposeArray(const json& root) {
  if (!root.is_array() || root.empty() || !root.front().is_object()) return false;
  const json& first = root.front();
  if (first.contains("image_id")) return false;
  const auto points = first.find("keypoints");
  return IsMmposeFrames(root) || first.contains("keypoint_scores") ||
         (points != first.end() && points->is_array() && !points->empty() &&
          points->front().is_array());
}

// Which format a parsed file is in (kAuto); kAuto when it cannot tell.
KeypointFormat DetectFormatOrNothing(const json& root) {
  if (IsMmposeArray(root)) return KeypointFormat::kMmpose;
  if (IsOpenPifPafArray(root)) return KeypointFormat::kOpenPifPaf;
  if (root.is_array()) return KeypointFormat::kCoco;
  if (root.is_object()) {
    // One frame of OpenPifPaf's video output (written over several lines).
    if (IsOpenPifPafFrame(root)) return KeypointFormat::kOpenPifPaf;
    if (root.contains("instance_info")) return KeypointFormat::kMmpose;  // its demo scripts
    if (root.contains("annotations") || root.contains("images")) return KeypointFormat::kCoco;
    if (root.contains("frames") || root.contains("image_size")) return KeypointFormat::kMonocap;
    if (root.contains("people")) return KeypointFormat::kOpenPose;
  }
  return KeypointFormat::kAuto;
}

KeypointFormat DetectFormat(const json& root, const std::string& source) {
  if (const KeypointFormat format = DetectFormatOrNothing(root); format != KeypointFormat::kAuto)
    return format;
  Fail(source, "",
       "cannot tell the keypoint format: expected a monocap object with \"image_size\" and "
       "\"frames\", a COCO object with \"annotations\" or array of results, an OpenPose "
       "object with \"people\", MMPose's predictions (an array of frames {\"frame_id\", "
       "\"instances\"} or of instances {\"keypoints\", \"keypoint_scores\"}, or a demo "
       "script's {\"meta_info\", \"instance_info\"}), or OpenPifPaf's (an image's array of "
       "annotations {\"keypoints\", \"bbox\", \"score\"}, or a video's lines {\"frame\", "
       "\"predictions\"}); got ",
       Describe(root));
}

// One element of a monocap keypoint file's "frames" (position i), checked
// against the width x height image.
KeypointFrame KeypointFrameFromJson(const json& f, size_t i, const std::string& source,
                                    const KeypointReadOptions& options, int width, int height,
                                    const std::string& at = "") {
  const std::string place = at.empty() ? StrCat("frames[", i, "]") : at;
  if (!f.is_object())
    Fail(source, place, "expected a frame object {\"index\": n, \"joints\": {...}}, got ",
         Describe(f));
  KeypointFrame frame;
  frame.index = static_cast<int>(i);
  if (const auto index = f.find("index"); index != f.end()) {
    const auto value = AsInteger(*index);
    if (!value || *value < 0 || *value > INT_MAX)
      Fail(source, place + ".index", "expected a non-negative integer frame number, got ",
           Describe(*index));
    frame.index = static_cast<int>(*value);
  }
  const auto joints = f.find("joints");
  if (joints == f.end())
    Fail(source, place + ".joints",
         "missing; expected an object mapping joint names to [x, y] or [x, y, confidence]");
  if (!joints->is_object())
    Fail(source, place + ".joints",
         "expected an object mapping joint names to [x, y] or [x, y, confidence], got ",
         Describe(*joints));
  for (const auto& [name, value] : joints->items()) {
    const std::string joint_place = place + ".joints." + name;
    const int joint = JointFromName(name);
    if (joint < 0)
      Fail(source, joint_place, "unknown joint name \"", name, "\"; valid names: ",
           ValidJointNames());
    if (value.is_null()) continue;
    const bool shape_ok = value.is_array() && (value.size() == 2 || value.size() == 3) &&
                          std::all_of(value.begin(), value.end(), IsFiniteNumber);
    if (!shape_ok)
      Fail(source, joint_place,
           "expected [x, y] or [x, y, confidence] of finite numbers, got ", Describe(value));
    Keypoint point{Eigen::Vector2d(value[0].get<double>(), value[1].get<double>()),
                   value.size() == 3 ? value[2].get<double>() : 1.0};
    if (point.confidence < options.min_confidence) continue;
    CheckInsideImage(point, width, height, options.outside_tolerance_px,
                     source, joint_place, frame.index, name);
    frame.joints[joint] = point;
  }
  return frame;
}

// Frames converted while the file is parsed, each dropped from the document
// once converted, so that a long sequence is never held as a JSON tree.
// Conversion needs the image size: it starts only when "image_size" comes
// before "frames" (as KeypointsToJson writes it) and is valid; otherwise the
// frames stay in the document and are converted afterwards as before. A
// repeated top-level "frames" or "image_size" (the last one counts) makes
// the result unusable (`usable()` false): the caller parses again without
// a sink.
class StreamedFrames : public FrameSink {
 public:
  StreamedFrames(const std::string& source, const KeypointReadOptions& options)
      : source_(source), options_(options) {}

  void TopLevelKey(const std::string& key) override {
    if (key == "frames" && seen_frames_++ > 0) repeated_ = true;
    if (key == "image_size" && seen_image_size_++ > 0) repeated_ = true;
  }

  void FrameParsed(const json& root, json& frames_json, size_t position) override {
    if (state_ == State::kUndecided) state_ = Decide(root);
    if (state_ != State::kStreaming || repeated_) return;
    json element = std::move(frames_json.back());
    frames_json.get_ref<json::array_t&>().pop_back();
    if (error) return;  // the first error is the one reported
    try {
      frames.push_back(
          KeypointFrameFromJson(element, position, source_, options_, width_, height_));
      places.push_back(StrCat("frames[", position, "].index"));
    } catch (...) {  // reported after the parse, as if converted then
      error = std::current_exception();
    }
  }

  // Whether the frames were taken out of the document.
  bool streaming() const { return state_ == State::kStreaming; }
  bool usable() const { return !repeated_; }

  std::vector<KeypointFrame> frames;
  std::vector<std::string> places;
  std::exception_ptr error;

 private:
  enum class State { kUndecided, kStreaming, kKeeping };

  State Decide(const json& root) {
    if (!root.is_object()) return State::kKeeping;
    const auto image_size = root.find("image_size");
    if (image_size == root.end()) return State::kKeeping;
    try {
      ParseImageSize(*image_size, source_, "image_size", &width_, &height_);
    } catch (const InputError&) {
      return State::kKeeping;  // reported by KeypointsFromJson
    }
    return State::kStreaming;
  }

  const std::string& source_;
  const KeypointReadOptions& options_;
  State state_ = State::kUndecided;
  int seen_frames_ = 0, seen_image_size_ = 0;
  bool repeated_ = false;
  int width_ = 0, height_ = 0;
};

// Line and column (1-based) of byte `byte` (1-based), counting the bytes of
// `prefix` before it.
std::pair<size_t, size_t> JsonLineAndColumn(std::string_view prefix, size_t byte) {
  size_t line = 1, column = 1;
  for (size_t i = 0; i + 1 < byte && i < prefix.size(); ++i) {
    if (prefix[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

// Whether the byte at `index` of `data` cannot be in a JSON text: a control
// character other than tab, line feed and carriage return (nlohmann takes a
// NUL for the end of the input), DEL, or a byte that does not start a valid
// UTF-8 sequence (JSON text is UTF-8, RFC 8259). Bytes missing from `data`
// past its end are taken as absent (a sequence cut short is not valid).
bool IsNonJsonTextByte(std::string_view data, size_t index) {
  if (index >= data.size()) return false;
  const auto at = [&](size_t i) {
    return i < data.size() ? static_cast<unsigned char>(data[i]) : 0u;
  };
  const unsigned b = at(index);
  if (b == '\t' || b == '\n' || b == '\r') return false;
  if (b < 0x20 || b == 0x7f) return true;
  if (b < 0x80) return false;
  // The continuation bytes a lead byte needs, and the range of the first.
  size_t count = 0;
  unsigned low = 0x80, high = 0xbf;
  if (b >= 0xc2 && b <= 0xdf) count = 1;
  else if (b == 0xe0) count = 2, low = 0xa0;
  else if (b >= 0xe1 && b <= 0xec) count = 2;
  else if (b == 0xed) count = 2, high = 0x9f;
  else if (b >= 0xee && b <= 0xef) count = 2;
  else if (b == 0xf0) count = 3, low = 0x90;
  else if (b >= 0xf1 && b <= 0xf3) count = 3;
  else if (b == 0xf4) count = 3, high = 0x8f;
  else return true;  // a continuation byte or a byte UTF-8 never uses
  for (size_t k = 1; k <= count; ++k) {
    const unsigned c = at(index + k);
    if (index + k >= data.size() || c < (k == 1 ? low : 0x80u) || c > (k == 1 ? high : 0xbfu))
      return true;
  }
  return false;
}

// "<source>: not a JSON text file (byte N is 0xHH; line L, column C, near P)".
[[noreturn]] void ThrowNotJsonText(std::string_view data, size_t byte, const std::string& path,
                                   const std::string& source) {
  const auto [line, column] = JsonLineAndColumn(data, byte);
  static constexpr char kHex[] = "0123456789abcdef";
  const unsigned b = static_cast<unsigned char>(data[byte - 1]);
  const std::string hex = {'0', 'x', kHex[b >> 4], kHex[b & 15]};
  ThrowInputError(source, ": not a JSON text file (byte ", byte, " is ", hex, "; line ", line,
                  ", column ", column, ", near ", path, "); expected UTF-8 JSON text");
}

// After a successful parse: nlohmann ends the input at a NUL byte, so a
// document followed by a NUL (and whatever comes after it) parses. `nul`
// is the NUL's index in the input, or npos.
void CheckNoNulAfterJson(std::string_view data, size_t nul, const std::string& source) {
  if (nul == std::string_view::npos) return;
  ThrowNotJsonText(data, nul + 1, "the end of the document", source);
}

// The InputError of a failed parse; `prefix` holds the bytes before the
// error (for its line and column), the byte of the error and, when the file
// has them, up to 3 bytes after it (to tell a UTF-8 character from binary).
[[noreturn]] void ThrowJsonError(const PathTrackingSax& sax, std::string_view prefix,
                                 const std::string& source) {
  if (sax.too_deep())
    ThrowInputError(source, ": ", sax.error_path(), ": expected JSON nested at most ",
                    kMaxJsonDepth, " levels deep, got deeper");
  const size_t byte = sax.error_position();
  // A binary file (a NUL, other control bytes, bytes that are not UTF-8),
  // whatever nlohmann made of the byte ("unexpected end of input" for a NUL).
  if (byte >= 1 && IsNonJsonTextByte(prefix, byte - 1))
    ThrowNotJsonText(prefix, byte, sax.error_path(), source);
  const auto [line, column] = JsonLineAndColumn(prefix, byte);
  if (sax.error_id() == 406)  // number overflow: not a finite double
    Fail(source, sax.error_path(), "expected a finite number, got a number too large for a "
         "double (byte ", byte, ", line ", line, ", column ", column, "): ", sax.error_text());
  ThrowInputError(source, ": malformed JSON at byte ", byte, " (line ", line, ", column ", column,
                  "), near ", sax.error_path(), ": ", sax.error_text());
}

// ParseJsonText, handing the frames of a monocap keypoint file to `sink` (may be null).
json ParseJsonTextWith(const std::string& text, const std::string& source, FrameSink* sink) {
  json root;
  PathTrackingSax sax(root, sink);
  const bool ok = json::sax_parse(text, &sax);
  if (ok && !sax.failed()) {
    // A NUL inside a string is a parse error: any NUL left ended the input.
    CheckNoNulAfterJson(text, text.find('\0'), source);
    return root;
  }
  ThrowJsonError(sax, text, source);
}

// The same, reading the file as it is parsed, so that a long keypoint file
// is never held whole as text (peak memory of monocap lift).
json ParseJsonFileWith(const fs::path& path, const std::string& source, FrameSink* sink) {
  json root;
  PathTrackingSax sax(root, sink);
  bool ok = false;
  std::streamoff consumed = -1;  // bytes the parser took (after a success)
  bool ended_at_nul = false;
  {
    std::ifstream in = OpenFileForReading(path);
    ok = json::sax_parse(in, &sax);
    if (in.bad()) ThrowInputError("cannot read ", path.string(), ": read error");
    if (ok && !sax.failed()) {
      // The parse ends at the end of the file or at a NUL byte (nlohmann's
      // end of input): the last byte it took tells which.
      in.clear();
      consumed = static_cast<std::streamoff>(in.tellg());
      char last = 0;
      ended_at_nul = consumed > 0 && in.seekg(consumed - 1) && in.get(last) && last == '\0';
    }
  }
  if (ok && !sax.failed()) {
    if (ended_at_nul) {
      // Only then is the file read again, up to the NUL, for its line and column.
      std::string taken(static_cast<size_t>(consumed), '\0');
      std::ifstream again = OpenFileForReading(path);
      again.read(taken.data(), consumed);
      CheckNoNulAfterJson(taken, static_cast<size_t>(consumed - 1), source);
    }
    return root;
  }
  if (sax.too_deep()) ThrowJsonError(sax, {}, source);
  // Only a malformed file is read again, up to the error (and 3 bytes past
  // it, for a UTF-8 character), for its line.
  std::string prefix(sax.error_position() + 3, '\0');
  std::ifstream again = OpenFileForReading(path);
  again.read(prefix.data(), static_cast<std::streamsize>(prefix.size()));
  prefix.resize(static_cast<size_t>(std::max<std::streamsize>(again.gcount(), 0)));
  ThrowJsonError(sax, prefix, source);
}

}  // namespace

// ---------------------------------------------------------------------------
// Public API.

KeypointFormat KeypointFormatFromName(const std::string& name) {
  if (name == "auto") return KeypointFormat::kAuto;
  if (name == "monocap") return KeypointFormat::kMonocap;
  if (name == "openpose") return KeypointFormat::kOpenPose;
  if (name == "coco") return KeypointFormat::kCoco;
  if (name == "mmpose") return KeypointFormat::kMmpose;
  if (name == "yolo") return KeypointFormat::kYolo;
  if (name == "openpifpaf") return KeypointFormat::kOpenPifPaf;
  ThrowInputError("unknown keypoint format \"", name,
                  "\"; expected one of: auto, monocap, openpose, coco, mmpose, yolo, openpifpaf");
}

std::string KeypointFormatName(KeypointFormat format) {
  switch (format) {
    case KeypointFormat::kAuto: return "auto";
    case KeypointFormat::kMonocap: return "monocap";
    case KeypointFormat::kOpenPose: return "openpose";
    case KeypointFormat::kCoco: return "coco";
    case KeypointFormat::kMmpose: return "mmpose";
    case KeypointFormat::kYolo: return "yolo";
    case KeypointFormat::kOpenPifPaf: return "openpifpaf";
  }
  return "unknown";
}

std::string KeypointReadOptions::Check() const {
  if (!(std::isfinite(min_confidence) && min_confidence >= 0))
    return StrCat("min_confidence must be a finite number >= 0, got ", min_confidence);
  if (image_width < 0 || image_height < 0 || (image_width == 0) != (image_height == 0))
    return StrCat("image size must be two positive integers (or both 0 when unknown), got ",
                  image_width, "x", image_height);
  // (A rate of 1e300 wrote "Frame Time: 1e-300" in the BVH; a tolerance of
  // 1e308 let points of 1e308 through, which lifted to non-finite joints.)
  if (!(std::isfinite(fps) && fps > 0 && fps <= kMaxKeypointFps))
    return StrCat("fps must be a positive number up to ", kMaxKeypointFps, ", got ", fps);
  if (!(std::isfinite(outside_tolerance_px) && outside_tolerance_px >= 0 &&
        outside_tolerance_px <= kMaxOutsideTolerancePx))
    return StrCat("outside_tolerance_px must be a number from 0 to ", kMaxOutsideTolerancePx,
                  " pixels, got ", outside_tolerance_px);
  if (const std::string e = people.Check(); !e.empty()) return "people: " + e;
  return {};
}

json ParseJsonText(const std::string& text, const std::string& source) {
  return ParseJsonTextWith(text, source, nullptr);
}

json ReadJsonFile(const fs::path& path) { return ParseJsonText(ReadTextFile(path), path.string()); }

namespace {

// KeypointsFromJson; `streamed` (may be null) holds the frames converted
// while parsing, taken out of `root`.
KeypointSequence KeypointsFromJsonImpl(const json& root, const std::string& source,
                                       const KeypointReadOptions& options,
                                       StreamedFrames* streamed) {
  if (!root.is_object())
    Fail(source, "",
         "expected a JSON object {\"image_size\": [W, H], \"fps\": F, \"frames\": [...]}, got ",
         Describe(root));
  KeypointSequence sequence;
  sequence.source = source;
  const auto image_size = root.find("image_size");
  if (image_size == root.end())
    Fail(source, "image_size", "missing; expected [width, height] in pixels");
  ParseImageSize(*image_size, source, "image_size", &sequence.width, &sequence.height);
  sequence.fps = options.fps;
  if (const auto fps = root.find("fps"); fps != root.end() && !fps->is_null()) {
    if (!IsFiniteNumber(*fps) || fps->get<double>() <= 0 || fps->get<double>() > kMaxKeypointFps)
      Fail(source, "fps", "expected a positive number of frames per second (up to ",
           kMaxKeypointFps, "), got ", Describe(*fps));
    sequence.fps = fps->get<double>();
  }
  const auto frames = root.find("frames");
  if (frames == root.end()) Fail(source, "frames", "missing; expected an array of frames");
  if (!frames->is_array())
    Fail(source, "frames", "expected an array of frames, got ", Describe(*frames));

  std::vector<std::string> places;
  if (streamed != nullptr) {
    // The frames were converted while the file was parsed (ReadKeypoints);
    // the first error among them comes now, after the checks above, as it
    // would have had they been converted here.
    if (streamed->error) std::rethrow_exception(streamed->error);
    sequence.frames = std::move(streamed->frames);
    places = std::move(streamed->places);
  }
  for (size_t i = 0; i < frames->size(); ++i) {
    sequence.frames.push_back(KeypointFrameFromJson((*frames)[i], i, source, options,
                                                    sequence.width, sequence.height));
    places.push_back(StrCat("frames[", i, "].index"));
  }
  SortFrames(&sequence.frames, &places, source);
  return sequence;
}

}  // namespace

KeypointSequence KeypointsFromJson(const json& root, const std::string& source,
                                   const KeypointReadOptions& options) {
  return KeypointsFromJsonImpl(root, source, options, nullptr);
}

KeypointSequence CocoKeypointsFromJson(const json& root, const std::string& source,
                                       const KeypointReadOptions& options,
                                       PersonChoiceSummary* summary) {
  if (root.is_array()) return CocoResultsFromJson(root, source, options, summary);
  if (root.is_object()) return CocoDatasetFromJson(root, source, options, summary);
  Fail(source, "",
       "expected COCO keypoints: an object with \"images\" and \"annotations\", or an array "
       "of results {\"image_id\", \"keypoints\", \"score\"}; got ",
       Describe(root));
}

Keypoints2D OpenPoseFrameFromJson(const json& root, const std::string& source, int index,
                                  int width, int height, const KeypointReadOptions& options) {
  PersonFollower follower(options.people);
  KeypointFrame frame;
  frame.index = index;
  ChooseAndMapPerson(OpenPosePeopleFromJson(root, source, options), source, &follower, options,
                     width, height, &frame);
  return frame.joints;
}

KeypointSequence ReadKeypoints(const fs::path& path, const KeypointReadOptions& options,
                               KeypointFormat* format_read, PersonChoiceSummary* people) {
  if (const std::string e = options.Check(); !e.empty())
    ThrowInputError("keypoint options: ", e);
  if (people) {
    *people = PersonChoiceSummary{};
    people->rule = options.people.rule;
  }
  const std::string source = path.string();
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) Fail(source, "", ec.message());
  if (!fs::exists(status)) Fail(source, "", "no such file or folder");
  if (fs::is_directory(status)) {
    if (options.format != KeypointFormat::kAuto && options.format != KeypointFormat::kOpenPose &&
        options.format != KeypointFormat::kMmpose && options.format != KeypointFormat::kYolo &&
        options.format != KeypointFormat::kOpenPifPaf)
      Fail(source, "", "is a folder; only OpenPose, MMPose, OpenPifPaf and YOLO output are read "
           "from a folder, not format \"", KeypointFormatName(options.format), "\"");
    // Auto: OpenPose's files when there are any, else OpenPifPaf's
    // (<image>.predictions.json), else MMPose's (.json), else YOLO's labels
    // (.txt).
    KeypointFormat format = options.format;
    if (format == KeypointFormat::kAuto)
      format = FolderHasOpenPoseFiles(path)       ? KeypointFormat::kOpenPose
               : FolderHasNumberedFiles(path, ".json", IsOpenPifPafImageFile)
                   ? KeypointFormat::kOpenPifPaf
               : FolderHasNumberedFiles(path, ".json") ? KeypointFormat::kMmpose
               : FolderHasNumberedFiles(path, ".txt")  ? KeypointFormat::kYolo
                                                  : KeypointFormat::kAuto;
    if (format == KeypointFormat::kAuto)  // none of them: the message of every format
      ListNumberedFiles(path, ".json");
    if (format_read) *format_read = format;
    if (format == KeypointFormat::kOpenPifPaf) return ReadOpenPifPafFolder(path, options, people);
    if (format == KeypointFormat::kMmpose) return ReadMmposeFolder(path, options, people);
    if (format == KeypointFormat::kYolo)
      return ReadYoloFiles(path, ListNumberedFiles(path, ".txt"),
                           options, people);
    return ReadOpenPoseFolder(path, options, people);
  }
  if (options.format == KeypointFormat::kYolo ||
      (options.format == KeypointFormat::kAuto && path.extension() == ".txt")) {
    // One label file: one frame, numbered by its name (0 without a number).
    if (format_read) *format_read = KeypointFormat::kYolo;
    return ReadYoloFiles(path, SingleNumberedFile(path), options, people);
  }
  // OpenPifPaf's video lines: told by the first line, which no other
  // format's file is alone; read line by line.
  if (options.format == KeypointFormat::kOpenPifPaf ||
      (options.format == KeypointFormat::kAuto && IsOpenPifPafVideoFile(path))) {
    if (format_read) *format_read = KeypointFormat::kOpenPifPaf;
    return ReadOpenPifPafFile(path, options, people);
  }
  // Our own format's frames are converted while the file is parsed
  // (StreamedFrames); any other format, or a file the conversion cannot
  // follow, is parsed whole.
  json root;
  std::optional<StreamedFrames> streamed;
  // The file is parsed as it is read (ParseJsonFileWith), never held whole.
  if (options.format == KeypointFormat::kAuto || options.format == KeypointFormat::kMonocap) {
    streamed.emplace(source, options);
    root = ParseJsonFileWith(path, source, &*streamed);
    const bool ours = options.format == KeypointFormat::kMonocap ||
                      DetectFormatOrNothing(root) == KeypointFormat::kMonocap;
    if (streamed->streaming() && (!streamed->usable() || !ours)) {
      streamed.reset();
      root = json();
      root = ParseJsonFileWith(path, source, nullptr);
    } else if (!streamed->streaming()) {
      streamed.reset();
    }
  } else {
    root = ParseJsonFileWith(path, source, nullptr);
  }
  KeypointFormat format =
      options.format == KeypointFormat::kAuto ? DetectFormat(root, source) : options.format;
  // An image without anyone: "[]" is COCO's empty results, or OpenPifPaf's
  // image file by its name.
  if (options.format == KeypointFormat::kAuto && root.is_array() && root.empty() &&
      IsOpenPifPafImageFile(path))
    format = KeypointFormat::kOpenPifPaf;
  if (format_read) *format_read = format == KeypointFormat::kAuto ? KeypointFormat::kMonocap : format;
  switch (format) {
    case KeypointFormat::kCoco:
      return CocoKeypointsFromJson(root, source, options, people);
    case KeypointFormat::kMmpose:
      return MmposeKeypointsFromJson(root, path, options, people);
    case KeypointFormat::kOpenPose: {
      // One OpenPose file: one frame, numbered from its name when it has one.
      const auto number = OpenPoseFrameNumber(path.filename().string());
      return ReadNumberedFiles(path, {{number && *number <= INT_MAX ? *number : 0, path, ""}},
                               "OpenPose files", options, people, [&](const fs::path&) {
                                 return OpenPosePeopleFromJson(root, source, options);
                               });
    }
    case KeypointFormat::kOpenPifPaf:  // an image's array, or one frame over several lines
      return OpenPifPafFromJson(root, path, options, people);
    case KeypointFormat::kYolo:  // read above
    case KeypointFormat::kMonocap:
    case KeypointFormat::kAuto:
      break;
  }
  return KeypointsFromJsonImpl(root, source, options, streamed ? &*streamed : nullptr);
}

KeypointSequence MmposeKeypointsFromJson(const json& root, const fs::path& path,
                                         const KeypointReadOptions& options,
                                         PersonChoiceSummary* people) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("keypoint options: ", e);
  const std::string source = path.string();
  if (root.is_object() && root.contains("instance_info"))
    return MmposeDemoFromJson(root, path, options, people);
  if (!root.is_array())
    Fail(source, "", "expected MMPose predictions: an array of frames {\"frame_id\", "
         "\"instances\"} (a video's) or of instances {\"keypoints\", \"keypoint_scores\"} "
         "(an image's), or a demo script's {\"meta_info\", \"instance_info\"}; got ",
         Describe(root));
  if (IsMmposeFrames(root)) return MmposeVideoFromJson(root, source, options, people);
  return MmposeImageFromJson(root, path, options, people);
}

KeypointSequence OpenPifPafKeypointsFromText(const std::string& text, const fs::path& path,
                                             const KeypointReadOptions& options,
                                             PersonChoiceSummary* people) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("keypoint options: ", e);
  const std::string source = path.string();
  std::istringstream in(text);
  if (PeekPastSpace(in) == '{') {
    in.clear();
    in.seekg(0);
    return OpenPifPafVideoFromLines(in, source, options, people,
                                    [&] { return ParseJsonText(text, source); });
  }
  return OpenPifPafFromJson(ParseJsonText(text, source), path, options, people);
}

KeypointSequence YoloKeypointsFromText(const std::string& text, const fs::path& path,
                                       const KeypointReadOptions& options,
                                       PersonChoiceSummary* people) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("keypoint options: ", e);
  return ReadYoloFiles(path, SingleNumberedFile(path), options, people,
                       [&](const fs::path&) { return text; });
}

json KeypointsToJson(const KeypointSequence& sequence) {
  json frames = json::array();
  for (const KeypointFrame& frame : sequence.frames) {
    json joints = json::object();
    for (int j = 0; j < kNumJoints; ++j) {
      const auto& point = frame.joints[j];
      if (!point) continue;
      MONOCAP_CHECK(point->px.allFinite() && std::isfinite(point->confidence),
                    "frame ", frame.index, " joint ", JointName(j), " is not finite");
      joints[std::string(JointName(j))] = {point->px.x(), point->px.y(), point->confidence};
    }
    frames.push_back({{"index", frame.index}, {"joints", std::move(joints)}});
  }
  return {{"image_size", {sequence.width, sequence.height}},
          {"fps", sequence.fps},
          {"frames", std::move(frames)}};
}

void WriteKeypointsJson(const fs::path& path, const KeypointSequence& sequence) {
  MONOCAP_CHECK(sequence.width > 0 && sequence.height > 0, "image size ", sequence.width, "x",
                sequence.height);
  const json root = KeypointsToJson(sequence);
  // One frame per line: readable, and diffs line up with frames.
  std::string text = "{\n";
  for (const auto& [key, value] : root.items()) {
    if (key == "frames") continue;
    text += "  \"" + key + "\": " + value.dump() + ",\n";
  }
  text += "  \"frames\": [";
  const json& frames = root["frames"];
  for (size_t i = 0; i < frames.size(); ++i) {
    text += i == 0 ? "\n    " : ",\n    ";
    text += frames[i].dump();
  }
  text += frames.empty() ? "]\n}\n" : "\n  ]\n}\n";
  WriteFileAtomically(path, text);
}

// ---------------------------------------------------------------------------
// KeypointLineReader

struct KeypointLineReader::Impl {
  Impl(std::istream& in, std::string source, const KeypointReadOptions& options)
      : in(in), source(std::move(source)), options(options) {}
  std::istream& in;
  std::string source;
  KeypointReadOptions options;
  KeypointFormat format = KeypointFormat::kAuto;
  std::optional<keypoints_internal::OpenPifPafLines> pifpaf;
  long long line = 0;
  long long last_index = -1, last_index_line = 0;
  int frames = 0;
};

KeypointLineReader::KeypointLineReader(std::istream& in, std::string source,
                                       const KeypointReadOptions& options)
    : impl_(std::make_unique<Impl>(in, std::move(source), options)) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("keypoint options: ", e);
  const KeypointFormat f = options.format;
  if (f != KeypointFormat::kAuto && f != KeypointFormat::kMonocap &&
      f != KeypointFormat::kOpenPifPaf)
    ThrowInputError(impl_->source, ": a stream of lines is read as monocap's frames (one "
                    "{\"index\", \"joints\"} per line) or OpenPifPaf's video output (one "
                    "{\"frame\", \"predictions\"} per line); --format ", KeypointFormatName(f),
                    " has no line form");
  RequireImageSizeFor("keypoint lines", options, impl_->source);
  impl_->format = f;
}

KeypointLineReader::~KeypointLineReader() = default;

KeypointFormat KeypointLineReader::format() const { return impl_->format; }
int KeypointLineReader::width() const { return impl_->options.image_width; }
int KeypointLineReader::height() const { return impl_->options.image_height; }
double KeypointLineReader::fps() const { return impl_->options.fps; }
const std::string& KeypointLineReader::source() const { return impl_->source; }
int KeypointLineReader::frames_read() const { return impl_->frames; }

PersonChoiceSummary KeypointLineReader::people() const {
  return impl_->pifpaf ? impl_->pifpaf->people() : PersonChoiceSummary{};
}

std::optional<KeypointFrame> KeypointLineReader::Next() {
  Impl& m = *impl_;
  std::string text;
  while (std::getline(m.in, text)) {
    ++m.line;
    if (m.line == 1 && StartsWithUtf8Bom(text)) text.erase(0, 3);
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos) continue;
    const std::string at = StrCat("line ", m.line);
    json frame;
    try {
      frame = ParseJsonText(text, StrCat(m.source, ": ", at));
    } catch (const InputError& e) {
      ThrowInputError(e.what(), " (a stream holds one frame's JSON object per line)");
    }
    if (m.format == KeypointFormat::kAuto) {
      if (frame.is_object() && (frame.contains("predictions") || frame.contains("frame")))
        m.format = KeypointFormat::kOpenPifPaf;
      else if (frame.is_object() && frame.contains("joints"))
        m.format = KeypointFormat::kMonocap;
      else
        Fail(m.source, at, "expected a frame: monocap's {\"index\": n, \"joints\": {...}} or "
             "OpenPifPaf's {\"frame\": n, \"predictions\": [...]}, got ", Describe(frame));
    }
    ++m.frames;
    if (m.format == KeypointFormat::kOpenPifPaf) {
      if (!m.pifpaf) m.pifpaf.emplace(m.source, m.options);
      return m.pifpaf->Make(frame, m.line);
    }
    // monocap's frame; its index optional (the one after the last, from 0).
    KeypointFrame out = KeypointFrameFromJson(frame, static_cast<size_t>(m.last_index + 1),
                                              m.source, m.options, m.options.image_width,
                                              m.options.image_height, at);
    if (out.index <= m.last_index)
      Fail(m.source, at + ".index", "frame ", out.index,
           out.index == m.last_index ? StrCat(" repeats line ", m.last_index_line)
                                     : StrCat(" comes after frame ", m.last_index, " (line ",
                                              m.last_index_line, ")"),
           "; expected increasing frame indices, one line per frame");
    m.last_index = out.index;
    m.last_index_line = m.line;
    return out;
  }
  if (m.in.bad()) ThrowInputError(m.source, ": read error after line ", m.line);
  return std::nullopt;
}

// Table 2: the chest lies L1 / (L1 + L2) = 20/54 of the way from the pelvis
// to the neck base.
double ChestFraction() {
  const auto& l = DefaultRelativeLengths();
  return l[kLowerTorso] / (l[kLowerTorso] + l[kUpperTorso]);
}

double ChestFraction(const Skeleton& skeleton) {
  return skeleton.Length(kLowerTorso) /
         (skeleton.Length(kLowerTorso) + skeleton.Length(kUpperTorso));
}

void MoveDerivedChest(KeypointFrame* frame, double fraction) {
  auto& j = frame->joints;
  if (!j[kPelvis] || !j[kNeckBase] || !j[kChest]) return;
  const Eigen::Vector2d p = j[kPelvis]->px, n = j[kNeckBase]->px;
  j[kChest]->px = (1 - fraction) * p + fraction * n;
}

}  // namespace monocap
