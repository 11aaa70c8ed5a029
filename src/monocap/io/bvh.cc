#include "monocap/io/bvh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string_view>
#include <system_error>
#include <utility>

#include <Eigen/Geometry>

#include "monocap/io/atomic_file.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// One CMU "unit" (the ASF files' `:units length 0.45`, lengths in inches
// divided by 0.45): 0.0254 / 0.45 m.
constexpr double kCmuMetresPerUnit = 0.056444;

// ---------------------------------------------------------------------------
// Text handling.

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Case-insensitive ASCII comparison.
bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'a' && x <= 'z') x = static_cast<char>(x - 'a' + 'A');
    if (y >= 'a' && y <= 'z') y = static_cast<char>(y - 'a' + 'A');
    if (x != y) return false;
  }
  return true;
}

// Printable form of a token for messages (clipped, control bytes escaped).
std::string Quote(std::string_view token) {
  std::string out = "'";
  const size_t n = std::min<size_t>(token.size(), 40);
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c < 0x20 || c >= 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (token.size() > n) out += "...";
  out += "'";
  return out;
}

std::vector<std::string_view> SplitTokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

// Lines split at "\n", "\r\n" or a lone "\r"; a leading UTF-8 byte order
// mark is dropped.
std::vector<std::string_view> SplitLines(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<std::string_view> lines;
  size_t start = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n' || text[i] == '\r') {
      lines.push_back(text.substr(start, i - start));
      if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      start = i + 1;
    }
  }
  if (start < text.size()) lines.push_back(text.substr(start));
  return lines;
}

// Parses a whole token as a number (C locale; one leading '+' allowed).
enum class NumberStatus { kOk, kNotANumber, kNonFinite };
NumberStatus ParseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty() || token.front() == '+' ||
      (token.front() == '-' && token.size() > 1 && token[1] == '+')) {
    return NumberStatus::kNotANumber;
  }
  const char* end = token.data() + token.size();
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(token.data(), end, v);
  if (ptr != end) return NumberStatus::kNotANumber;
  if (ec == std::errc::result_out_of_range) return NumberStatus::kNonFinite;
  if (ec != std::errc()) return NumberStatus::kNotANumber;
  if (!std::isfinite(v)) return NumberStatus::kNonFinite;
  *value = v;
  return NumberStatus::kOk;
}

bool ParseInt(std::string_view token, long long* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  return ec == std::errc() && ptr == end;
}

bool ParseChannel(std::string_view token, BvhChannel* channel) {
  static constexpr std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition}, {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [name, value] : kNames) {
    if (EqualsNoCase(token, name)) {
      *channel = value;
      return true;
    }
  }
  return false;
}

std::string_view ChannelName(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::kXposition:
      return "Xposition";
    case BvhChannel::kYposition:
      return "Yposition";
    case BvhChannel::kZposition:
      return "Zposition";
    case BvhChannel::kXrotation:
      return "Xrotation";
    case BvhChannel::kYrotation:
      return "Yrotation";
    case BvhChannel::kZrotation:
      return "Zrotation";
  }
  return "?";
}

// Shortest text that reads back to the same double.
void AppendNumber(std::string* out, double value) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  MONOCAP_CHECK(ec == std::errc());
  out->append(buf, ptr);
}

// ---------------------------------------------------------------------------
// The reader: a token cursor over the lines, which knows each token's line so
// that line-bound items (CHANNELS, names, frame lines) can be checked.

class BvhReader {
 public:
  BvhReader(std::string_view text, std::string source)
      : lines_(SplitLines(text)), source_(std::move(source)) {}

  BvhMotion Read() {
    BvhMotion motion;
    motion.source = source_;
    ReadHierarchy(&motion);
    ReadMotion(&motion);
    return motion;
  }

 private:
  struct Token {
    std::string_view text;
    int line = 0;  // 1-based
  };

  [[noreturn]] void Fail(int line, const std::string& what) const {
    ThrowInputError(source_, ":", line, ": ", what);
  }
  int LastLine() const { return std::max<int>(1, static_cast<int>(lines_.size())); }

  // Loads the tokens of the next non-blank line; false at the end of input.
  bool LoadNextLine() {
    while (next_line_ < lines_.size()) {
      tokens_ = SplitTokens(lines_[next_line_]);
      token_line_ = static_cast<int>(++next_line_);
      pos_ = 0;
      if (!tokens_.empty()) return true;
    }
    tokens_.clear();
    pos_ = 0;
    return false;
  }

  // Next token across lines; false at the end of input.
  bool Next(Token* token) {
    while (pos_ >= tokens_.size()) {
      if (!LoadNextLine()) return false;
    }
    token->text = tokens_[pos_++];
    token->line = token_line_;
    return true;
  }

  Token Expect(const std::string& what) {
    Token t;
    if (!Next(&t)) Fail(LastLine(), "unexpected end of file; expected " + what);
    return t;
  }

  // The rest of the current line's tokens, consumed.
  std::vector<std::string_view> RestOfLine() {
    std::vector<std::string_view> rest(tokens_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                       tokens_.end());
    pos_ = tokens_.size();
    return rest;
  }
  bool LineHasMore() const { return pos_ < tokens_.size(); }

