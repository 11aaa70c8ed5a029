#include "monocap/eval/pose2sim.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <toml++/toml.h>

#include "monocap/eval/virtual_camera.h"
#include "monocap/io/atomic_file.h"
#include "monocap/util/error.h"
#include "monocap/video/video_source.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A file on disk (ReadTextFile: not a pipe or a device, which would block
// or never end), named as the `what` it should be.
std::string ReadText(const fs::path& path, const char* what) {
  try {
    return ReadTextFile(path);
  } catch (const InputError& e) {
    ThrowInputError(e.what(), " (expected the ", what, ")");
  }
}

// ---------------------------------------------------------------------------
// TOML

std::vector<double> NumberArray(const toml::table& table, const char* key,
                                const std::string& place, size_t expected) {
  const toml::array* array = table.get_as<toml::array>(key);
  if (array == nullptr)
    ThrowInputError(place, ".", key, ": missing or not an array; expected ", expected,
                    " numbers");
  std::vector<double> out;
  for (const toml::node& node : *array) {
    if (const toml::array* row = node.as_array()) {  // nested (the matrix)
      for (const toml::node& cell : *row) {
        const auto v = cell.value<double>();
        if (!v || !std::isfinite(*v))
          ThrowInputError(place, ".", key, ": expected finite numbers");
        out.push_back(*v);
      }
      continue;
    }
    const auto v = node.value<double>();
    if (!v || !std::isfinite(*v)) ThrowInputError(place, ".", key, ": expected finite numbers");
    out.push_back(*v);
  }
  if (out.size() != expected)
    ThrowInputError(place, ".", key, ": expected ", expected, " numbers, got ", out.size());
  return out;
}

std::string Normalised(std::string_view name) {
  std::string out;
  for (char c : name)
    if (c != '_' && c != '-' && c != ' ')
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// ---------------------------------------------------------------------------
// TRC

std::vector<std::string_view> SplitTabs(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t tab = line.find('\t', start);
    if (tab == std::string_view::npos) {
      out.push_back(line.substr(start));
      return out;
    }
    out.push_back(line.substr(start, tab - start));
    start = tab + 1;
  }
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// A finite number, or NaN for an empty / non-numeric cell.
double Cell(std::string_view cell) {
  cell = Trim(cell);
  if (cell.empty()) return kNaN;
  double v = kNaN;
  const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (r.ec != std::errc() || r.ptr != cell.data() + cell.size() || !std::isfinite(v)) return kNaN;
  return v;
}

std::vector<std::string> Lines(std::string_view text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    if (end == text.size()) break;
    start = end + 1;
  }
  return lines;
}

Eigen::Vector3d Marker(const TrcFile& trc, size_t frame, const char* name,
                       const std::string& source) {
  const int m = trc.MarkerIndex(name);
  if (m < 0) ThrowInputError(source, ": marker ", name, " is not in the TRC header");
  const Eigen::Vector3d& p = trc.frames[frame].markers[m];
  if (!p.allFinite())
    ThrowInputError(source, ": frame ", trc.frames[frame].number, ": marker ", name,
                    " is missing");
  return TrcToWorld(p);
}

fs::path DefaultTrc(const fs::path& data_dir) {
  const fs::path dir = data_dir / "pose-3d";
  std::error_code ec;
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const fs::path& p = entry.path();
    if (p.extension() == ".trc" && p.filename().string().find("filt") == std::string::npos)
      found.push_back(p);
  }
  if (ec) ThrowInputError(dir.string(), ": cannot list the folder (", ec.message(), ")");
  if (found.empty()) ThrowInputError(dir.string(), ": no unfiltered *.trc file");
  std::sort(found.begin(), found.end());
  // Which of several is the truth is the user's choice, not the first name's.
  if (found.size() > 1) {
    std::string names;
    for (const fs::path& p : found) names += (names.empty() ? "" : ", ") + p.filename().string();
    ThrowInputError(dir.string(), ": ", found.size(), " unfiltered *.trc files (", names,
                    "); give the one to use with --trc");
  }
  return found.front();
}

// Frames of the video up to its last decodable one (an undecodable frame
// before it keeps its number, so it counts): the last frame number + 1.
int CountPose2simVideoFrames(VideoSource& video) {
  VideoFrame frame;
  int count = 0;
  while (video.Next(&frame)) count = frame.index + 1;
  return count;
}

