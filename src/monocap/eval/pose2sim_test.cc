#include "monocap/eval/pose2sim.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "monocap/io/poses_io.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

constexpr const char* kToml = R"([cam_01]
name = "cam_01"
size = [ 1088.0, 1920.0]
matrix = [ [ 1600.0, 0.0, 540.0], [ 0.0, 1610.0, 960.0], [ 0.0, 0.0, 1.0]]
distortions = [ 0.0, 0.0, 0.0, 0.0]
rotation = [ 0.0, 0.0, 0.0]
translation = [ 0.0, 0.0, 3.0]
fisheye = false

[cam_02]
name = "cam_02"
size = [ 640, 480]
matrix = [ [ 500, 0, 320], [ 0, 500, 240], [ 0, 0, 1]]
distortions = [ -0.1, 0.01, 0.001, 0.002]
rotation = [ 0.0, 1.5707963267948966, 0.0]
translation = [ 0.1, 0.2, 0.3]
fisheye = false

[metadata]
adjusted = false
error = 0.0
)";

// Markers of the 21-keypoint pose2sim body in TRC order.
const std::vector<std::string> kMarkers = {
    "RHip",  "RKnee", "RAnkle",    "RBigToe",   "RSmallToe", "RHeel",     "LHip",
    "LKnee", "LAnkle", "LBigToe",  "LSmallToe", "LHeel",     "Neck",      "Head",
    "Nose",  "RShoulder", "RElbow", "RWrist",   "LShoulder", "LElbow",    "LWrist"};

// A TRC with `frames` rows; marker m of frame f at (m, f, 0.5 m) / 10 (TRC axes).
std::string MakeTrc(int frames, const std::string& units = "m", bool hole = false) {
  std::string t = "PathFileType\t4\t(X/Y/Z)\ttest.trc\n";
  t += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\t"
       "OrigNumFrames\n";
  t += "60\t60\t" + std::to_string(frames) + "\t21\t" + units + "\t60\t0\t" +
       std::to_string(frames) + "\n";
  t += "Frame#\tTime";
  for (const auto& m : kMarkers) t += "\t" + m + "\t\t";
  t += "\n\t";
  for (size_t m = 0; m < kMarkers.size(); ++m) {
    const std::string n = std::to_string(m + 1);
    t += "\tX" + n + "\tY" + n + "\tZ" + n;
  }
  t += "\n\n";
  const double unit = units == "mm" ? 1000.0 : 1.0;
  for (int f = 0; f < frames; ++f) {
    t += std::to_string(f + 1) + "\t" + std::to_string((f + 1) / 60.0);
    for (size_t m = 0; m < kMarkers.size(); ++m) {
      if (hole && f == 1 && kMarkers[m] == "LWrist") {
        t += "\t\t\t";
        continue;
      }
      for (double v : {m / 10.0, f / 10.0, 0.05 * m})
        t += "\t" + std::to_string(v * unit);
    }
    t += "\n";
  }
  return t;
}