  void ExpectKeyword(std::string_view keyword, const std::string& context) {
    const Token t = Expect(std::string(keyword) + context);
    if (!EqualsNoCase(t.text, keyword)) {
      Fail(t.line,
           "unknown keyword " + Quote(t.text) + "; expected " + std::string(keyword) + context);
    }
  }

  double ExpectNumber(const std::string& what) {
    const Token t = Expect(what);
    double v = 0.0;
    switch (ParseDouble(t.text, &v)) {
      case NumberStatus::kOk:
        return v;
      case NumberStatus::kNonFinite:
        Fail(t.line, "non-finite value " + Quote(t.text) + "; expected " + what);
      case NumberStatus::kNotANumber:
        break;
    }
    Fail(t.line, "non-numeric value " + Quote(t.text) + "; expected " + what);
  }

  // "ROOT name" / "JOINT name" (the name is the rest of the line, without a
  // trailing "{"), then "{", OFFSET, CHANNELS.
  void ReadJointHead(const Token& keyword, int parent, BvhMotion* motion) {
    std::vector<std::string_view> rest = RestOfLine();
    bool brace = false;
    if (!rest.empty() && rest.back() == "{") {
      rest.pop_back();
      brace = true;
    }
    if (rest.empty()) {
      Fail(keyword.line, "expected a joint name after " + std::string(keyword.text));
    }
    BvhJoint joint;
    for (size_t i = 0; i < rest.size(); ++i) {
      if (i) joint.name += ' ';
      joint.name += rest[i];
    }
    joint.parent = parent;
    const std::string context = " of joint " + Quote(joint.name);
    if (!brace) {
      const Token t = Expect("'{'" + context);
      if (t.text != "{")
        Fail(t.line, "expected '{' opening joint " + Quote(joint.name) + ", got " + Quote(t.text));
    }
    ExpectKeyword("OFFSET", context);
    for (int k = 0; k < 3; ++k) joint.offset[k] = ExpectNumber("3 OFFSET values" + context);
    // CHANNELS n name...: the names are on the CHANNELS line.
    const Token channels = Expect("CHANNELS" + context);
    if (!EqualsNoCase(channels.text, "CHANNELS")) {
      Fail(channels.line,
           "unknown keyword " + Quote(channels.text) + "; expected CHANNELS" + context);
    }
    if (!LineHasMore()) Fail(channels.line, "expected a channel count after CHANNELS" + context);
    const Token count_token = Expect("a channel count");
    long long count = 0;
    if (!ParseInt(count_token.text, &count) || count < 0) {
      Fail(count_token.line, "expected a non-negative channel count after CHANNELS" + context +
                                 ", got " + Quote(count_token.text));
    }
    const std::vector<std::string_view> names = RestOfLine();
    for (std::string_view name : names) {
      BvhChannel c;
      if (!ParseChannel(name, &c)) {
        Fail(channels.line, "bad channel name " + Quote(name) + context +
                                "; expected Xposition, Yposition, Zposition, Xrotation, "
                                "Yrotation or Zrotation");
      }
      joint.channels.push_back(c);
    }
    if (static_cast<long long>(names.size()) != count) {
      Fail(channels.line, StrCat("channel count mismatch", context, ": CHANNELS ", count,
                                           " lists ", names.size(), " channel names"));
    }
    joint.channel_offset = num_channels_;
    num_channels_ += static_cast<int>(joint.channels.size());
    motion->joints.push_back(std::move(joint));
  }

  // "End Site" (already read) "{" OFFSET x y z "}".
  void ReadEndSite(const Token& end, BvhJoint* joint) {
    const std::string context = " of the End Site of joint " + Quote(joint->name);
    if (joint->has_end_site) Fail(end.line, "a second End Site in joint " + Quote(joint->name));
    const Token open = Expect("'{'" + context);
    if (open.text != "{")
      Fail(open.line, "expected '{' opening the End Site of joint " + Quote(joint->name) +
                          ", got " + Quote(open.text));
    ExpectKeyword("OFFSET", context);
    for (int k = 0; k < 3; ++k) joint->end_site[k] = ExpectNumber("3 OFFSET values" + context);
    joint->has_end_site = true;
    const Token close = Expect("'}'" + context);
    if (close.text != "}") {
      Fail(close.line, "expected '}' closing the End Site of joint " + Quote(joint->name) +
                           ", got " + Quote(close.text));
    }
  }

