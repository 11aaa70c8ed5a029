#include "monocap/io/asf_amc.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <system_error>
#include <utility>

#include <Eigen/Geometry>

#include "monocap/io/atomic_file.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> Tokens(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string t;
  while (in >> t) out.push_back(t);
  return out;
}

// (ReadTextFile: a file on disk, not a pipe or a device.)
std::string ReadText(const std::filesystem::path& path) { return ReadTextFile(path); }

struct Where {
  const std::string& source;
  int line;
};

double Number(const std::string& t, const Where& w) {
  try {
    size_t used = 0;
    const double v = std::stod(t, &used);
    if (used != t.size() || !std::isfinite(v)) throw std::invalid_argument(t);
    return v;
  } catch (const std::exception&) {
    ThrowInputError(w.source, ":", w.line, ": expected a number, got '", t, "'");
  }
}

Eigen::Matrix3d AxisRotation(char axis, double deg) {
  const Eigen::Vector3d a = axis == 'x' ? Eigen::Vector3d::UnitX()
                            : axis == 'y' ? Eigen::Vector3d::UnitY()
                                          : Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(deg / kDegPerRad, a).toRotationMatrix();
}

// Order like "XYZ": R = R(Z) * R(Y) * R(X), angles given as x y z.
Eigen::Matrix3d EulerFixed(const Eigen::Vector3d& xyz_deg, const std::string& order,
                           const Where& w) {
  const std::string o = Lower(order);
  if (o.size() != 3 || !std::is_permutation(o.begin(), o.end(), std::string("xyz").begin()))
    ThrowInputError(w.source, ":", w.line, ": bad axis order '", order, "'");
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (char c : o) r = AxisRotation(c, xyz_deg[c - 'x']) * r;
  return r;
}

AsfDof ParseDof(const std::string& t, const Where& w) {
  const std::string s = Lower(t);
  if (s == "tx") return AsfDof::kTx;
  if (s == "ty") return AsfDof::kTy;
  if (s == "tz") return AsfDof::kTz;
  if (s == "rx") return AsfDof::kRx;
  if (s == "ry") return AsfDof::kRy;
  if (s == "rz") return AsfDof::kRz;
  if (s == "l") return AsfDof::kL;
  ThrowInputError(w.source, ":", w.line, ": unknown dof '", t, "'");
}

}  // namespace

int AsfSkeleton::FindBone(const std::string& name) const {
  for (size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == name) return static_cast<int>(i);
  return -1;
}