TEST(TomlQualisysTest, ParsesCamerasAndSkipsMetadata) {
  const auto cams = ParseQualisysToml(kToml, "calib.toml");
  ASSERT_EQ(cams.size(), 2u);
  EXPECT_EQ(cams[0].name, "cam_01");
  EXPECT_EQ(cams[0].width, 1088);
  EXPECT_EQ(cams[0].height, 1920);
  EXPECT_DOUBLE_EQ(cams[0].K(0, 0), 1600.0);
  EXPECT_DOUBLE_EQ(cams[0].K(1, 1), 1610.0);
  EXPECT_DOUBLE_EQ(cams[0].K(0, 2), 540.0);
  EXPECT_DOUBLE_EQ(cams[0].K(1, 2), 960.0);
  EXPECT_DOUBLE_EQ(cams[0].translation.z(), 3.0);
  // Integers read as numbers too.
  EXPECT_EQ(cams[1].width, 640);
  EXPECT_DOUBLE_EQ(cams[1].distortion[0], -0.1);
  EXPECT_DOUBLE_EQ(cams[1].distortion[3], 0.002);
  // Rodrigues: 90 degrees about Y maps world X to camera -Z.
  const Eigen::Vector3d c = cams[1].ToCamera(Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR(c.x(), 0.1, 1e-12);
  EXPECT_NEAR(c.z(), 0.3 - 1.0, 1e-12);
  EXPECT_EQ(&FindCamera(cams, "cam02", "calib.toml"), &cams[1]);
  EXPECT_EQ(&FindCamera(cams, "CAM_01", "calib.toml"), &cams[0]);
}

TEST(TomlQualisysTest, ProjectsLikeAPinholeWithoutDistortion) {
  const auto cams = ParseQualisysToml(kToml, "calib.toml");
  const auto px = cams[0].Project({Eigen::Vector3d(0.3, -0.6, 0.0)});
  ASSERT_EQ(px.size(), 1u);
  EXPECT_NEAR(px[0].x(), 540.0 + 1600.0 * 0.3 / 3.0, 1e-9);
  EXPECT_NEAR(px[0].y(), 960.0 - 1610.0 * 0.6 / 3.0, 1e-9);
}

TEST(TomlQualisysTest, ErrorsNameTheFileAndKey) {
  auto message = [](const std::string& text) {
    try {
      ParseQualisysToml(text, "bad.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("[cam_01\nmatrix = 3").find("bad.toml: line 1"), std::string::npos);
  EXPECT_NE(message("[metadata]\nerror = 0.0\n").find("no camera"), std::string::npos);
  std::string missing = kToml;
  missing.erase(missing.find("distortions"), missing.find("rotation") - missing.find("distortions"));
  EXPECT_NE(message(missing).find("cam_01.distortions"), std::string::npos);
  // A camera table without its matrix is named, not reported as no camera.
  std::string no_matrix = kToml;
  const size_t at = no_matrix.find("matrix");
  no_matrix.erase(at, no_matrix.find("]]", at) + 2 - at);
  EXPECT_NE(message(no_matrix).find("bad.toml: cam_01.matrix: missing; a camera table"),
            std::string::npos)
      << message(no_matrix);
  std::string short_matrix = kToml;
  short_matrix.replace(short_matrix.find("[ 0.0, 0.0, 1.0]]"), 17, "[ 0.0, 0.0]]");
  EXPECT_NE(message(short_matrix).find("expected 9 numbers, got 8"), std::string::npos);
  const auto cams = ParseQualisysToml(kToml, "calib.toml");
  try {
    FindCamera(cams, "cam09", "calib.toml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cam_01, cam_02"), std::string::npos) << e.what();
  }
}

TEST(TrcTest, ParsesHeaderMarkersAndFrames) {
  const TrcFile trc = ParseTrc(MakeTrc(3), "test.trc");
  EXPECT_DOUBLE_EQ(trc.data_rate, 60.0);
  EXPECT_EQ(trc.units, "m");
  ASSERT_EQ(trc.marker_names.size(), 21u);
  EXPECT_EQ(trc.marker_names.front(), "RHip");
  EXPECT_EQ(trc.marker_names.back(), "LWrist");
  EXPECT_EQ(trc.MarkerIndex("Head"), 13);
  EXPECT_EQ(trc.MarkerIndex("Tail"), -1);
  ASSERT_EQ(trc.frames.size(), 3u);
  EXPECT_EQ(trc.frames[2].number, 3);
  EXPECT_NEAR(trc.frames[2].time, 0.05, 1e-6);
  EXPECT_NEAR(trc.frames[2].markers[13].x(), 1.3, 1e-6);
  EXPECT_NEAR(trc.frames[2].markers[13].y(), 0.2, 1e-6);
  EXPECT_NEAR(trc.frames[2].markers[13].z(), 0.65, 1e-6);
}

TEST(TrcTest, MillimetresAndMissingCells) {
  const TrcFile trc = ParseTrc(MakeTrc(3, "mm", /*hole=*/true), "test.trc");
  EXPECT_NEAR(trc.frames[1].markers[13].x(), 1.3, 1e-6);  // converted to metres
  EXPECT_FALSE(trc.frames[1].markers[20].allFinite());    // LWrist missing in frame 2
  EXPECT_TRUE(trc.frames[2].markers[20].allFinite());
  try {
    JointsFromPose2simFrame(trc, 1, "test.trc");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2: marker LWrist is missing"), std::string::npos)
        << e.what();
  }
}

TEST(TrcTest, MalformedFilesAreInputErrors) {
  EXPECT_THROW(ParseTrc("hello\n", "x.trc"), InputError);
  std::string wrong_count = MakeTrc(2);
  wrong_count.replace(wrong_count.find("\t21\t"), 4, "\t20\t");
  EXPECT_THROW(ParseTrc(wrong_count, "x.trc"), InputError);
  std::string bad_frame = MakeTrc(2);
  bad_frame.replace(bad_frame.rfind("\n2\t"), 3, "\nx\t");
  try {
    ParseTrc(bad_frame, "x.trc");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.trc: line 8: expected a frame number"),
              std::string::npos)
        << e.what();
  }
}

TEST(TrcTest, JointMappingAndAxes) {
  const TrcFile trc = ParseTrc(MakeTrc(2), "test.trc");
  const JointPositions j = JointsFromPose2simFrame(trc, 1, "test.trc");
  auto world = [&](const char* name) {
    return TrcToWorld(trc.frames[1].markers[trc.MarkerIndex(name)]);
  };
  // world = (Z, X, Y) of the TRC.
  EXPECT_NEAR(world("Head").x(), 0.65, 1e-9);
  EXPECT_NEAR(world("Head").y(), 1.3, 1e-9);
  EXPECT_NEAR(world("Head").z(), 0.1, 1e-9);
  EXPECT_TRUE(j[kHead].isApprox(world("Head")));
  EXPECT_TRUE(j[kNeckBase].isApprox(world("Neck")));
  EXPECT_TRUE(j[kLeftWrist].isApprox(world("LWrist")));
  EXPECT_TRUE(j[kRightKnee].isApprox(world("RKnee")));
  const Eigen::Vector3d pelvis = 0.5 * (world("RHip") + world("LHip"));
  EXPECT_TRUE(j[kPelvis].isApprox(pelvis));
  EXPECT_TRUE(j[kChest].isApprox(pelvis + 20.0 / 54.0 * (world("Neck") - pelvis)));
}

TEST(Pose2simTest, HeightIsHeadToFartherAnkle) {
  ImagePoints p;
  p.fill(Eigen::Vector2d::Zero());
  p[kHead] = {100, 100};
  p[kRightAnkle] = {100, 800};
  p[kLeftAnkle] = {130, 840};
  EXPECT_NEAR(PersonHeightPx(p), std::hypot(30.0, 740.0), 1e-9);
}

// A pose2sim folder with kToml's calibration and the given TRC files (name,
// frames) under pose-3d/; the options for its cam01 at 1080x1920.
fs::path MakePose2simFolder(const std::vector<std::pair<std::string, int>>& trcs) {
  const fs::path dir = testing::MakeTempDir("monocap-pose2sim");
  fs::create_directories(dir / "calibration");
  fs::create_directories(dir / "pose-3d");
  std::ofstream(dir / "calibration" / "Calib_qualisys.toml") << kToml;
  for (const auto& [name, frames] : trcs) std::ofstream(dir / "pose-3d" / name) << MakeTrc(frames);
  return dir;
}

Pose2simTruthOptions Cam01Options() {
  Pose2simTruthOptions o;
  o.camera = "cam01";
  o.image_width = 1080;
  o.image_height = 1920;
  return o;
}

// The InputError's message of `run`, or "" when it throws none.
template <typename F>
std::string InputErrorOf(F&& run) {
  try {
    run();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TrcTest, NumFramesMustAgreeWithTheRows) {
  std::string text = MakeTrc(3);
  const size_t header = text.find('\n', text.find('\n') + 1) + 1;  // line 3
  const size_t tab = text.find('\t', text.find('\t', header) + 1) + 1;  // NumFrames, 3rd cell
  text.replace(tab, text.find('\t', tab) - tab, "50");
  const std::string e = InputErrorOf([&] { ParseTrc(text, "x.trc"); });
  EXPECT_NE(e.find("x.trc: line 3: NumFrames is 50 but the file has 3"), std::string::npos) << e;
}

TEST(Pose2simTest, SeveralUnfilteredTrcFilesAreNotGuessedBetween) {
  const fs::path dir = MakePose2simFolder({{"a.trc", 4}, {"b.trc", 4}});
  Pose2simTruthOptions o = Cam01Options();
  const std::string e = InputErrorOf([&] { MakePose2simTruth(dir, o); });
  EXPECT_NE(e.find("2 unfiltered *.trc files (a.trc, b.trc); give the one to use with --trc"),
            std::string::npos)
      << e;
  o.trc = "pose-3d/b.trc";
  EXPECT_EQ(MakePose2simTruth(dir, o).trc_path.filename(), "b.trc");
  fs::remove_all(dir);
}

TEST(Pose2simTest, SyntheticFolderEndToEnd) {
  const fs::path dir = MakePose2simFolder({{"a.trc", 4}, {"a_filt_butterworth.trc", 2}});
  const Pose2simTruth t = MakePose2simTruth(dir, Cam01Options());
  EXPECT_EQ(t.trc_path.filename(), "a.trc");  // the unfiltered one
  ASSERT_EQ(t.frame_indices.size(), 4u);
  EXPECT_EQ(t.frame_indices.front(), 0);
  EXPECT_EQ(t.frame_indices.back(), 3);
  // Identity rotation, t = (0, 0, 3): camera = world + t.
  const Eigen::Vector3d head = TrcToWorld(Eigen::Vector3d(1.3, 0.2, 0.65));
  EXPECT_TRUE(t.camera_points[2][kHead].isApprox(head + Eigen::Vector3d(0, 0, 3)));
  EXPECT_NEAR(t.image_points[2][kHead].x(), 540 + 1600 * head.x() / (head.z() + 3), 1e-6);
  ASSERT_FALSE(t.notes.empty());
  EXPECT_NE(t.notes.front().find("1088x1920"), std::string::npos);
  const InitFile init = t.Init();
  EXPECT_EQ(init.width, 1080);
  EXPECT_TRUE(init.joints[kHead].isApprox(t.image_points[0][kHead]));
  const LiftResult r = t.AsLiftResult();
  ASSERT_EQ(r.frames.size(), 4u);
  EXPECT_NEAR(r.frames[1].joints[kHead].scale, t.camera_points[1][kHead].z() / 1600.0, 1e-12);
  EXPECT_TRUE(t.skeleton.IsMetric());
  fs::remove_all(dir);
}

// The video's size must be the calibrated one, or up to 15 px less a side
// (an encoder's padding, as cam01's 1080 for a calibrated 1088).
TEST(Pose2simTest, ImageSizeOtherThanTheCalibrationsIsAnError) {
  const fs::path dir = testing::MakeTempDir("monocap-pose2sim-size");
  fs::create_directories(dir / "calibration");
  fs::create_directories(dir / "pose-3d");
  std::ofstream(dir / "calibration" / "Calib_qualisys.toml") << kToml;
  std::ofstream(dir / "pose-3d" / "a.trc") << MakeTrc(2);
  auto error = [&](int width, int height) {
    Pose2simTruthOptions o;
    o.image_width = width;
    o.image_height = height;
    try {
      MakePose2simTruth(dir, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error(1073, 1920), "accepted");
  EXPECT_EQ(error(1088, 1905), "accepted");
  const std::string calib = (dir / "calibration" / "Calib_qualisys.toml").string();
  EXPECT_EQ(error(1072, 1920),
            "pose2sim truth (image size given): the video's size 1072x1920 does not match the "
            "size 1088x1920 that " + calib + " gives camera cam_01; expected the calibrated size "
            "(or up to 15 px less a side: an encoder's padding to 16-pixel blocks)");
  EXPECT_NE(error(1920, 1088).find("size 1920x1088 does not match the size 1088x1920"),
            std::string::npos);
  EXPECT_NE(error(1096, 1920).find("1096x1920 does not match"), std::string::npos);
  fs::remove_all(dir);
}

// The real recording: frame 0 of cam01 reprojects inside the image and the
// person is about 743 px tall (the tracking issue's figure).
TEST(Pose2simTest, RealCam01FrameZero) {
  const fs::path shared = testing::SharedDataDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/data is absent (a user's clone has none)";
  const fs::path data = shared / "video" / "pose2sim";
  if (!fs::is_directory(data)) GTEST_SKIP() << data << " is absent";
  Pose2simTruthOptions o;
  o.camera = "cam_01";  // the calibration's spelling finds videos/cam01.mp4 too
  const Pose2simTruth t = MakePose2simTruth(data, o);
  EXPECT_EQ(t.video_path.filename(), "cam01.mp4");
  EXPECT_EQ(t.image_width, 1080);
  EXPECT_EQ(t.image_height, 1920);
  ASSERT_EQ(t.image_points.size(), 100u);
  EXPECT_EQ(t.frame_indices.front(), 0);
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d p = t.image_points[0][j];
    EXPECT_GE(p.x(), 0) << JointName(j);
    EXPECT_GE(p.y(), 0) << JointName(j);
    EXPECT_LT(p.x(), t.image_width) << JointName(j);
    EXPECT_LT(p.y(), t.image_height) << JointName(j);
    EXPECT_GT(t.camera_points[0][j].z(), 1.0) << JointName(j);
  }
  EXPECT_NEAR(t.height_px_first, 743.0, 74.3);
  // Sanity of the 3D: a plausible adult (head-to-ankle 1.4-1.9 m in frame 0).
  const double h3 = std::max((t.camera_points[0][kHead] - t.camera_points[0][kLeftAnkle]).norm(),
                             (t.camera_points[0][kHead] - t.camera_points[0][kRightAnkle]).norm());
  EXPECT_GT(h3, 1.4);
  EXPECT_LT(h3, 1.9);
}

}  // namespace
}  // namespace monocap