  void ReadHierarchy(BvhMotion* motion) {
    const Token first = Expect("HIERARCHY");
    if (!EqualsNoCase(first.text, "HIERARCHY")) {
      Fail(first.line, "unknown keyword " + Quote(first.text) + "; expected HIERARCHY");
    }
    const Token root = Expect("ROOT");
    if (!EqualsNoCase(root.text, "ROOT")) {
      Fail(root.line, "unknown keyword " + Quote(root.text) + "; expected ROOT");
    }
    ReadJointHead(root, -1, motion);
    // Open joints (indices) and the line where each was opened. Iterative,
    // so that deep nesting cannot exhaust the stack.
    std::vector<std::pair<int, int>> open = {{0, root.line}};
    while (!open.empty()) {
      const int current = open.back().first;
      const std::string name = Quote(motion->joints[current].name);
      Token t;
      if (!Next(&t)) {
        Fail(LastLine(), StrCat("unexpected end of file; expected '}' closing joint ",
                                          name, " (opened at line ", open.back().second, ")"));
      }
      if (t.text == "}") {
        open.pop_back();
      } else if (EqualsNoCase(t.text, "JOINT")) {
        ReadJointHead(t, current, motion);
        open.emplace_back(static_cast<int>(motion->joints.size()) - 1, t.line);
      } else if (EqualsNoCase(t.text, "End")) {
        Token site;
        if (!LineHasMore() || !Next(&site) || !EqualsNoCase(site.text, "Site")) {
          Fail(t.line, "expected 'End Site' in joint " + name);
        }
        ReadEndSite(t, &motion->joints[current]);
      } else if (EqualsNoCase(t.text, "MOTION") || EqualsNoCase(t.text, "ROOT")) {
        Fail(t.line,
             StrCat("missing '}': expected '}' closing joint ", name, " (opened at line ",
                              open.back().second, ") before ", t.text));
      } else {
        Fail(t.line, "unknown keyword " + Quote(t.text) + " in joint " + name +
                         "; expected JOINT, End Site or '}'");
      }
    }
  }

  void ReadMotion(BvhMotion* motion) {
    const Token t = Expect("MOTION");
    if (!EqualsNoCase(t.text, "MOTION")) {
      if (t.text == "}") Fail(t.line, "unbalanced '}' after the root joint; expected MOTION");
      if (EqualsNoCase(t.text, "ROOT")) {
        Fail(t.line, "a second ROOT; expected MOTION (one skeleton per file)");
      }
      Fail(t.line, "unknown keyword " + Quote(t.text) + "; expected MOTION");
    }
    // "Frames: N" (also "Frames:N").
    const Token frames = Expect("Frames:");
    std::string_view count_text;
    int count_line = frames.line;
    if (frames.text.size() > 7 && EqualsNoCase(frames.text.substr(0, 7), "Frames:")) {
      count_text = frames.text.substr(7);
    } else if (EqualsNoCase(frames.text, "Frames:")) {
      const Token c = Expect("a frame count after Frames:");
      count_text = c.text;
      count_line = c.line;
    } else {
      Fail(frames.line, "unknown keyword " + Quote(frames.text) + "; expected Frames:");
    }
    long long num_frames = 0;
    if (!ParseInt(count_text, &num_frames) || num_frames < 0) {
      Fail(count_line, "expected a non-negative whole number of frames after Frames:, got " +
                           Quote(count_text));
    }
    // "Frame Time: t" (also "Frame Time:t").
    const Token frame = Expect("Frame Time:");
    if (!EqualsNoCase(frame.text, "Frame")) {
      Fail(frame.line, "unknown keyword " + Quote(frame.text) + "; expected Frame Time:");
    }
    const Token time = Expect("Frame Time:");
    std::string_view time_text;
    int time_line = time.line;
    if (time.text.size() > 5 && EqualsNoCase(time.text.substr(0, 5), "Time:")) {
      time_text = time.text.substr(5);
    } else if (EqualsNoCase(time.text, "Time:")) {
      const Token v = Expect("a frame time after Frame Time:");
      time_text = v.text;
      time_line = v.line;
    } else {
      Fail(time.line, "unknown keyword " + Quote(time.text) + "; expected Frame Time:");
    }
    double frame_time = 0.0;
    // At most 100000 frames a second (the keypoint readers' bound: 1e-300 s
    // wrote "fps": 1e+291, which lift then refused) and at least one frame
    // an hour.
    if (ParseDouble(time_text, &frame_time) != NumberStatus::kOk ||
        !(frame_time >= 1e-5 && frame_time <= 3600)) {
      Fail(time_line, "Frame Time must be a number of seconds from 0.00001 (100000 frames a "
                      "second) to 3600, got " + Quote(time_text));
    }
    motion->frame_time = frame_time;
    if (LineHasMore()) {
      Fail(time_line, "unexpected " + Quote(RestOfLine().front()) + " after the frame time");
    }
    if (num_frames > 0 && num_channels_ == 0) {
      Fail(count_line, "the hierarchy has no channels, so it cannot have frames");
    }

    // Frame lines: one per frame, one value per channel.
    const int n = num_channels_;
    std::vector<double> values;
    for (long long f = 0; f < num_frames; ++f) {
      if (!LoadNextLine()) {
        Fail(LastLine(), StrCat("fewer frame lines than Frames: says: expected ",
                                          num_frames, " frames, found ", f));
      }
      if (tokens_.size() != static_cast<size_t>(n)) {
        Fail(token_line_, StrCat("frame ", f, " has ", tokens_.size(),
                                           " values; expected ", n, " (one per channel)"));
      }
      values.assign(static_cast<size_t>(n), 0.0);
      for (int k = 0; k < n; ++k) {
        double v = 0.0;
        const NumberStatus status = ParseDouble(tokens_[k], &v);
        if (status != NumberStatus::kOk) {
          Fail(token_line_,
               StrCat(
                   status == NumberStatus::kNonFinite ? "non-finite value " : "non-numeric value ",
                   Quote(tokens_[k]), " in frame ", f, ", value ", k + 1,
                   "; expected a finite number"));
        }
        // Positions beyond 1e9 (10 000 km in centimetres) or angles of that
        // size are no motion: at 1e20 a double keeps no centimetre, and
        // every joint came out at one point.
        constexpr double kMaxValue = 1e9;
        if (std::abs(v) > kMaxValue)
          Fail(token_line_, StrCat("value ", Quote(tokens_[k]), " in frame ", f,
                                             ", value ", k + 1, " is beyond +-", kMaxValue,
                                             "; expected a position or an angle of a motion"));
        values[k] = v;
      }
      pos_ = tokens_.size();
      motion->frames.push_back(values);
    }
    if (LoadNextLine()) {
      Fail(token_line_, StrCat("more frame lines than Frames: says (", num_frames,
                                         "); expected the end of the file"));
    }
  }