AsfSkeleton ParseAsf(const std::string& text, const std::string& source) {
  AsfSkeleton asf;
  asf.source = source;
  double length_unit = 1.0;
  struct Raw {
    AsfBone bone;
    Eigen::Vector3d axis_deg = Eigen::Vector3d::Zero();
    std::string axis_order = "XYZ";
    int axis_line = 0, line = 0;
    bool has_direction = false, has_length = false;
  };
  std::vector<Raw> raw;
  Raw root;
  root.bone.name = "root";
  std::string root_axis = "XYZ";
  Eigen::Vector3d root_orientation = Eigen::Vector3d::Zero();
  int root_line = 0;
  std::vector<std::pair<std::vector<std::string>, int>> hierarchy;

  std::string section;
  bool in_bone = false, in_limits = false, saw_bonedata = false, saw_hierarchy = false;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const Where w{source, n};
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    auto t = Tokens(line);
    if (t.empty()) continue;
    if (t[0][0] == ':') {
      if (in_bone) ThrowInputError(source, ":", n, ": section ", t[0], " inside a bone (missing 'end')");
      section = Lower(t[0]);
      in_limits = false;
      static const std::array<std::string, 8> kKnown = {
          ":version", ":name", ":units", ":documentation", ":root", ":bonedata", ":hierarchy",
          ":skin"};
      if (std::find(kKnown.begin(), kKnown.end(), section) == kKnown.end())
        ThrowInputError(source, ":", n, ": unknown section '", t[0], "'");
      if (section == ":bonedata") saw_bonedata = true;
      if (section == ":hierarchy") saw_hierarchy = true;
      continue;
    }
    const std::string key = Lower(t[0]);
    if (section == ":units") {
      if (t.size() != 2) ThrowInputError(source, ":", n, ": expected '<unit> <value>'");
      if (key == "length") {
        length_unit = Number(t[1], w);
        if (length_unit <= 0) ThrowInputError(source, ":", n, ": length unit must be positive");
      } else if (key == "angle") {
        const std::string a = Lower(t[1]);
        if (a == "deg") asf.degrees = true;
        else if (a == "rad") asf.degrees = false;
        else ThrowInputError(source, ":", n, ": angle unit must be deg or rad, got '", t[1], "'");
      } else if (key == "mass") {
        Number(t[1], w);
      } else {
        ThrowInputError(source, ":", n, ": unknown unit '", t[0], "'");
      }
    } else if (section == ":root") {
      root_line = n;
      if (key == "order") {
        for (size_t i = 1; i < t.size(); ++i) root.bone.dofs.push_back(ParseDof(t[i], w));
      } else if (key == "axis") {
        if (t.size() != 2) ThrowInputError(source, ":", n, ": expected 'axis <order>'");
        root_axis = t[1];
        EulerFixed(Eigen::Vector3d::Zero(), root_axis, w);
      } else if (key == "position" || key == "orientation") {
        if (t.size() != 4) ThrowInputError(source, ":", n, ": expected three values");
        const Eigen::Vector3d v(Number(t[1], w), Number(t[2], w), Number(t[3], w));
        (key == "position" ? asf.root_position : root_orientation) = v;
      } else {
        ThrowInputError(source, ":", n, ": unknown root keyword '", t[0], "'");
      }
    } else if (section == ":bonedata") {
      if (!in_bone) {
        if (key != "begin") ThrowInputError(source, ":", n, ": expected 'begin', got '", t[0], "'");
        in_bone = true;
        in_limits = false;
        raw.emplace_back();
        raw.back().line = n;
        continue;
      }
      Raw& b = raw.back();
      if (key == "end") {
        if (b.bone.name.empty()) ThrowInputError(source, ":", n, ": bone without a name");
        if (!b.has_direction || !b.has_length)
          ThrowInputError(source, ":", n, ": bone '", b.bone.name, "' lacks direction or length");
        in_bone = false;
      } else if (in_limits && t[0][0] == '(') {
        // further limits line
      } else if (key == "limits") {
        in_limits = true;
      } else {
        in_limits = false;
        if (key == "id") {
        } else if (key == "name") {
          if (t.size() != 2) ThrowInputError(source, ":", n, ": expected 'name <bone>'");
          b.bone.name = t[1];
          if (b.bone.name == "root") ThrowInputError(source, ":", n, ": a bone named 'root'");
          for (size_t i = 0; i + 1 < raw.size(); ++i)
            if (raw[i].bone.name == b.bone.name)
              ThrowInputError(source, ":", n, ": bone '", t[1], "' defined twice");
        } else if (key == "direction") {
          if (t.size() != 4) ThrowInputError(source, ":", n, ": expected three direction values");
          Eigen::Vector3d d(Number(t[1], w), Number(t[2], w), Number(t[3], w));
          if (d.norm() > 0) d.normalize();
          b.bone.direction = d;
          b.has_direction = true;
        } else if (key == "length") {
          if (t.size() != 2) ThrowInputError(source, ":", n, ": expected 'length <value>'");
          b.bone.length = Number(t[1], w);
          if (b.bone.length < 0) ThrowInputError(source, ":", n, ": negative length");
          b.has_length = true;
        } else if (key == "axis") {
          if (t.size() != 5) ThrowInputError(source, ":", n, ": expected 'axis <x> <y> <z> <order>'");
          b.axis_deg = Eigen::Vector3d(Number(t[1], w), Number(t[2], w), Number(t[3], w));
          b.axis_order = t[4];
          b.axis_line = n;
          EulerFixed(Eigen::Vector3d::Zero(), b.axis_order, w);
        } else if (key == "dof") {
          for (size_t i = 1; i < t.size(); ++i) {
            const AsfDof d = ParseDof(t[i], w);
            if (std::find(b.bone.dofs.begin(), b.bone.dofs.end(), d) != b.bone.dofs.end())
              ThrowInputError(source, ":", n, ": dof '", t[i], "' listed twice");
            b.bone.dofs.push_back(d);
          }
        } else if (key == "bodymass" || key == "cofmass") {
        } else {
          ThrowInputError(source, ":", n, ": unknown bone keyword '", t[0], "'");
        }
      }
    } else if (section == ":hierarchy") {
      if (key == "begin" || key == "end") continue;
      hierarchy.emplace_back(t, n);
    }
  }
  if (in_bone) ThrowInputError(source, ":", n, ": file ends inside a bone (missing 'end')");
  if (!saw_bonedata) ThrowInputError(source, ": no :bonedata section");
  if (!saw_hierarchy) ThrowInputError(source, ": no :hierarchy section");
  const double scale = asf.degrees ? 1.0 : kDegPerRad;
  asf.metres_per_unit = 0.0254 / length_unit;

  // Root, then bones in breadth-first order of the hierarchy.
  root.bone.axis = EulerFixed(root_orientation * scale, root_axis, Where{source, root_line});
  asf.bones.push_back(root.bone);
  std::vector<int> parent_of(raw.size(), -2);  // raw index -> parent name index in hierarchy
  std::vector<std::string> parent_name(raw.size());
  auto raw_index = [&](const std::string& name) {
    for (size_t i = 0; i < raw.size(); ++i)
      if (raw[i].bone.name == name) return static_cast<int>(i);
    return -1;
  };
  for (const auto& [tok, ln] : hierarchy) {
    if (tok[0] != "root" && raw_index(tok[0]) < 0)
      ThrowInputError(source, ":", ln, ": unknown bone '", tok[0], "' in the hierarchy");
    for (size_t i = 1; i < tok.size(); ++i) {
      const int c = raw_index(tok[i]);
      if (c < 0) ThrowInputError(source, ":", ln, ": unknown bone '", tok[i], "' in the hierarchy");
      if (!parent_name[c].empty())
        ThrowInputError(source, ":", ln, ": bone '", tok[i], "' has two parents");
      parent_name[c] = tok[0];
    }
  }
  std::vector<bool> placed(raw.size(), false);
  for (size_t k = 0; k < asf.bones.size(); ++k) {
    const std::string pname = asf.bones[k].name;
    for (size_t i = 0; i < raw.size(); ++i) {
      if (placed[i] || parent_name[i] != pname) continue;
      placed[i] = true;
      AsfBone b = raw[i].bone;
      b.parent = static_cast<int>(k);
      b.axis = EulerFixed(raw[i].axis_deg * scale, raw[i].axis_order,
                          Where{source, raw[i].axis_line});
      asf.bones.push_back(std::move(b));
    }
  }
  for (size_t i = 0; i < raw.size(); ++i)
    if (!placed[i])
      ThrowInputError(source, ":", raw[i].line, ": bone '", raw[i].bone.name,
                      "' is not reached from the root in the hierarchy");
  return asf;
}