// A calibrated side may exceed the video's by less than this (codec padding).
constexpr int kPose2simMaxPaddingPx = 16;

}  // namespace

// ---------------------------------------------------------------------------

Eigen::Matrix3d CalibratedCamera::RotationMatrix() const {
  cv::Mat r;
  cv::Rodrigues(cv::Vec3d(rotation.x(), rotation.y(), rotation.z()), r);
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = r.at<double>(i, j);
  return out;
}

Eigen::Vector3d CalibratedCamera::ToCamera(const Eigen::Vector3d& world) const {
  return RotationMatrix() * world + translation;
}

std::vector<Eigen::Vector2d> CalibratedCamera::Project(
    const std::vector<Eigen::Vector3d>& world) const {
  if (world.empty()) return {};
  std::vector<cv::Point3d> points;
  for (const auto& p : world) points.emplace_back(p.x(), p.y(), p.z());
  cv::Matx33d k;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) k(i, j) = K(i, j);
  const cv::Vec4d dist(distortion[0], distortion[1], distortion[2], distortion[3]);
  std::vector<cv::Point2d> image;
  cv::projectPoints(points, cv::Vec3d(rotation.x(), rotation.y(), rotation.z()),
                    cv::Vec3d(translation.x(), translation.y(), translation.z()), k, dist, image);
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : image) out.emplace_back(p.x, p.y);
  return out;
}

std::vector<CalibratedCamera> ParseQualisysToml(std::string_view text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    ThrowInputError(source, ": line ", where.line, ", column ", where.column,
                    ": invalid TOML: ", e.description());
  }
  std::vector<CalibratedCamera> cameras;
  for (const auto& [key, node] : root) {
    const toml::table* table = node.as_table();
    if (table == nullptr) continue;
    const std::string place = StrCat(source, ": ", key.str());
    if (!table->contains("matrix")) {
      // Another table ([metadata]) is no camera; one with a camera's other
      // keys is a camera without its intrinsics.
      for (const char* k : {"size", "distortions", "rotation", "translation"})
        if (table->contains(k))
          ThrowInputError(place, ".matrix: missing; a camera table (it has \"", k,
                          "\") needs its 3x3 intrinsic matrix");
      continue;
    }
    CalibratedCamera c;
    c.name = std::string(key.str());
    const auto m = NumberArray(*table, "matrix", place, 9);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) c.K(i, j) = m[3 * i + j];
    if (!(c.K(0, 0) > 0 && c.K(1, 1) > 0))
      ThrowInputError(place, ".matrix: focal lengths must be positive, got ", c.K(0, 0), " and ",
                      c.K(1, 1));
    const auto d = NumberArray(*table, "distortions", place, 4);
    std::copy(d.begin(), d.end(), c.distortion.begin());
    const auto r = NumberArray(*table, "rotation", place, 3);
    c.rotation = {r[0], r[1], r[2]};
    const auto t = NumberArray(*table, "translation", place, 3);
    c.translation = {t[0], t[1], t[2]};
    const auto s = NumberArray(*table, "size", place, 2);
    if (!(s[0] >= 1 && s[1] >= 1))
      ThrowInputError(place, ".size: expected [W, H] of positive numbers");
    c.width = static_cast<int>(std::lround(s[0]));
    c.height = static_cast<int>(std::lround(s[1]));
    if (const auto fisheye = table->get_as<bool>("fisheye"); fisheye && fisheye->get())
      ThrowInputError(place, ".fisheye: fisheye cameras are not supported");
    cameras.push_back(std::move(c));
  }
  if (cameras.empty())
    ThrowInputError(source, ": no camera table (a table with \"matrix\") in the calibration");
  return cameras;
}

std::vector<CalibratedCamera> ReadQualisysToml(const fs::path& path) {
  return ParseQualisysToml(ReadText(path, "calibration"), path.string());
}