  std::vector<std::string_view> lines_;
  std::string source_;
  size_t next_line_ = 0;  // index of the next line to load
  std::vector<std::string_view> tokens_;
  size_t pos_ = 0;
  int token_line_ = 0;
  int num_channels_ = 0;
};

// ---------------------------------------------------------------------------
// Forward kinematics.

std::vector<Eigen::Isometry3d> WorldTransforms(const BvhMotion& motion, int frame) {
  MONOCAP_CHECK(frame >= 0 && frame < static_cast<int>(motion.frames.size()), "frame ", frame,
                " of ", motion.frames.size());
  const std::vector<double>& values = motion.frames[frame];
  std::vector<Eigen::Isometry3d> world(motion.joints.size());
  for (size_t j = 0; j < motion.joints.size(); ++j) {
    const BvhJoint& joint = motion.joints[j];
    MONOCAP_CHECK(joint.parent < static_cast<int>(j), "joint ", joint.name,
                  " comes before its parent");
    MONOCAP_CHECK(
        joint.channel_offset >= 0 && joint.channel_offset + joint.channels.size() <= values.size(),
        "frame ", frame, " has too few values for joint ", joint.name);
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      const double v = values[joint.channel_offset + c];
      switch (joint.channels[c]) {
        case BvhChannel::kXposition:
          position.x() = v;
          break;
        case BvhChannel::kYposition:
          position.y() = v;
          break;
        case BvhChannel::kZposition:
          position.z() = v;
          break;
        case BvhChannel::kXrotation:
          rotation = rotation * Eigen::AngleAxisd(v * kDegToRad, Eigen::Vector3d::UnitX());
          break;
        case BvhChannel::kYrotation:
          rotation = rotation * Eigen::AngleAxisd(v * kDegToRad, Eigen::Vector3d::UnitY());
          break;
        case BvhChannel::kZrotation:
          rotation = rotation * Eigen::AngleAxisd(v * kDegToRad, Eigen::Vector3d::UnitZ());
          break;
      }
    }
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = rotation;
    local.translation() = joint.offset + position;
    world[j] = joint.parent < 0 ? local : world[joint.parent] * local;
  }
  return world;
}

// ---------------------------------------------------------------------------
// Mappings.

BvhSkeletonMapping MakeMapping(std::string name,
                               const std::array<std::string_view, kNumJoints>& joints,
                               double metres_per_unit) {
  BvhSkeletonMapping m;
  m.name = std::move(name);
  for (int j = 0; j < kNumJoints; ++j) m.bvh_joint[j] = std::string(joints[j]);
  m.metres_per_unit = metres_per_unit;
  return m;
}

// In our joint order: pelvis, chest, neck_base, right_shoulder, right_elbow,
// right_wrist, left_shoulder, left_elbow, left_wrist, right_hip, right_knee,
// right_ankle, left_hip, left_knee, left_ankle, head.
const std::vector<BvhSkeletonMapping>& KnownMappings() {
  static const std::vector<BvhSkeletonMapping> mappings = [] {
    std::array<std::string_view, kNumJoints> ours{};
    for (int j = 0; j < kNumJoints; ++j) ours[j] = JointName(j);
    return std::vector<BvhSkeletonMapping>{
        MakeMapping("monocap", ours, 1.0),
        MakeMapping("cmu-3dsmax",
                    {"Hips", "Chest", "lowerneck", "RightShoulder", "RightElbow", "RightWrist",
                     "LeftShoulder", "LeftElbow", "LeftWrist", "RightHip", "RightKnee",
                     "RightAnkle", "LeftHip", "LeftKnee", "LeftAnkle", "Head"},
                    kCmuMetresPerUnit),
        MakeMapping("cmu-motionbuilder",
                    {"Hips", "Spine", "Neck", "RightArm", "RightForeArm", "RightHand", "LeftArm",
                     "LeftForeArm", "LeftHand", "RightUpLeg", "RightLeg", "RightFoot", "LeftUpLeg",
                     "LeftLeg", "LeftFoot", "Head"},
                    kCmuMetresPerUnit),
    };
  }();
  return mappings;
}