AsfSkeleton ReadAsf(const std::filesystem::path& path) {
  return ParseAsf(ReadText(path), path.string());
}

AmcMotion ParseAmc(const std::string& text, const std::string& source, const AsfSkeleton& asf) {
  AmcMotion m;
  m.source = source;
  bool degrees = true;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const Where w{source, n};
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const auto t = Tokens(line);
    if (t.empty()) continue;
    if (t[0][0] == ':') {
      const std::string k = Lower(t[0]);
      if (k == ":degrees") degrees = true;
      else if (k == ":radians") degrees = false;
      else if (k == ":fully-specified") {
      } else ThrowInputError(source, ":", n, ": unknown keyword '", t[0], "'");
      continue;
    }
    if (t.size() == 1 && std::all_of(t[0].begin(), t[0].end(),
                                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
      int number = 0;
      const auto [end, ec] = std::from_chars(t[0].data(), t[0].data() + t[0].size(), number);
      if (ec != std::errc() || end != t[0].data() + t[0].size())
        ThrowInputError(source, ":", n, ": frame number ", t[0],
                        " is too large; expected at most ", std::numeric_limits<int>::max());
      // Frames are numbered one by one from the first number: a gap (1, 2,
      // 4) or a renumbering would shift every later frame in time.
      if (!m.frame_numbers.empty()) {
        const long long expected = static_cast<long long>(m.frame_numbers.back()) + 1;
        if (number != expected)
          ThrowInputError(source, ":", n, ": frame number ", number, " follows frame ",
                          m.frame_numbers.back(), "; expected frame ", expected,
                          " (frames numbered one by one from the first, ",
                          m.frame_numbers.front(), ")");
      }
      m.frames.emplace_back(asf.bones.size());
      m.frame_numbers.push_back(number);
      continue;
    }
    if (m.frames.empty()) ThrowInputError(source, ":", n, ": bone values before the first frame number");
    const int b = asf.FindBone(t[0]);
    if (b < 0) ThrowInputError(source, ":", n, ": unknown bone '", t[0], "' (not in ", asf.source, ")");
    const auto& dofs = asf.bones[b].dofs;
    if (t.size() - 1 != dofs.size())
      ThrowInputError(source, ":", n, ": bone '", t[0], "' needs ", dofs.size(), " values, got ",
                      t.size() - 1);
    auto& v = m.frames.back()[b];
    if (!v.empty()) ThrowInputError(source, ":", n, ": bone '", t[0], "' given twice in a frame");
    for (size_t i = 0; i < dofs.size(); ++i) {
      double x = Number(t[i + 1], w);
      const bool rot = dofs[i] == AsfDof::kRx || dofs[i] == AsfDof::kRy || dofs[i] == AsfDof::kRz;
      if (rot && !degrees) x *= kDegPerRad;
      v.push_back(x);
    }
  }
  if (m.frames.empty()) ThrowInputError(source, ": no frames");
  return m;
}