const CalibratedCamera& FindCamera(const std::vector<CalibratedCamera>& cameras,
                                   const std::string& name, const std::string& source) {
  std::string names;
  for (const auto& c : cameras) {
    if (Normalised(c.name) == Normalised(name)) return c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  ThrowInputError(source, ": no camera \"", name, "\"; the calibration has ", names);
}

int TrcFile::MarkerIndex(std::string_view name) const {
  for (size_t i = 0; i < marker_names.size(); ++i)
    if (marker_names[i] == name) return static_cast<int>(i);
  return -1;
}

TrcFile ParseTrc(std::string_view text, const std::string& source) {
  const std::vector<std::string> lines = Lines(text);
  if (lines.size() < 5 || lines[0].rfind("PathFileType", 0) != 0)
    ThrowInputError(source, ": line 1: not an OpenSim TRC file (expected \"PathFileType\" and "
                    "at least 5 header lines)");
  TrcFile trc;
  const auto keys = SplitTabs(lines[1]);
  const auto values = SplitTabs(lines[2]);
  std::map<std::string, std::string> header;
  for (size_t i = 0; i < keys.size() && i < values.size(); ++i)
    header[std::string(Trim(keys[i]))] = std::string(Trim(values[i]));
  auto number = [&](const char* key) {
    const auto it = header.find(key);
    if (it == header.end()) ThrowInputError(source, ": line 2: header key ", key, " missing");
    const double v = Cell(it->second);
    if (!std::isfinite(v))
      ThrowInputError(source, ": line 3: ", key, ": expected a number, got \"", it->second, "\"");
    return v;
  };
  trc.data_rate = number("DataRate");
  if (!(trc.data_rate > 0))
    ThrowInputError(source, ": line 3: DataRate must be positive, got ", trc.data_rate);
  const int num_markers = static_cast<int>(number("NumMarkers"));
  const auto units = header.find("Units");
  trc.units = units == header.end() ? "m" : units->second;
  double to_metres = 1.0;
  if (trc.units == "mm") to_metres = 1e-3;
  else if (trc.units == "cm") to_metres = 1e-2;
  else if (trc.units != "m")
    ThrowInputError(source, ": line 3: Units: expected m, cm or mm, got \"", trc.units, "\"");

  const auto names = SplitTabs(lines[3]);
  if (names.size() < 2 || Trim(names[0]) != "Frame#")
    ThrowInputError(source, ": line 4: expected \"Frame#\\tTime\\t<markers>\"");
  for (size_t i = 2; i < names.size(); ++i)
    if (const auto n = Trim(names[i]); !n.empty()) trc.marker_names.emplace_back(n);
  if (static_cast<int>(trc.marker_names.size()) != num_markers)
    ThrowInputError(source, ": line 4: ", trc.marker_names.size(),
                    " marker names but NumMarkers says ", num_markers);

  for (size_t l = 4; l < lines.size(); ++l) {
    const auto cells = SplitTabs(lines[l]);
    const std::string_view first = Trim(cells[0]);
    if (first.empty() && Trim(lines[l]).empty()) continue;     // blank line
    if (l == 4 && first.empty()) continue;                      // X1 Y1 Z1 ...
    int number_value = 0;
    const auto r = std::from_chars(first.data(), first.data() + first.size(), number_value);
    if (r.ec != std::errc() || r.ptr != first.data() + first.size())
      ThrowInputError(source, ": line ", l + 1, ": expected a frame number, got \"", first, "\"");
    TrcFrame frame;
    frame.number = number_value;
    frame.time = cells.size() > 1 ? Cell(cells[1]) : kNaN;
    frame.markers.assign(trc.marker_names.size(), Eigen::Vector3d::Constant(kNaN));
    for (size_t m = 0; m < trc.marker_names.size(); ++m) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) {
        const size_t c = 2 + 3 * m + a;
        p[a] = c < cells.size() ? Cell(cells[c]) * to_metres : kNaN;
      }
      if (p.allFinite()) frame.markers[m] = p;
    }
    if (!trc.frames.empty() && frame.number <= trc.frames.back().number)
      ThrowInputError(source, ": line ", l + 1, ": frame ", frame.number,
                      " does not follow frame ", trc.frames.back().number);
    trc.frames.push_back(std::move(frame));
  }
  if (trc.frames.empty()) ThrowInputError(source, ": no frames");
  // A header that contradicts the rows: a truncated file, or rows of another.
  if (const auto n = header.find("NumFrames"); n != header.end()) {
    const double frames = Cell(n->second);
    if (std::isfinite(frames) && frames != static_cast<double>(trc.frames.size()))
      ThrowInputError(source, ": line 3: NumFrames is ", n->second, " but the file has ",
                      trc.frames.size(), " frame rows; expected them to agree (a truncated "
                      "file?)");
  }
  return trc;
}

TrcFile ReadTrc(const fs::path& path) { return ParseTrc(ReadText(path, "TRC file"), path.string()); }