// Rest-pose distance between two joints (the offsets along the chain from
// `ancestor` down to `joint`); -1 when `ancestor` is not above `joint`.
double RestDistance(const BvhMotion& motion, int ancestor, int joint) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int j = joint;
  while (j >= 0 && j != ancestor) {
    sum += motion.joints[j].offset;
    j = motion.joints[j].parent;
  }
  return j == ancestor ? sum.norm() : -1.0;
}

// The unit of a CMU-named file, from its rest thigh length: the candidate
// unit that makes the thigh closest (in ratio) to an adult's 0.41 m.
double CmuFileMetresPerUnit(const BvhMotion& motion, const BvhSkeletonMapping& mapping) {
  double sum = 0.0;
  int n = 0;
  for (const auto& [hip, knee] : {std::pair{kRightHip, kRightKnee}, {kLeftHip, kLeftKnee}}) {
    const double d = RestDistance(motion, motion.FindJoint(mapping.bvh_joint[hip]),
                                  motion.FindJoint(mapping.bvh_joint[knee]));
    if (d > 0 && std::isfinite(d)) {
      sum += d;
      ++n;
    }
  }
  if (n == 0) return kCmuMetresPerUnit;
  const double thigh = sum / n;
  constexpr double kTypicalThighMetres = 0.41;
  constexpr double kCandidates[] = {kCmuMetresPerUnit, 1.0, 0.0254, 0.01, 0.001};
  double best = kCmuMetresPerUnit;
  double best_error = std::numeric_limits<double>::infinity();
  for (double unit : kCandidates) {
    const double error = std::abs(std::log(thigh * unit / kTypicalThighMetres));
    if (error < best_error) {
      best_error = error;
      best = unit;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------
// Our export's hierarchy.

struct ExportJoint {
  std::string name;
  int parent = -1;            // index into the export list
  int offset_segment = -1;    // offset = length * rest direction of this segment
  int rotation_segment = -1;  // channels carry this segment's angles
  int end_site_segment = -1;  // End Site along this segment
};

// Built from the skeleton's topology in depth-first order: a joint with a
// single child segment carries that segment's rotation; the root and every
// branching joint have zero rotation and one zero-offset helper joint
// "<segment>_seg" per child segment, carrying its rotation; end joints get an
// End Site 0.1 of their segment's length further along it.
class ExportHierarchyBuilder {
 public:
  ExportHierarchyBuilder() {
    for (int seg : DepthFirstSegments()) children_[ParentJointOfSegment(seg)].push_back(seg);
    Emit(kPelvis, -1);
  }
  std::vector<ExportJoint> Take() { return std::move(out_); }

 private:
  void Emit(int joint, int parent) {
    ExportJoint e;
    e.name = std::string(JointName(joint));
    e.parent = parent;
    e.offset_segment = SegmentEndingAt(joint);
    const std::vector<int>& children = children_[joint];
    if (children.empty()) e.end_site_segment = e.offset_segment;
    const bool helpers = joint == kPelvis || children.size() != 1;
    if (!helpers) e.rotation_segment = children.front();
    const int self = static_cast<int>(out_.size());
    out_.push_back(e);
    if (!helpers) {
      Emit(ChildJoint(children.front()), self);
      return;
    }
    for (int seg : children) {
      ExportJoint helper;
      helper.name = std::string(SegmentName(seg)) + "_seg";
      helper.parent = self;
      helper.rotation_segment = seg;
      out_.push_back(helper);
      Emit(ChildJoint(seg), static_cast<int>(out_.size()) - 1);
    }
  }

  std::array<std::vector<int>, kNumJoints> children_;
  std::vector<ExportJoint> out_;
};

const std::vector<ExportJoint>& ExportHierarchy() {
  static const std::vector<ExportJoint> hierarchy = ExportHierarchyBuilder().Take();
  return hierarchy;
}

}  // namespace

// ---------------------------------------------------------------------------

int BvhMotion::NumChannels() const {
  int n = 0;
  for (const BvhJoint& j : joints) n += static_cast<int>(j.channels.size());
  return n;
}

int BvhMotion::FindJoint(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

BvhMotion ParseBvh(const std::string& text, const std::string& source) {
  return BvhReader(text, source).Read();
}

BvhMotion ReadBvh(const std::filesystem::path& path) {
  return ParseBvh(ReadTextFile(path), path.string());
}

namespace {

// The HIERARCHY section and the MOTION header (frame count `num_frames`) of
// `motion`; returns the number of channels (values per frame line).
int FormatBvhHeader(const BvhMotion& motion, size_t num_frames, std::string* out_text) {
  std::string& out = *out_text;
  MONOCAP_CHECK(!motion.joints.empty(), "a BVH needs a root joint");
  MONOCAP_CHECK(motion.joints[0].parent == -1, "the first joint must be the root");
  MONOCAP_CHECK(std::isfinite(motion.frame_time) && motion.frame_time > 0, "frame time ",
                motion.frame_time);
  const int n = static_cast<int>(motion.joints.size());
  std::vector<std::vector<int>> children(n);
  for (int j = 1; j < n; ++j) {
    const int p = motion.joints[j].parent;
    MONOCAP_CHECK(p >= 0 && p < j, "joint ", motion.joints[j].name,
                  " must follow its parent (one root only)");
    children[p].push_back(j);
  }
  // Frame values follow the file's joint order, which is depth-first: the
  // joints must be stored in that order for the hierarchy we write to match
  // the values we write (checked below).
  out = "HIERARCHY\n";
  // One tab per level, capped so that absurdly deep hierarchies do not make
  // the text quadratic in their depth (readers ignore indentation).
  static constexpr int kMaxIndent = 32;
  auto indent = [&out](int depth) {
    out.append(static_cast<size_t>(std::min(depth, kMaxIndent)), '\t');
  };
  auto offset_line = [&](int depth, const Eigen::Vector3d& o) {
    indent(depth);
    out += "OFFSET";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      AppendNumber(&out, o[k]);
    }
    out += '\n';
  };
  // Iterative depth-first walk: (joint, next child index).
  std::vector<std::pair<int, size_t>> stack = {{0, 0}};
  int expected_next = 0;
  int channel_offset = 0;
  while (!stack.empty()) {
    auto& [j, next] = stack.back();
    const int depth = static_cast<int>(stack.size()) - 1;
    const BvhJoint& joint = motion.joints[j];
    if (next == 0) {
      MONOCAP_CHECK(j == expected_next, "joints must be listed in depth-first order");
      MONOCAP_CHECK(joint.channel_offset == channel_offset, "joint ", joint.name,
                    " has channel_offset ", joint.channel_offset, ", expected ", channel_offset);
      ++expected_next;
      channel_offset += static_cast<int>(joint.channels.size());
      indent(depth);
      out += (j == 0 ? "ROOT " : "JOINT ") + joint.name + "\n";
      indent(depth);
      out += "{\n";
      offset_line(depth + 1, joint.offset);
      indent(depth + 1);
      out += "CHANNELS " + std::to_string(joint.channels.size());
      for (BvhChannel c : joint.channels) {
        out += ' ';
        out += ChannelName(c);
      }
      out += '\n';
    }
    if (next < children[j].size()) {
      const int child = children[j][next++];
      stack.emplace_back(child, 0);
      continue;
    }
    if (joint.has_end_site) {
      indent(depth + 1);
      out += "End Site\n";
      indent(depth + 1);
      out += "{\n";
      offset_line(depth + 2, joint.end_site);
      indent(depth + 1);
      out += "}\n";
    }
    indent(depth);
    out += "}\n";
    stack.pop_back();
  }
  out += "MOTION\nFrames: " + std::to_string(num_frames) + "\nFrame Time: ";
  AppendNumber(&out, motion.frame_time);
  out += '\n';
  return channel_offset;
}

// Appends one frame line.
void AppendBvhFrame(const std::vector<double>& frame, int num_channels, std::string* out) {
  MONOCAP_CHECK(static_cast<int>(frame.size()) == num_channels, "a frame has ", frame.size(),
                " values for ", num_channels, " channels");
  for (size_t k = 0; k < frame.size(); ++k) {
    if (k) *out += ' ';
    AppendNumber(out, frame[k]);
  }
  *out += '\n';
}

// Our export's hierarchy (no frames) for `skeleton` at `fps`.
BvhMotion LiftedBvhHierarchy(const Skeleton& skeleton, double fps);
// The channel values of one lifted frame in that hierarchy.
std::vector<double> LiftedBvhFrame(const LiftedFrame& lifted, int num_channels,
                                   std::vector<bool>* estimated) {
  const std::vector<ExportJoint>& hierarchy = ExportHierarchy();
  const Eigen::Matrix3d base_from_camera = CameraFromBase().transpose();
  std::vector<double> values;
  values.reserve(static_cast<size_t>(num_channels));
  estimated->assign(static_cast<size_t>(num_channels), true);
  const auto mark = [&](bool valid) {
    if (!valid)
      for (size_t k = values.size() - 3; k < values.size(); ++k) (*estimated)[k] = false;
  };
  for (const ExportJoint& e : hierarchy) {
    if (e.parent < 0) {
      const JointEstimate& pelvis = lifted.joints[kPelvis];
      const Eigen::Vector3d p = pelvis.valid ? Eigen::Vector3d(base_from_camera * pelvis.camera)
                                             : Eigen::Vector3d::Zero();
      values.insert(values.end(), {p.x(), p.y(), p.z()});
      mark(pelvis.valid);
    }
    EulerZYX a;
    bool valid = true;  // a joint carrying no segment: always 0
    if (e.rotation_segment >= 0) {
      const int seg = e.rotation_segment;
      valid = lifted.joints[ChildJoint(seg)].valid && lifted.joints[ParentJointOfSegment(seg)].valid;
      if (valid) a = lifted.angles[seg];
    }
    values.insert(values.end(), {a.alpha * kRadToDeg, a.beta * kRadToDeg, a.gamma * kRadToDeg});
    mark(valid);
  }
  return values;
}

// Lifted frames to BVH frames, streamed: a channel without an estimate in a
// frame holds its last estimate; the frames before the first with a pelvis
// (which have no estimate at all) take that frame's values; a segment not
// yet estimated has zero angles. Each finished frame goes to `emit`.
class LiftedBvhFrames {
 public:
  // `fill_gaps`: an index skipped between two frames gives BVH frames that
  // hold the last values (BvhTimeline).
  LiftedBvhFrames(int num_channels, std::function<void(const std::vector<double>&)> emit,
                  bool fill_gaps = false)
      : channels_(num_channels), emit_(std::move(emit)),
        held_(static_cast<size_t>(num_channels), 0.0), fill_gaps_(fill_gaps) {}
  void Add(const LiftedFrame& lifted) {
    const long long gap = fill_gaps_ && any_frame_ ? lifted.index - last_index_ - 1 : 0;
    any_frame_ = true;
    last_index_ = lifted.index;
    if (gap > 0) {
      if (any_pelvis_) {
        for (long long k = 0; k < gap; ++k) emit_(held_);
      } else {
        waiting_ += gap;
      }
    }
    std::vector<double> values = LiftedBvhFrame(lifted, channels_, &estimated_);
    if (!lifted.joints[kPelvis].valid && !any_pelvis_) {
      ++waiting_;
      return;
    }
    for (int k = 0; k < channels_; ++k) {
      if (estimated_[k]) held_[k] = values[k];
      values[k] = held_[k];
    }
    any_pelvis_ = true;
    for (; waiting_ > 0; --waiting_) emit_(values);
    emit_(values);
  }
  // The frames still waiting (no pelvis in any frame): zeros.
  void Finish() {
    const std::vector<double> zeros(static_cast<size_t>(channels_), 0.0);
    for (; waiting_ > 0; --waiting_) emit_(zeros);
  }

 private:
  int channels_;
  std::function<void(const std::vector<double>&)> emit_;
  std::vector<double> held_;
  std::vector<bool> estimated_;
  bool any_pelvis_ = false;
  long long waiting_ = 0;
  bool fill_gaps_ = false;
  bool any_frame_ = false;
  long long last_index_ = 0;
};

}  // namespace

std::string FormatBvh(const BvhMotion& motion) {
  std::string out;
  const int channels = FormatBvhHeader(motion, motion.frames.size(), &out);
  for (const std::vector<double>& frame : motion.frames) AppendBvhFrame(frame, channels, &out);
  return out;
}

void WriteBvh(const std::filesystem::path& path, const BvhMotion& motion) {
  // The hierarchy is checked before the file is created.
  std::string text;
  const int channels = FormatBvhHeader(motion, motion.frames.size(), &text);
  for (const std::vector<double>& frame : motion.frames)
    MONOCAP_CHECK(static_cast<int>(frame.size()) == channels, "a frame has ", frame.size(),
                  " values for ", channels, " channels");
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << text;
    for (const std::vector<double>& frame : motion.frames) {
      text.clear();
      AppendBvhFrame(frame, channels, &text);
      out << text;
    }
  });
}

