#include "monocap/render/synth.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "monocap/eval/synthetic_motion.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/io/init_io.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/util/error.h"
#include "monocap/video/video_source.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

bool ShirtFamily(const cv::Vec3b& bgr) {
  cv::Mat one(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), hsv;
  cv::cvtColor(one, hsv, cv::COLOR_BGR2HSV);
  const cv::Vec3b h = hsv.at<cv::Vec3b>(0, 0);
  return (h[0] <= 12 || h[0] >= 150) && h[1] >= 70 && h[2] >= 40;
}

double ShirtFractionAround(const cv::Mat& image, const Eigen::Vector2d& p, int half) {
  const int cx = static_cast<int>(std::lround(p.x())), cy = static_cast<int>(std::lround(p.y()));
  int yes = 0, all = 0;
  for (int y = cy - half; y <= cy + half; ++y)
    for (int x = cx - half; x <= cx + half; ++x, ++all) yes += ShirtFamily(image.at<cv::Vec3b>(y, x));
  return static_cast<double>(yes) / all;
}

TEST(SynthTest, SpiralVideoInitAndTruthAgree) {
  const fs::path dir = testing::MakeTempDir("monocap-synth");
  SynthOptions o;
  o.spiral = true;
  o.frames = 10;
  o.lead_in_frames = 3;
  std::vector<int> done;
  const SynthResult result = Synthesize(o, dir, [&](int d, int total) {
    done.push_back(d);
    EXPECT_EQ(total, 10);
  });
  EXPECT_EQ(done, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10})) << "progress after each frame";
  EXPECT_EQ(result.frames, 10);
  EXPECT_NE(result.Summary().find("rendered 10 frames"), std::string::npos) << result.Summary();
  for (const char* name : {"video.mp4", "init.json", "truth.json", "keypoints.json", "skeleton.json"})
    EXPECT_TRUE(fs::exists(dir / name)) << name;

  auto video = VideoSource::Open(dir / "video.mp4");
  EXPECT_EQ(video->width(), 640);
  EXPECT_EQ(video->height(), 480);
  EXPECT_NEAR(video->fps(), 30.0, 0.01);
  std::vector<cv::Mat> frames;
  VideoFrame frame;
  while (video->Next(&frame)) frames.push_back(frame.image.clone());
  EXPECT_EQ(frames.size(), 10u);
  EXPECT_TRUE(video->report().skipped_frames.empty());

  const InitFile init = ReadInitFile(dir / "init.json");
  const PosesFile truth = ReadPosesJson(dir / "truth.json");
  ASSERT_EQ(truth.frames.size(), 10u);
  EXPECT_EQ(init.width, 640);
  EXPECT_EQ(init.height, 480);
  EXPECT_EQ(init.frame, truth.frames[0].index);
  for (int j = 0; j < kNumJoints; ++j) {
    ASSERT_TRUE(truth.frames[0].joints[j].valid);
    EXPECT_NEAR((init.joints[j] - truth.frames[0].joints[j].image).norm(), 0.0, 1e-9) << JointName(j);
  }
  for (int s = 0; s < kNumSegments; ++s) {
    ASSERT_TRUE(init.widths[s].has_value()) << SegmentName(s);
    EXPECT_GT(*init.widths[s], 5.0);
  }
  const KeypointSequence keypoints = ReadKeypoints(dir / "keypoints.json");
  ASSERT_EQ(keypoints.frames.size(), 10u);
  EXPECT_NEAR((keypoints.frames[4].joints[kLeftWrist]->px - truth.frames[4].joints[kLeftWrist].image).norm(),
              0.0, 1e-9);

  // Frame 0: the shirt at the torso joints, not in the background.
  const cv::Mat& first = frames.front();
  const Eigen::Vector2d mid_torso =
      0.5 * (init.joints[kChest] + init.joints[kNeckBase]);
  EXPECT_GT(ShirtFractionAround(first, init.joints[kChest] + Eigen::Vector2d(0, -8), 4), 0.5);
  EXPECT_GT(ShirtFractionAround(first, mid_torso, 4), 0.5);
  for (const cv::Point far : {cv::Point(8, 472), cv::Point(632, 472), cv::Point(10, 300),
                              cv::Point(630, 300)})
    EXPECT_FALSE(ShirtFamily(first.at<cv::Vec3b>(far))) << far;
  fs::remove_all(dir);
}