JointPositions JointsFromPose2simFrame(const TrcFile& trc, size_t frame, const std::string& source) {
  MONOCAP_CHECK(frame < trc.frames.size());
  auto m = [&](const char* name) { return Marker(trc, frame, name, source); };
  JointPositions j;
  j[kRightHip] = m("RHip");
  j[kLeftHip] = m("LHip");
  j[kPelvis] = 0.5 * (j[kRightHip] + j[kLeftHip]);
  j[kNeckBase] = m("Neck");
  j[kChest] = j[kPelvis] + (20.0 / 54.0) * (j[kNeckBase] - j[kPelvis]);
  j[kHead] = m("Head");
  j[kRightShoulder] = m("RShoulder");
  j[kRightElbow] = m("RElbow");
  j[kRightWrist] = m("RWrist");
  j[kLeftShoulder] = m("LShoulder");
  j[kLeftElbow] = m("LElbow");
  j[kLeftWrist] = m("LWrist");
  j[kRightKnee] = m("RKnee");
  j[kRightAnkle] = m("RAnkle");
  j[kLeftKnee] = m("LKnee");
  j[kLeftAnkle] = m("LAnkle");
  return j;
}

double PersonHeightPx(const ImagePoints& joints) {
  return std::max((joints[kHead] - joints[kRightAnkle]).norm(),
                  (joints[kHead] - joints[kLeftAnkle]).norm());
}

std::string Pose2simTruthOptions::Check() const {
  if (camera.empty()) return "camera name is empty";
  if ((image_width > 0) != (image_height > 0) || image_width < 0 || image_height < 0)
    return "image size: give both width and height (positive), or neither";
  return "";
}

Pose2simTruth MakePose2simTruth(const fs::path& data_dir, const Pose2simTruthOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("pose2sim truth: ", e);
  Pose2simTruth out;
  const fs::path calib_path = data_dir / "calibration" / "Calib_qualisys.toml";
  const auto cameras = ReadQualisysToml(calib_path);
  out.calibration = FindCamera(cameras, options.camera, calib_path.string());
  out.trc_path = options.trc.empty() ? DefaultTrc(data_dir) : data_dir / options.trc;
  const TrcFile trc = ReadTrc(out.trc_path);
  out.fps = trc.data_rate;

  // The video: its size (and that it exists).
  // videos/cam01.mp4 for the calibration's cam_01 (whatever spelling was asked for).
  out.video_path = data_dir / "videos" / (Normalised(out.calibration.name) + ".mp4");
  int video_frames = -1;  // as decoded; -1: the video is not read (size given)
  if (options.image_width > 0) {
    out.image_width = options.image_width;
    out.image_height = options.image_height;
  } else {
    const auto video = VideoSource::Open(out.video_path);
    out.image_width = video->width();
    out.image_height = video->height();
    video_frames = CountPose2simVideoFrames(*video);
  }
  const CalibratedCamera& cam = out.calibration;
  const std::string video_name =
      video_frames < 0 ? std::string("pose2sim truth (image size given)") : out.video_path.string();
  // The calibration was made at the video's size; an encoder may pad each side
  // to a multiple of 16 (cam01 of the demo: 1080 wide, 1088 calibrated), which
  // leaves K's pixels where they are. Any other difference is another camera
  // or a resized video, whose reprojection would be wrong.
  auto padded = [](int calibrated, int video) {
    return calibrated >= video && calibrated - video < kPose2simMaxPaddingPx;
  };
  if (!padded(cam.width, out.image_width) || !padded(cam.height, out.image_height))
    ThrowInputError(video_name, ": the video's size ", out.image_width, "x", out.image_height,
                    " does not match the size ", cam.width, "x", cam.height, " that ",
                    calib_path.string(), " gives camera ", cam.name,
                    "; expected the calibrated size (or up to ", kPose2simMaxPaddingPx - 1,
                    " px less a side: an encoder's padding to 16-pixel blocks)");
  if (cam.width != out.image_width || cam.height != out.image_height)
    out.notes.push_back(StrCat("calibrated size ", cam.width, "x", cam.height, " differs from the video's ",
                               out.image_width, "x", out.image_height,
                               "; K is used as given (principal point in pixels)"));
  // TRC frame n is video frame n - 1: one truth frame per video frame.
  if (video_frames >= 0 && video_frames != static_cast<int>(trc.frames.size()))
    ThrowInputError(out.video_path.string(), ": the video has ", video_frames, " frame",
                    video_frames == 1 ? "" : "s", " but ", out.trc_path.string(), " has ",
                    trc.frames.size(), "; expected the same number of frames (TRC frame n is ",
                    "video frame n - 1)");

  const Eigen::Matrix3d R = cam.RotationMatrix();
  for (size_t f = 0; f < trc.frames.size(); ++f) {
    const JointPositions world = JointsFromPose2simFrame(trc, f, out.trc_path.string());
    JointPositions camera;
    std::vector<Eigen::Vector3d> points(world.begin(), world.end());
    for (int j = 0; j < kNumJoints; ++j) {
      camera[j] = R * world[j] + cam.translation;
      if (!(camera[j].z() > 0))
        ThrowInputError(out.trc_path.string(), ": frame ", trc.frames[f].number, ": joint ",
                        JointName(j), " is behind camera ", cam.name);
    }
    const auto image = cam.Project(points);
    ImagePoints ip;
    for (int j = 0; j < kNumJoints; ++j) {
      ip[j] = image[j];
      if (f == 0 && (ip[j].x() < 0 || ip[j].y() < 0 || ip[j].x() > out.image_width - 1 ||
                     ip[j].y() > out.image_height - 1))
        out.notes.push_back(StrCat("frame 0: joint ", JointName(j), " at (", ip[j].x(), ", ",
                                   ip[j].y(), ") is outside the ", out.image_width, "x",
                                   out.image_height, " image"));
    }
    out.frame_indices.push_back(trc.frames[f].number - 1);
    out.camera_points.push_back(camera);
    out.image_points.push_back(ip);
    out.height_px_max = std::max(out.height_px_max, PersonHeightPx(ip));
  }
  if (out.frame_indices.front() < 0)
    ThrowInputError(out.trc_path.string(), ": frame numbers must start at 1 (got ",
                    trc.frames.front().number, ")");
  out.height_px_first = PersonHeightPx(out.image_points.front());
  // A person a few pixels tall (a camera far away, markers in millimetres
  // read as metres) cannot be marked or tracked.
  constexpr double kMinPersonPx = 16;
  if (!(out.height_px_first >= kMinPersonPx))
    ThrowInputError(out.trc_path.string(), ": the person is ", out.height_px_first,
                    " px tall in the first frame through camera ", out.calibration.name,
                    "; expected at least ", kMinPersonPx,
                    " px (check the calibration's translation and the markers' units)");
  out.skeleton = MeanSegmentLengths(out.camera_points, out.trc_path.string());
  return out;
}