void WriteLiftedBvh(const std::filesystem::path& path, const std::vector<LiftedFrame>& frames,
                    const Skeleton& skeleton, double fps) {
  WriteLiftedBvh(path, LiftedFrameSource::Of(frames), skeleton, fps);
}

void WriteLiftedBvh(const std::filesystem::path& path, const LiftedFrameSource& frames,
                    const Skeleton& skeleton, double fps) {
  WriteLiftedBvh(path, frames, skeleton, fps, PlanBvhTimeline(frames));
}

void WriteLiftedBvh(const std::filesystem::path& path, const LiftedFrameSource& frames,
                    const Skeleton& skeleton, double fps, const BvhTimeline& timeline) {
  const BvhMotion hierarchy = LiftedBvhHierarchy(skeleton, fps);
  std::string text;
  const int channels =
      FormatBvhHeader(hierarchy, static_cast<size_t>(timeline.frames), &text);
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << text;
    LiftedBvhFrames converter(channels, [&](const std::vector<double>& values) {
      text.clear();
      AppendBvhFrame(values, channels, &text);
      out << text;
    }, timeline.gaps_filled);
    frames.for_each([&](const LiftedFrame& lifted) { converter.Add(lifted); });
    converter.Finish();
  });
}

std::vector<Eigen::Vector3d> BvhJointPositions(const BvhMotion& motion, int frame) {
  const std::vector<Eigen::Isometry3d> world = WorldTransforms(motion, frame);
  std::vector<Eigen::Vector3d> positions(world.size());
  for (size_t j = 0; j < world.size(); ++j) positions[j] = world[j].translation();
  return positions;
}