// The spiral (`frames` frames, a 10-frame lead-in of its own) from frame
// `from` on, each frame changed by `change`: a motion already under way.
GroundTruthMotion SpiralFrom(int frames, size_t from, const std::string& source,
                             const std::function<JointPositions(const JointPositions&)>& change) {
  ArmSpiralOptions so;
  so.frames = frames;
  so.lead_in_frames = 10;
  const GroundTruthMotion spiral = MakeArmSpiralMotion(so);
  GroundTruthMotion m;
  m.fps = spiral.fps;
  m.source = source;
  for (size_t i = from; i < spiral.world.size(); ++i) m.world.push_back(change(spiral.world[i]));
  return m;
}

TEST(SynthTest, LeadInStartsFacingAtRestAndEndsInTheFirstFrame) {
  // A motion already under way: the spiral's arm raised, turned 40 degrees
  // about the vertical and moved.
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(40 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const GroundTruthMotion m = SpiralFrom(80, 40, "turned spiral", [&](const JointPositions& in) {
    JointPositions f;
    for (int j = 0; j < kNumJoints; ++j) f[j] = turn * in[j] + Eigen::Vector3d(1, 0, -2);
    return f;
  });
  const int lead = 12;
  const GroundTruthMotion out = PrependRestLeadIn(m, lead);
  ASSERT_EQ(out.world.size(), m.world.size() + lead);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(out.world[lead][j], m.world[0][j]);

  const JointPositions& rest = out.world[0];
  // Arms straight down at the sides, feet on the first frame's lower ankle.
  for (auto [shoulder, wrist] : {std::pair{kRightShoulder, kRightWrist}, {kLeftShoulder, kLeftWrist}}) {
    const Eigen::Vector3d d = rest[wrist] - rest[shoulder];
    EXPECT_NEAR(std::hypot(d.x(), d.z()), 0.0, 1e-9);
    EXPECT_LT(d.y(), 0);
  }
  EXPECT_NEAR(rest[kLeftAnkle].y(), std::min(m.world[0][kLeftAnkle].y(), m.world[0][kRightAnkle].y()), 1e-9);
  // Facing where the first motion frame faces (the hips' direction).
  auto left_of = [](const JointPositions& f) {
    Eigen::Vector3d l = f[kLeftHip] - f[kRightHip];
    l.y() = 0;
    return Eigen::Vector3d(l.normalized());
  };
  EXPECT_NEAR(left_of(rest).dot(left_of(m.world[0])), 1.0, 1e-9);
  // Smooth: no joint jumps between consecutive frames, into the motion too.
  double max_step = 0;
  for (int i = 0; i < lead; ++i)
    for (int j = 0; j < kNumJoints; ++j)
      max_step = std::max(max_step, (out.world[i + 1][j] - out.world[i][j]).norm());
  EXPECT_LT(max_step, 0.12);
}

TEST(SynthTest, LeadInKeepsTheGirdlesRigid) {
  // A motion capture skeleton's hip joints lie below its root and its
  // shoulders above its neck base: the spiral with its left leg lowered
  // 10 cm, its right leg 6 cm (one foot lower than the other) and its arms
  // raised 4 cm.
  const GroundTruthMotion m = SpiralFrom(60, 20, "mocap-like spiral", [](JointPositions f) {
    for (int j : {kRightHip, kRightKnee, kRightAnkle}) f[j].y() -= 0.06;
    for (int j : {kLeftHip, kLeftKnee, kLeftAnkle}) f[j].y() -= 0.10;
    for (int j : {kRightShoulder, kRightElbow, kRightWrist, kLeftShoulder, kLeftElbow, kLeftWrist})
      f[j].y() += 0.04;
    return f;
  });
  const int lead = 12;
  const GroundTruthMotion out = PrependRestLeadIn(m, lead);
  const JointPositions& first = m.world[0];
  // Angle of a girdle half to the vertical, in the body's frontal plane
  // (the spiral faces +Z: the plane is X-Y).
  auto frontal_angle = [](const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
    const Eigen::Vector3d d = to - from;
    return std::atan2(std::abs(d.x()), d.y());
  };
  const double hip0 = frontal_angle(first[kPelvis], first[kRightHip]);
  // A clavicle's angle to the spine above it (its parent segment, which
  // straightens during the lead-in).
  auto clavicle_angle = [](const JointPositions& f, int shoulder) {
    const Eigen::Vector3d a = (f[shoulder] - f[kNeckBase]).normalized();
    const Eigen::Vector3d b = (f[kNeckBase] - f[kChest]).normalized();
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  };
  const double shoulder0 = clavicle_angle(first, kLeftShoulder);
  EXPECT_GT(hip0, 0.55 * std::numbers::pi);      // hips well below the pelvis
  EXPECT_LT(shoulder0, 0.5 * std::numbers::pi);  // shoulders above the neck base
  for (int i = 0; i < lead; ++i) {
    const JointPositions& f = out.world[i];
    EXPECT_NEAR(frontal_angle(f[kPelvis], f[kRightHip]), hip0, 1e-9) << "frame " << i;
    EXPECT_NEAR(frontal_angle(f[kPelvis], f[kLeftHip]), frontal_angle(first[kPelvis], first[kLeftHip]), 1e-9)
        << "frame " << i;
    EXPECT_NEAR(clavicle_angle(f, kLeftShoulder), shoulder0, 1e-9) << "frame " << i;
    EXPECT_NEAR(clavicle_angle(f, kRightShoulder), clavicle_angle(first, kRightShoulder), 1e-9)
        << "frame " << i;
  }
  // The rest pose: girdles in the image plane, thighs and arms hanging
  // straight down, the lower ankle on the first frame's lower ankle.
  const JointPositions& rest = out.world[0];
  EXPECT_NEAR(rest[kRightShoulder].z(), rest[kNeckBase].z(), 1e-9);
  for (auto [top, bottom] : {std::pair{kRightHip, kRightAnkle}, {kLeftHip, kLeftAnkle},
                             {kRightShoulder, kRightWrist}, {kLeftShoulder, kLeftWrist}}) {
    const Eigen::Vector3d d = rest[bottom] - rest[top];
    EXPECT_NEAR(std::hypot(d.x(), d.z()), 0.0, 1e-9) << JointName(top);
    EXPECT_LT(d.y(), 0);
  }
  // (The feet are at different heights: the lower one stands on the floor.)
  EXPECT_GT(std::abs(rest[kLeftAnkle].y() - rest[kRightAnkle].y()), 0.01);
  EXPECT_NEAR(std::min(rest[kLeftAnkle].y(), rest[kRightAnkle].y()),
              std::min(first[kLeftAnkle].y(), first[kRightAnkle].y()), 1e-9);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(out.world[lead][j], first[j]);

  // The camera aims at frame 0's hip centre with aim_at_hip_centre (synth),
  // at its pelvis without (monocap project, the lifting experiments).
  VirtualCameraOptions vc;
  const ProjectedMotion at_pelvis = ProjectMotion(out, vc);
  vc.aim_at_hip_centre = true;
  const ProjectedMotion at_hips = ProjectMotion(out, vc);
  const Eigen::Vector2d centre(0.5 * vc.width, 0.5 * vc.height);
  EXPECT_LT((at_pelvis.image_truth[0][kPelvis] - centre).norm(), 1e-6);
  const auto& h = at_hips.image_truth[0];
  const Eigen::Vector3d hip_centre =
      0.5 * (at_hips.camera_truth[0][kLeftHip] + at_hips.camera_truth[0][kRightHip]);
  EXPECT_LT((at_hips.camera.Project(hip_centre) - centre).norm(), 1e-6);
  EXPECT_LT(h[kPelvis].y(), centre.y() - 10);  // the pelvis above the image centre
  EXPECT_NEAR(hip_centre.norm(), vc.distance_m, 1e-9);
}

TEST(SynthTest, OptionsAreChecked) {
  SynthOptions o;
  EXPECT_FALSE(o.Check().empty());  // neither a motion nor the spiral
  o.spiral = true;
  EXPECT_TRUE(o.Check().empty()) << o.Check();
  o.motion_path = "walk.bvh";
  EXPECT_FALSE(o.Check().empty());  // both
  o.motion_path.clear();
  o.frames = 10;
  o.lead_in_frames = 10;
  EXPECT_FALSE(o.Check().empty());
  o.lead_in_frames = 3;
  o.camera.width = 0;
  const fs::path dir = testing::MakeTempDir("monocap-synth-bad");
  EXPECT_THROW(Synthesize(o, dir), InputError);
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(SynthCliTest, WritesTheOutputsAndReportsUsageAndInputErrors) {
  const fs::path dir = testing::MakeTempDir("monocap-synth-cli");
  std::string output;
  EXPECT_EQ(testing::RunCli("synth --spiral --frames 4 --lead-in-frames 2 --width 320 --height 240 "
                            "--focal-px 425 -o " + (dir / "out").string(),
                            &output),
            0)
      << output;
  EXPECT_NE(output.find("rendered 4 frames"), std::string::npos) << output;
  EXPECT_TRUE(fs::exists(dir / "out" / "video.mp4"));
  EXPECT_EQ(ReadInitFile(dir / "out" / "init.json").width, 320);
  EXPECT_EQ(testing::RunCli("synth -o " + (dir / "none").string(), &output), 2) << output;
  EXPECT_EQ(testing::RunCli("synth " + (dir / "missing.bvh").string() + " -o " + (dir / "x").string(),
                            &output),
            3)
      << output;
  EXPECT_NE(output.find("missing.bvh"), std::string::npos) << output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace monocap