InitFile Pose2simTruth::Init() const {
  MONOCAP_CHECK(!image_points.empty());
  InitFile init;
  init.width = image_width;
  init.height = image_height;
  init.frame = frame_indices.front();
  init.joints = image_points.front();
  return init;
}

Camera Pose2simTruth::PinholeCamera() const {
  Camera c;
  c.width = image_width;
  c.height = image_height;
  c.cx = calibration.K(0, 2);
  c.cy = calibration.K(1, 2);
  c.k = 1.0 / calibration.K(0, 0);
  return c;
}

LiftResult Pose2simTruth::AsLiftResult() const {
  const Camera camera = PinholeCamera();
  LiftResult result;
  for (size_t i = 0; i < image_points.size(); ++i) {
    LiftedFrame f;
    f.index = frame_indices[i];
    for (int j = 0; j < kNumJoints; ++j) {
      JointEstimate& e = f.joints[j];
      e.valid = true;
      e.image = image_points[i][j];
      e.camera = camera_points[i][j];
      e.scale = camera.ScaleAtDepth(e.camera.z());
      const int p = ParentJoint(j);
      e.dz = p < 0 ? 0.0 : e.camera.z() - camera_points[i][p].z();
      e.sign = p < 0 ? 0 : (e.dz > 0 ? 1 : -1);
      e.rule = p < 0 ? "root" : "truth";
    }
    f.root_scale = f.joints[kPelvis].scale;
    f.angles = InverseKinematics(f.Positions());
    result.frames.push_back(f);
  }
  result.summary.frames = static_cast<int>(result.frames.size());
  if (!result.frames.empty()) result.summary.root_scale_first = result.frames.front().root_scale;
  return result;
}

}  // namespace monocap