BvhSkeletonMapping DetectBvhMapping(const BvhMotion& motion) {
  std::string report;
  for (const BvhSkeletonMapping& candidate : KnownMappings()) {
    std::string missing;
    int num_missing = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      if (motion.FindJoint(candidate.bvh_joint[j]) < 0) {
        missing += (num_missing++ ? ", " : "") + candidate.bvh_joint[j];
      }
    }
    if (num_missing == 0) {
      BvhSkeletonMapping mapping = candidate;
      if (mapping.name != "monocap")
        mapping.metres_per_unit = CmuFileMetresPerUnit(motion, mapping);
      return mapping;
    }
    report += StrCat("; ", candidate.name, " lacks ", missing);
  }
  ThrowInputError(motion.source,
                  ": no known BVH skeleton fits (monocap, CMU 3dsMax or CMU "
                  "MotionBuilder joint names)",
                  report);
}

JointPositions MappedJointPositions(const BvhMotion& motion, const BvhSkeletonMapping& mapping,
                                    int frame) {
  std::array<int, kNumJoints> index{};
  for (int j = 0; j < kNumJoints; ++j) {
    index[j] = motion.FindJoint(mapping.bvh_joint[j]);
    if (index[j] < 0) {
      ThrowInputError(motion.source, ": BVH joint '", mapping.bvh_joint[j], "' (for ", JointName(j),
                      ", mapping ", mapping.name, ") is missing");
    }
  }
  const std::vector<Eigen::Vector3d> positions = BvhJointPositions(motion, frame);
  JointPositions out;
  for (int j = 0; j < kNumJoints; ++j) out[j] = mapping.metres_per_unit * positions[index[j]];
  return out;
}