AmcMotion ReadAmc(const std::filesystem::path& path, const AsfSkeleton& asf) {
  return ParseAmc(ReadText(path), path.string(), asf);
}

std::vector<Eigen::Vector3d> AsfBoneEndPositions(const AsfSkeleton& asf, const AmcFrame& frame) {
  MONOCAP_CHECK(frame.size() == asf.bones.size());
  std::vector<Eigen::Vector3d> end(asf.bones.size());
  std::vector<Eigen::Matrix3d> world(asf.bones.size());
  for (size_t i = 0; i < asf.bones.size(); ++i) {
    const AsfBone& b = asf.bones[i];
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    Eigen::Vector3d trans = Eigen::Vector3d::Zero();
    double extra_length = 0;
    const auto& v = frame[i];
    for (size_t k = 0; k < v.size() && k < b.dofs.size(); ++k) {
      switch (b.dofs[k]) {
        case AsfDof::kTx: trans.x() = v[k]; break;
        case AsfDof::kTy: trans.y() = v[k]; break;
        case AsfDof::kTz: trans.z() = v[k]; break;
        case AsfDof::kRx: m = AxisRotation('x', v[k]) * m; break;
        case AsfDof::kRy: m = AxisRotation('y', v[k]) * m; break;
        case AsfDof::kRz: m = AxisRotation('z', v[k]) * m; break;
        case AsfDof::kL: extra_length = v[k]; break;
      }
    }
    const Eigen::Matrix3d local = b.axis * m * b.axis.transpose();
    if (b.parent < 0) {
      world[i] = local;
      end[i] = asf.root_position + trans;
    } else {
      world[i] = world[b.parent] * local;
      end[i] = end[b.parent] + world[i] * (b.direction * (b.length + extra_length));
    }
  }
  for (auto& p : end) p *= asf.metres_per_unit;
  return end;
}

JointPositions AsfMappedJointPositions(const AsfSkeleton& asf, const AmcFrame& frame) {
  static const std::array<std::pair<int, const char*>, kNumJoints> kBones = {{
      {kPelvis, "root"},          {kChest, "lowerback"},      {kNeckBase, "thorax"},
      {kRightShoulder, "rclavicle"}, {kRightElbow, "rhumerus"}, {kRightWrist, "rradius"},
      {kLeftShoulder, "lclavicle"}, {kLeftElbow, "lhumerus"},  {kLeftWrist, "lradius"},
      {kRightHip, "rhipjoint"},   {kRightKnee, "rfemur"},     {kRightAnkle, "rtibia"},
      {kLeftHip, "lhipjoint"},    {kLeftKnee, "lfemur"},      {kLeftAnkle, "ltibia"},
      {kHead, "upperneck"},
  }};
  std::string missing;
  std::array<int, kNumJoints> index{};
  for (const auto& [j, name] : kBones) {
    index[j] = asf.FindBone(name);
    if (index[j] < 0) missing += std::string(missing.empty() ? "" : ", ") + name;
  }
  if (!missing.empty())
    ThrowInputError(asf.source, ": not a CMU skeleton, missing bones: ", missing);
  const auto ends = AsfBoneEndPositions(asf, frame);
  JointPositions out;
  for (int j = 0; j < kNumJoints; ++j) out[j] = ends[index[j]];
  return out;
}

}  // namespace monocap