namespace {

BvhMotion LiftedBvhHierarchy(const Skeleton& skeleton, double fps) {
  if (!(std::isfinite(fps) && fps > 0)) {
    ThrowInputError("BVH export: frames per second must be a positive number, got ", fps);
  }
  if (const std::string why = skeleton.Validate(); !why.empty()) {
    ThrowInputError("BVH export: invalid skeleton: ", why);
  }
  BvhMotion motion;
  motion.source = "lifted motion";
  motion.frame_time = 1.0 / fps;
  const std::vector<ExportJoint>& hierarchy = ExportHierarchy();
  int channel_offset = 0;
  for (const ExportJoint& e : hierarchy) {
    BvhJoint joint;
    joint.name = e.name;
    joint.parent = e.parent;
    if (e.offset_segment >= 0) {
      joint.offset = skeleton.Length(e.offset_segment) * RestDirection(e.offset_segment);
    }
    if (e.parent < 0) {
      joint.channels = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition};
    }
    joint.channels.insert(joint.channels.end(),
                          {BvhChannel::kZrotation, BvhChannel::kYrotation, BvhChannel::kXrotation});
    if (e.end_site_segment >= 0) {
      joint.has_end_site = true;
      joint.end_site =
          0.1 * skeleton.Length(e.end_site_segment) * RestDirection(e.end_site_segment);
    }
    joint.channel_offset = channel_offset;
    channel_offset += static_cast<int>(joint.channels.size());
    motion.joints.push_back(std::move(joint));
  }
  return motion;
}



}  // namespace

nlohmann::json BvhTimeline::ToJson() const {
  return {{"first_index", first_index}, {"frames", frames}, {"filled_frames", filled},
          {"gaps_filled", gaps_filled}};
}

BvhTimeline PlanBvhTimeline(const LiftedFrameSource& frames) {
  BvhTimeline t;
  t.frames = static_cast<long long>(frames.size);
  bool any = false, increasing = true;
  long long first = 0, last = 0;
  frames.for_each([&](const LiftedFrame& f) {
    if (any && f.index <= last) increasing = false;
    if (!any) first = f.index;
    any = true;
    last = f.index;
  });
  if (!any) return t;
  t.first_index = first;
  const long long span = last - first + 1;
  if (increasing && span > t.frames && span <= 10 * t.frames) {
    t.filled = span - t.frames;
    t.frames = span;
    t.gaps_filled = true;
  } else {
    t.gaps_filled = increasing && span == t.frames;
  }
  return t;
}

BvhMotion BvhFromLifted(const std::vector<LiftedFrame>& frames, const Skeleton& skeleton,
                        double fps) {
  BvhMotion motion = LiftedBvhHierarchy(skeleton, fps);
  const int channels = motion.NumChannels();
  const BvhTimeline timeline = PlanBvhTimeline(LiftedFrameSource::Of(frames));
  motion.frames.reserve(static_cast<size_t>(timeline.frames));
  LiftedBvhFrames converter(channels, [&](const std::vector<double>& values) {
    motion.frames.push_back(values);
  }, timeline.gaps_filled);
  for (const LiftedFrame& lifted : frames) converter.Add(lifted);
  converter.Finish();
  return motion;
}

JointPositions LiftedPositionsFromBvh(const BvhMotion& motion, int frame) {
  std::array<int, kNumJoints> index{};
  for (int j = 0; j < kNumJoints; ++j) {
    index[j] = motion.FindJoint(std::string(JointName(j)));
    if (index[j] < 0) {
      ThrowInputError(motion.source, ": not a monocap BVH export: joint '", JointName(j),
                      "' is missing");
    }
  }
  const std::vector<Eigen::Vector3d> positions = BvhJointPositions(motion, frame);
  JointPositions out;
  for (int j = 0; j < kNumJoints; ++j) out[j] = CameraFromBase() * positions[index[j]];
  return out;
}

}  // namespace monocap
