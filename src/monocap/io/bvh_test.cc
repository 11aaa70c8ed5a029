#include "monocap/io/bvh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "monocap/io/atomic_file.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix3d Rx(double deg) {
  return Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d Ry(double deg) {
  return Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d Rz(double deg) {
  return Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Unusual channel orders, position channels on a non-root joint (listed
// between rotations), tabs, runs of spaces, CRLF line endings, lower-case
// channel names, "+" signs and blank lines.
const std::string kOddBvh =
    "HIERARCHY\r\n"
    "ROOT  root\r\n"
    "{\r\n"
    "\tOFFSET 1 2 3\r\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n"
    "\tJOINT arm\r\n"
    "\t{\r\n"
    "\t\tOFFSET\t0   2 0\r\n"
    "\t\tCHANNELS 3 Xrotation Zrotation Yrotation\r\n"
    "\t\tJOINT hand\r\n"
    "\t\t{\r\n"
    "\t\t\tOFFSET 1 0 0\r\n"
    "\t\t\tCHANNELS 4 yrotation Xposition Zposition Yposition\r\n"
    "\t\t\tEnd Site\r\n"
    "\t\t\t{\r\n"
    "\t\t\t\tOFFSET 0 0 +1\r\n"
    "\t\t\t}\r\n"
    "\t\t}\r\n"
    "\t}\r\n"
    "\tJOINT leg\r\n"
    "\t{\r\n"
    "\t\tOFFSET 0 -1.5 0\r\n"
    "\t\tCHANNELS 0\r\n"
    "\t\tEnd Site\r\n"
    "\t\t{\r\n"
    "\t\t\tOFFSET 0 -1 0\r\n"
    "\t\t}\r\n"
    "\t}\r\n"
    "}\r\n"
    "MOTION\r\n"
    "Frames:  3\r\n"
    "Frame Time:\t0.05\r\n"
    "0 0 0  90 0 0   0 0 0   0 0 0 0\r\n"
    "\r\n"
    "0.5 -1 2 30 -20 45 10 -60 25 70 0.25 -0.5 1.5\r\n"
    "+1e-3 .5 -0 -170 80 5 -33.5 12 100 -90 0 0 0\r\n";

TEST(Bvh, ParsesUnusualChannelOrders) {
  const BvhMotion m = ParseBvh(kOddBvh, "odd.bvh");
  ASSERT_EQ(m.joints.size(), 4u);
  EXPECT_EQ(m.joints[0].name, "root");
  EXPECT_EQ(m.joints[1].name, "arm");
  EXPECT_EQ(m.joints[1].parent, 0);
  EXPECT_EQ(m.joints[2].parent, 1);
  EXPECT_EQ(m.joints[3].parent, 0);
  EXPECT_EQ(m.joints[2].channels,
            (std::vector<BvhChannel>{BvhChannel::kYrotation, BvhChannel::kXposition,
                                     BvhChannel::kZposition, BvhChannel::kYposition}));
  EXPECT_EQ(m.joints[2].channel_offset, 9);
  EXPECT_TRUE(m.joints[2].has_end_site);
  EXPECT_EQ(m.joints[2].end_site, Eigen::Vector3d(0, 0, 1));
  EXPECT_TRUE(m.joints[3].channels.empty());
  EXPECT_EQ(m.NumChannels(), 13);
  EXPECT_EQ(m.FindJoint("hand"), 2);
  EXPECT_EQ(m.FindJoint("foot"), -1);
  EXPECT_DOUBLE_EQ(m.frame_time, 0.05);
  ASSERT_EQ(m.frames.size(), 3u);
  EXPECT_DOUBLE_EQ(m.frames[2][0], 1e-3);
  EXPECT_DOUBLE_EQ(m.frames[2][1], 0.5);
  EXPECT_EQ(m.source, "odd.bvh");
}

TEST(Bvh, ForwardKinematicsByHand) {
  const BvhMotion m = ParseBvh(kOddBvh, "odd.bvh");
  // Frame 0: the root turns 90 degrees about Z; nothing else moves.
  // root = offset (1,2,3); arm = root + Rz(90) (0,2,0) = root + (-2,0,0);
  // hand = arm + Rz(90) (1,0,0) = arm + (0,1,0); leg = root + Rz(90) (0,-1.5,0).
  const std::vector<Eigen::Vector3d> p = BvhJointPositions(m, 0);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_LT((p[0] - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((p[1] - Eigen::Vector3d(-1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((p[2] - Eigen::Vector3d(-1, 3, 3)).norm(), 1e-12);
  EXPECT_LT((p[3] - Eigen::Vector3d(2.5, 2, 3)).norm(), 1e-12);
}

TEST(Bvh, ForwardKinematicsFollowsListedChannelOrder) {
  const BvhMotion m = ParseBvh(kOddBvh, "odd.bvh");
  for (int f = 0; f < 3; ++f) {
    const std::vector<double>& v = m.frames[f];
    // Root: T(offset + position) Rz Rx Ry (listed order Z X Y).
    const Eigen::Vector3d root = Eigen::Vector3d(1, 2, 3) + Eigen::Vector3d(v[0], v[1], v[2]);
    const Eigen::Matrix3d r_root = Rz(v[3]) * Rx(v[4]) * Ry(v[5]);
    // Arm: X Z Y.
    const Eigen::Vector3d arm = root + r_root * Eigen::Vector3d(0, 2, 0);
    const Eigen::Matrix3d r_arm = r_root * Rx(v[6]) * Rz(v[7]) * Ry(v[8]);
    // Hand: Yrotation then (X, Z, Y) position: T(offset + position) Ry.
    const Eigen::Vector3d hand =
        arm + r_arm * (Eigen::Vector3d(1, 0, 0) + Eigen::Vector3d(v[10], v[12], v[11]));
    const Eigen::Vector3d leg = root + r_root * Eigen::Vector3d(0, -1.5, 0);
    const std::vector<Eigen::Vector3d> p = BvhJointPositions(m, f);
    EXPECT_LT((p[0] - root).norm(), 1e-12) << "frame " << f;
    EXPECT_LT((p[1] - arm).norm(), 1e-12) << "frame " << f;
    EXPECT_LT((p[2] - hand).norm(), 1e-12) << "frame " << f;
    EXPECT_LT((p[3] - leg).norm(), 1e-12) << "frame " << f;
  }
}

void ExpectSameMotion(const BvhMotion& a, const BvhMotion& b) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t j = 0; j < a.joints.size(); ++j) {
    EXPECT_EQ(a.joints[j].name, b.joints[j].name);
    EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
    EXPECT_EQ(a.joints[j].offset, b.joints[j].offset);
    EXPECT_EQ(a.joints[j].channels, b.joints[j].channels);
    EXPECT_EQ(a.joints[j].has_end_site, b.joints[j].has_end_site);
    EXPECT_EQ(a.joints[j].end_site, b.joints[j].end_site);
    EXPECT_EQ(a.joints[j].channel_offset, b.joints[j].channel_offset);
  }
  EXPECT_EQ(a.frame_time, b.frame_time);
  EXPECT_EQ(a.frames, b.frames);
}

TEST(Bvh, FormatParseRoundTripIsExact) {
  const BvhMotion m = ParseBvh(kOddBvh, "odd.bvh");
  const std::string text = FormatBvh(m);
  const BvhMotion again = ParseBvh(text, "formatted.bvh");
  ExpectSameMotion(m, again);
  EXPECT_EQ(FormatBvh(again), text);
}

// The export: BvhFromLifted -> FormatBvh -> ParseBvh -> LiftedPositionsFromBvh
// gives back ForwardKinematics of the lifted angles.
std::vector<LiftedFrame> RandomLiftedMotion(std::mt19937& rng, const Skeleton& skeleton,
                                            int num_frames) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<LiftedFrame> frames;
  for (int i = 0; i < num_frames; ++i) {
    LiftedFrame f;
    f.index = i;
    f.angles = testing::RandomAngles(rng, 170.0);
    const Eigen::Vector3d pelvis(u(rng), u(rng), 3.0 + u(rng));
    const JointPositions joints = ForwardKinematics(pelvis, f.angles, skeleton);
    for (int j = 0; j < kNumJoints; ++j) {
      f.joints[j].valid = true;
      f.joints[j].camera = joints[j];
    }
    frames.push_back(f);
  }
  return frames;
}

// The streaming writers give FormatBvh's bytes: WriteBvh of any motion,
// WriteLiftedBvh of lifted frames (with a joint missing in one frame).
TEST(Bvh, StreamedFilesAreFormatBvhBytes) {
  const std::filesystem::path dir = testing::MakeTempDir("monocap-bvh-stream");
  std::mt19937 rng(11);
  const Skeleton skeleton = Skeleton().WithHeightMetres(1.7);
  std::vector<LiftedFrame> frames = RandomLiftedMotion(rng, skeleton, 30);
  frames[4].joints[kLeftElbow].valid = false;
  frames[5].joints[kPelvis].valid = false;
  std::vector<LiftedFrame> late = frames;  // nobody in the first frames: they wait
  for (int t = 0; t < 3; ++t)
    for (JointEstimate& j : late[t].joints) j.valid = false;
  for (const auto& motion_frames : {frames, late, std::vector<LiftedFrame>{}}) {
    const BvhMotion motion = BvhFromLifted(motion_frames, skeleton, 24.0);
    WriteBvh(dir / "a.bvh", motion);
    EXPECT_EQ(ReadTextFile(dir / "a.bvh"), FormatBvh(motion));
    WriteLiftedBvh(dir / "b.bvh", motion_frames, skeleton, 24.0);
    EXPECT_EQ(ReadTextFile(dir / "b.bvh"), FormatBvh(motion));
  }
  const BvhMotion odd = ParseBvh(kOddBvh, "odd.bvh");
  WriteBvh(dir / "odd.bvh", odd);
  EXPECT_EQ(ReadTextFile(dir / "odd.bvh"), FormatBvh(odd));
  EXPECT_THROW(WriteLiftedBvh(dir / "c.bvh", frames, skeleton, 0.0), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "c.bvh"));
  std::filesystem::remove_all(dir);
}

TEST(Bvh, ExportRoundTripMatchesForwardKinematics) {
  std::mt19937 rng(7);
  const Skeleton skeleton = Skeleton().WithHeightMetres(1.7);
  const std::vector<LiftedFrame> frames = RandomLiftedMotion(rng, skeleton, 20);
  const BvhMotion exported = BvhFromLifted(frames, skeleton, 25.0);
  const BvhMotion m = ParseBvh(FormatBvh(exported), "export.bvh");
  EXPECT_DOUBLE_EQ(m.frame_time, 1.0 / 25.0);
  ASSERT_EQ(m.frames.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const JointPositions expected =
        ForwardKinematics(frames[i].joints[kPelvis].camera, frames[i].angles, skeleton);
    const JointPositions got = LiftedPositionsFromBvh(m, static_cast<int>(i));
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LT((got[j] - expected[j]).norm(), 1e-9 * (1.0 + expected[j].norm()))
          << "frame " << i << " joint " << JointName(j);
    }
    // The mapping "monocap" gives the same, in the BVH's (base) axes.
    const JointPositions mapped = MappedJointPositions(m, DetectBvhMapping(m), static_cast<int>(i));
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LT((CameraFromBase() * mapped[j] - expected[j]).norm(), 1e-9);
    }
  }
  // Relative units too (a non-metric skeleton).
  const Skeleton relative;
  const std::vector<LiftedFrame> rel_frames = RandomLiftedMotion(rng, relative, 3);
  const BvhMotion rel = ParseBvh(FormatBvh(BvhFromLifted(rel_frames, relative, 30.0)), "rel");
  for (int i = 0; i < 3; ++i) {
    const JointPositions expected =
        ForwardKinematics(rel_frames[i].joints[kPelvis].camera, rel_frames[i].angles, relative);
    const JointPositions got = LiftedPositionsFromBvh(rel, i);
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LT((got[j] - expected[j]).norm(), 1e-9 * (1.0 + expected[j].norm()));
    }
  }
}

TEST(Bvh, ExportHierarchyIsAsDocumented) {
  const Skeleton skeleton = Skeleton().WithHeightMetres(1.7);
  const BvhMotion m = BvhFromLifted({}, skeleton, 30.0);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"pelvis", ""},
      {"lower_torso_seg", "pelvis"},
      {"chest", "lower_torso_seg"},
      {"neck_base", "chest"},
      {"right_clavicle_seg", "neck_base"},
      {"right_shoulder", "right_clavicle_seg"},
      {"right_elbow", "right_shoulder"},
      {"right_wrist", "right_elbow"},
      {"left_clavicle_seg", "neck_base"},
      {"left_shoulder", "left_clavicle_seg"},
      {"left_elbow", "left_shoulder"},
      {"left_wrist", "left_elbow"},
      {"neck_seg", "neck_base"},
      {"head", "neck_seg"},
      {"right_hip_seg", "pelvis"},
      {"right_hip", "right_hip_seg"},
      {"right_knee", "right_hip"},
      {"right_ankle", "right_knee"},
      {"left_hip_seg", "pelvis"},
      {"left_hip", "left_hip_seg"},
      {"left_knee", "left_hip"},
      {"left_ankle", "left_knee"},
  };
  ASSERT_EQ(m.joints.size(), expected.size());
  for (size_t j = 0; j < expected.size(); ++j) {
    EXPECT_EQ(m.joints[j].name, expected[j].first);
    const int parent = m.joints[j].parent;
    EXPECT_EQ(parent < 0 ? std::string() : m.joints[parent].name, expected[j].second);
    const bool end = m.joints[j].name == "right_wrist" || m.joints[j].name == "left_wrist" ||
                     m.joints[j].name == "head" || m.joints[j].name == "right_ankle" ||
                     m.joints[j].name == "left_ankle";
    EXPECT_EQ(m.joints[j].has_end_site, end) << m.joints[j].name;
    EXPECT_EQ(m.joints[j].channels.size(), j == 0 ? 6u : 3u);
  }
  EXPECT_EQ(m.joints[0].channels,
            (std::vector<BvhChannel>{BvhChannel::kXposition, BvhChannel::kYposition,
                                     BvhChannel::kZposition, BvhChannel::kZrotation,
                                     BvhChannel::kYrotation, BvhChannel::kXrotation}));
  // Offsets: length * rest direction.
  const int shoulder = m.FindJoint("right_shoulder");
  EXPECT_EQ(m.joints[shoulder].offset, Eigen::Vector3d(-skeleton.Length(kRightClavicle), 0, 0));
  EXPECT_EQ(m.joints[m.FindJoint("left_hip")].offset,
            Eigen::Vector3d(skeleton.Length(kLeftHipSegment), 0, 0));
  EXPECT_EQ(m.joints[m.FindJoint("head")].offset, Eigen::Vector3d(0, skeleton.Length(kNeck), 0));
  EXPECT_EQ(m.joints[m.FindJoint("right_knee")].offset,
            Eigen::Vector3d(0, -skeleton.Length(kRightThigh), 0));
  EXPECT_EQ(m.joints[m.FindJoint("lower_torso_seg")].offset, Eigen::Vector3d::Zero());
  EXPECT_EQ(DetectBvhMapping(m).name, "monocap");
  EXPECT_EQ(DetectBvhMapping(m).metres_per_unit, 1.0);
}

// A segment not estimated in any frame so far: its rest direction.
TEST(Bvh, ExportWritesZeroAnglesForMissingJoints) {
  std::mt19937 rng(11);
  const Skeleton skeleton = Skeleton().WithHeightMetres(1.7);
  std::vector<LiftedFrame> frames = RandomLiftedMotion(rng, skeleton, 1);
  frames[0].joints[kRightWrist].valid = false;
  const BvhMotion m = BvhFromLifted(frames, skeleton, 30.0);
  const BvhJoint& elbow = m.joints[m.FindJoint("right_elbow")];
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m.frames[0][elbow.channel_offset + k], 0.0);
  SegmentAngles angles = frames[0].angles;
  angles[kRightLowerArm] = EulerZYX{};
  const JointPositions expected =
      ForwardKinematics(frames[0].joints[kPelvis].camera, angles, skeleton);
  const JointPositions got = LiftedPositionsFromBvh(m, 0);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_LT((got[j] - expected[j]).norm(), 1e-9);
}

TEST(Bvh, FramesAbsentFromTheInputKeepTheMotionsTiming) {
  // Indices 3, 4, 7, 8 (a detector's files for 5 and 6 missing; nobody in
  // frame 3): BVH frame k is index 3 + k, the absent frames holding frame
  // 4's values, so the motion plays in time with the video.
  std::mt19937 rng(9);
  const Skeleton skeleton = Skeleton().WithHeightMetres(1.7);
  std::vector<LiftedFrame> frames = RandomLiftedMotion(rng, skeleton, 4);
  const int indices[] = {3, 4, 7, 8};
  for (int i = 0; i < 4; ++i) frames[i].index = indices[i];
  for (JointEstimate& j : frames[0].joints) j.valid = false;
  const BvhTimeline plan = PlanBvhTimeline(LiftedFrameSource::Of(frames));
  EXPECT_TRUE(plan.gaps_filled);
  EXPECT_EQ(plan.first_index, 3);
  EXPECT_EQ(plan.frames, 6);
  EXPECT_EQ(plan.filled, 2);
  const BvhMotion m = BvhFromLifted(frames, skeleton, 30.0);
  ASSERT_EQ(m.frames.size(), 6u);
  EXPECT_EQ(m.frames[0], m.frames[1]);  // nobody in frame 3: frame 4's values
  EXPECT_EQ(m.frames[2], m.frames[1]);  // index 5 absent
  EXPECT_EQ(m.frames[3], m.frames[1]);  // index 6 absent
  EXPECT_NE(m.frames[4], m.frames[3]);
  const JointPositions got = LiftedPositionsFromBvh(ParseBvh(FormatBvh(m), "t.bvh"), 5);
  const JointPositions expected =
      ForwardKinematics(frames[3].joints[kPelvis].camera, frames[3].angles, skeleton);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_LT((got[j] - expected[j]).norm(), 1e-9);
  // The streamed writer gives the same bytes.
  const std::filesystem::path dir = testing::MakeTempDir("monocap-bvh-timeline");
  WriteLiftedBvh(dir / "m.bvh", frames, skeleton, 30.0);
  EXPECT_EQ(ReadTextFile(dir / "m.bvh"), FormatBvh(m));
  std::filesystem::remove_all(dir);
  // Indices that are not a video's frames (more than ten times as many
  // missing as present) or not increasing: one BVH frame per frame.
  frames[3].index = 100;
  EXPECT_FALSE(PlanBvhTimeline(LiftedFrameSource::Of(frames)).gaps_filled);
  EXPECT_EQ(BvhFromLifted(frames, skeleton, 30.0).frames.size(), 4u);
  frames[3].index = 2;
  EXPECT_FALSE(PlanBvhTimeline(LiftedFrameSource::Of(frames)).gaps_filled);
  EXPECT_EQ(BvhFromLifted(frames, skeleton, 30.0).frames.size(), 4u);
}

TEST(Bvh, ExportHoldsTheLastEstimateThroughGaps) {
  // Frames 0-1 without anyone, the left elbow missed on frame 4 (its
  // forearm and upper arm have no estimate), nobody on frame 5: a BVH has
  // no missing values, so each channel holds its last estimate (the first
  // frames take frame 2's), not a T-pose at the camera.
  std::mt19937 rng(5);
  const Skeleton skeleton = Skeleton().WithHeightMetres(1.7);
  std::vector<LiftedFrame> frames = RandomLiftedMotion(rng, skeleton, 8);
  for (int t : {0, 1, 5})
    for (JointEstimate& j : frames[t].joints) j.valid = false;
  frames[4].joints[kLeftElbow].valid = false;
  frames[4].joints[kLeftWrist].valid = false;  // below a missing joint
  const BvhMotion m = BvhFromLifted(frames, skeleton, 30.0);
  ASSERT_EQ(m.frames.size(), frames.size());
  EXPECT_EQ(m.frames[0], m.frames[2]);
  EXPECT_EQ(m.frames[1], m.frames[2]);
  const int root = m.FindJoint("pelvis");
  const int elbow = m.FindJoint("left_elbow"), shoulder = m.FindJoint("left_shoulder");
  const int knee = m.FindJoint("right_knee");
  const auto channels = [&](int frame, int joint) {
    const int at = m.joints[joint].channel_offset;
    const int n = static_cast<int>(m.joints[joint].channels.size());
    return std::vector<double>(m.frames[frame].begin() + at, m.frames[frame].begin() + at + n);
  };
  // Frame 4: the left arm's two segments held from frame 3, the rest its own.
  EXPECT_EQ(channels(4, elbow), channels(3, elbow));
  EXPECT_EQ(channels(4, shoulder), channels(3, shoulder));
  EXPECT_NE(channels(4, knee), channels(3, knee));
  EXPECT_NE(channels(4, root), channels(3, root));
  // Frame 5 is frame 4 as written, frame 6 its own again.
  EXPECT_EQ(m.frames[5], m.frames[4]);
  EXPECT_NE(m.frames[6], m.frames[5]);
  const JointPositions got = LiftedPositionsFromBvh(ParseBvh(FormatBvh(m), "gaps.bvh"), 6);
  const JointPositions expected =
      ForwardKinematics(frames[6].joints[kPelvis].camera, frames[6].angles, skeleton);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_LT((got[j] - expected[j]).norm(), 1e-9);
  // Nobody in any frame: zeros.
  for (LiftedFrame& f : frames)
    for (JointEstimate& j : f.joints) j.valid = false;
  const BvhMotion none = BvhFromLifted(frames, skeleton, 30.0);
  ASSERT_EQ(none.frames.size(), frames.size());
  for (const auto& frame : none.frames)
    for (double v : frame) EXPECT_EQ(v, 0.0);
}

TEST(Bvh, ExportRejectsBadFps) {
  EXPECT_THROW(BvhFromLifted({}, Skeleton(), 0.0), InputError);
  EXPECT_THROW(BvhFromLifted({}, Skeleton(), -30.0), InputError);
  EXPECT_THROW(BvhFromLifted({}, Skeleton(), std::nan("")), InputError);
}

// --- Errors ------------------------------------------------------------------

struct ErrorCase {
  const char* what;
  std::string text;
  int line;
  const char* fragment;  // expected in the message
};

const std::string kTextHead =
    "HIERARCHY\n"                                    // 1
    "ROOT hips\n"                                    // 2
    "{\n"                                            // 3
    "  OFFSET 0 0 0\n"                               // 4
    "  CHANNELS 3 Xposition Yposition Zposition\n";  // 5
const std::string kTextJoint =
    "  JOINT knee\n"                   // 6
    "  {\n"                            // 7
    "    OFFSET 0 -1 0\n"              // 8
    "    CHANNELS 1 Xrotation\n"       // 9
    "    End Site\n"                   // 10
    "    {\n"                          // 11
    "      OFFSET 0 -1 0\n"            // 12
    "    }\n"                          // 13
    "  }\n";                           // 14
const std::string kTextClose = "}\n";  // 15
const std::string kTextMotion =
    "MOTION\n"            // 16
    "Frames: 2\n"         // 17
    "Frame Time: 0.1\n";  // 18
const std::string kGood = kTextHead + kTextJoint + kTextClose + kTextMotion + "1 2 3 4\n5 6 7 8\n";

std::vector<ErrorCase> ErrorCases() {
  const std::string h = kTextHead + kTextJoint + kTextClose + kTextMotion;
  return {
      {"empty input", "", 1, "expected HIERARCHY"},
      {"unknown keyword at top", "HIERARCHI\n", 1, "unknown keyword"},
      {"unknown keyword in a joint",
       kTextHead + "  OFSET 1 2 3\n" + kTextJoint + kTextClose + kTextMotion, 6,
       "unknown keyword 'OFSET'"},
      {"bad channel name",
       kTextHead +
           "  JOINT knee\n  {\n    OFFSET 0 -1 0\n"
           "    CHANNELS 1 Wrotation\n  }\n" +
           kTextClose + kTextMotion,
       9, "bad channel name 'Wrotation'"},
      {"channel count too large",
       kTextHead +
           "  JOINT knee\n  {\n    OFFSET 0 -1 0\n"
           "    CHANNELS 3 Xrotation Yrotation\n  }\n" +
           kTextClose + kTextMotion,
       9, "channel count mismatch"},
      {"channel count too small",
       kTextHead +
           "  JOINT knee\n  {\n    OFFSET 0 -1 0\n"
           "    CHANNELS 1 Xrotation Yrotation\n  }\n" +
           kTextClose + kTextMotion,
       9, "channel count mismatch"},
      {"bad channel count",
       kTextHead +
           "  JOINT knee\n  {\n    OFFSET 0 -1 0\n"
           "    CHANNELS x Xrotation\n  }\n" +
           kTextClose + kTextMotion,
       9, "channel count"},
      {"missing opening brace", kTextHead + "  JOINT knee\n    OFFSET 0 -1 0\n", 7, "expected '{'"},
      {"missing closing brace before MOTION", kTextHead + kTextJoint + kTextMotion, 15,
       "missing '}'"},
      {"missing closing brace at end of file", kTextHead + kTextJoint, 14, "expected '}'"},
      {"extra closing brace", kTextHead + kTextJoint + kTextClose + kTextClose + kTextMotion, 16,
       "unbalanced '}'"},
      {"missing OFFSET", kTextHead + "  JOINT knee\n  {\n    CHANNELS 1 Xrotation\n", 8,
       "expected OFFSET"},
      {"non-numeric offset", kTextHead + "  JOINT knee\n  {\n    OFFSET 0 abc 0\n", 8,
       "non-numeric value 'abc'"},
      {"non-finite offset", kTextHead + "  JOINT knee\n  {\n    OFFSET 0 nan 0\n", 8,
       "non-finite value 'nan'"},
      {"missing joint name", kTextHead + "  JOINT\n", 6, "expected a joint name"},
      {"frame with too few values", h + "1 2 3\n5 6 7 8\n", 19, "frame 0 has 3 values; expected 4"},
      {"frame with too many values", h + "1 2 3 4\n5 6 7 8 9\n", 20,
       "frame 1 has 5 values; expected 4"},
      {"non-numeric frame value", h + "1 2 3 4\n5 x 7 8\n", 20, "non-numeric value 'x'"},
      {"value with trailing junk", h + "1 2 3 4\n5 6 7 8q\n", 20, "non-numeric value '8q'"},
      {"nan frame value", h + "1 2 nan 4\n5 6 7 8\n", 19, "non-finite value 'nan'"},
      {"inf frame value", h + "1 2 3 4\n5 6 -inf 8\n", 20, "non-finite value '-inf'"},
      {"overflowing frame value", h + "1 2 3 1e999\n5 6 7 8\n", 19, "non-finite value '1e999'"},
      {"fewer frame lines than Frames:", h + "1 2 3 4\n", 19, "fewer frame lines"},
      {"more frame lines than Frames:", h + "1 2 3 4\n5 6 7 8\n9 9 9 9\n", 21, "more frame lines"},
      {"zero frame time",
       kTextHead + kTextJoint + kTextClose + "MOTION\nFrames: 0\nFrame Time: 0\n", 18,
       "Frame Time must be a number of seconds from 0.00001"},
      {"negative frame time",
       kTextHead + kTextJoint + kTextClose + "MOTION\nFrames: 0\nFrame Time: -0.1\n", 18,
       "Frame Time must be a number of seconds from 0.00001"},
      {"frame time of 1e-300 s (1e300 fps)",
       kTextHead + kTextJoint + kTextClose + "MOTION\nFrames: 0\nFrame Time: 1e-300\n", 18,
       "Frame Time must be a number of seconds from 0.00001"},
      {"bad frame count",
       kTextHead + kTextJoint + kTextClose + "MOTION\nFrames: -3\nFrame Time: 0.1\n", 17,
       "number of frames"},
      {"missing Frames:", kTextHead + kTextJoint + kTextClose + "MOTION\nFrame Time: 0.1\n", 17,
       "expected Frames:"},
      {"missing MOTION", kTextHead + kTextJoint + kTextClose + "Frames: 2\n", 16,
       "expected MOTION"},
      {"second root", kTextHead + kTextJoint + kTextClose + "ROOT other\n{\n", 16, "a second ROOT"},
      {"End without Site", kTextHead + "  End\n  {\n", 6, "expected 'End Site'"},
  };
}

TEST(Bvh, GoodBaseTextParses) {
  const BvhMotion m = ParseBvh(kGood, "good.bvh");
  EXPECT_EQ(m.frames.size(), 2u);
  EXPECT_EQ(m.NumChannels(), 4);
}

TEST(Bvh, MalformedInputThrowsInputErrorWithSourceAndLine) {
  for (const ErrorCase& c : ErrorCases()) {
    SCOPED_TRACE(c.what);
    try {
      ParseBvh(c.text, "case.bvh");
      ADD_FAILURE() << "no error for: " << c.what;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("case.bvh:" + std::to_string(c.line) + ": "), std::string::npos)
          << message;
      EXPECT_NE(message.find(c.fragment), std::string::npos) << message;
    }
  }
}

// Truncations and random byte edits of a valid file either parse or throw
// InputError; nothing else escapes.
TEST(Bvh, NeverCrashesOnMangledInput) {
  const std::string base = kOddBvh;
  for (size_t n = 0; n <= base.size(); ++n) {
    try {
      ParseBvh(base.substr(0, n), "cut.bvh");
    } catch (const InputError&) {
    }
  }
  std::mt19937 rng(3);
  const std::string alphabet = " \t\r\n{}-+.eE0123456789xyzXYZnaifINAF#\x01\xff";
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = trial % 2 ? base : kGood;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t pos = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[pos] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          text.erase(pos, 1 + rng() % 8);
          break;
        default:
          text.insert(pos, 1, alphabet[rng() % alphabet.size()]);
          break;
      }
    }
    try {
      const BvhMotion m = ParseBvh(text, "fuzz.bvh");
      // Whatever parses can be evaluated and written.
      for (int f = 0; f < static_cast<int>(m.frames.size()); ++f) BvhJointPositions(m, f);
      ParseBvh(FormatBvh(m), "again.bvh");
    } catch (const InputError&) {
    }
  }
}

// --- Mappings ------------------------------------------------------------------

TEST(Bvh, DetectMappingNamesMissingJoints) {
  const BvhMotion m = ParseBvh(kGood, "good.bvh");
  try {
    DetectBvhMapping(m);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("good.bvh"), std::string::npos) << message;
    EXPECT_NE(message.find("cmu-motionbuilder lacks Hips, Spine"), std::string::npos) << message;
  }
}

// A CMU-named file whose lengths are not in CMU units: the unit is inferred
// from the thigh length.
TEST(Bvh, CmuUnitsAreInferredFromTheThigh) {
  const Skeleton skeleton = Skeleton().WithHeightMetres(1.7);
  std::mt19937 rng(5);
  BvhMotion m = BvhFromLifted(RandomLiftedMotion(rng, skeleton, 1), skeleton, 30);
  const std::array<const char*, kNumJoints> mb = {
      "Hips",      "Spine",       "Neck",     "RightArm",   "RightForeArm", "RightHand",
      "LeftArm",   "LeftForeArm", "LeftHand", "RightUpLeg", "RightLeg",     "RightFoot",
      "LeftUpLeg", "LeftLeg",     "LeftFoot", "Head"};
  for (int j = 0; j < kNumJoints; ++j)
    m.joints[m.FindJoint(std::string(JointName(j)))].name = mb[j];
  const auto scaled = [&m](double factor) {
    BvhMotion s = m;
    for (BvhJoint& j : s.joints) j.offset *= factor;
    return s;
  };
  EXPECT_EQ(DetectBvhMapping(scaled(1.0)).name, "cmu-motionbuilder");
  EXPECT_EQ(DetectBvhMapping(scaled(1.0)).metres_per_unit, 1.0);
  EXPECT_EQ(DetectBvhMapping(scaled(100.0)).metres_per_unit, 0.01);
  EXPECT_EQ(DetectBvhMapping(scaled(1000.0)).metres_per_unit, 0.001);
  EXPECT_EQ(DetectBvhMapping(scaled(1.0 / 0.0254)).metres_per_unit, 0.0254);
  EXPECT_EQ(DetectBvhMapping(scaled(1.0 / 0.056444)).metres_per_unit, 0.056444);
  // A child's thigh in CMU units (0.28 m) stays in CMU units.
  EXPECT_EQ(DetectBvhMapping(scaled(0.28 / skeleton.Length(kLeftThigh) / 0.056444)).metres_per_unit,
            0.056444);
}

// --- Real data -------------------------------------------------------------------

std::vector<std::filesystem::path> SharedBvhFiles() {
  std::vector<std::filesystem::path> files;
  const std::filesystem::path data = testing::SharedDataDir();
  if (data.empty() || !std::filesystem::is_directory(data / "mocap")) return files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data / "mocap")) {
    if (entry.is_regular_file() && entry.path().extension() == ".bvh")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Bvh, RealMocapFilesParseAndMapToPlausibleSkeletons) {
  const std::vector<std::filesystem::path> files = SharedBvhFiles();
  if (files.empty())
    GTEST_SKIP() << "no shared mocap data (../shared/data/mocap) beside the source tree";
  EXPECT_GE(files.size(), 13u);
  for (const std::filesystem::path& path : files) {
    SCOPED_TRACE(path.string());
    const BvhMotion m = ReadBvh(path);
    EXPECT_GT(m.frames.size(), 100u);
    EXPECT_NEAR(m.frame_time, 1.0 / 120.0, 1e-5);
    const BvhSkeletonMapping mapping = DetectBvhMapping(m);
    const bool three_ds_max = path.parent_path().filename() == "cmu_131";
    EXPECT_EQ(mapping.name, three_ds_max ? "cmu-3dsmax" : "cmu-motionbuilder");
    EXPECT_EQ(mapping.metres_per_unit, 0.056444);
    const int num_frames = static_cast<int>(m.frames.size());
    for (int f : {0, num_frames / 2, num_frames - 1}) {
      const JointPositions p = MappedJointPositions(m, mapping, f);
      auto length = [&p](int a, int b) { return (p[a] - p[b]).norm(); };
      for (const auto& [hip, knee, ankle] :
           {std::tuple{kRightHip, kRightKnee, kRightAnkle}, {kLeftHip, kLeftKnee, kLeftAnkle}}) {
        EXPECT_GT(length(hip, knee), 0.3) << "frame " << f;
        EXPECT_LT(length(hip, knee), 0.6) << "frame " << f;
        EXPECT_GT(length(knee, ankle), 0.3) << "frame " << f;
        EXPECT_LT(length(knee, ankle), 0.6) << "frame " << f;
      }
      for (const auto& [shoulder, elbow, wrist] :
           {std::tuple{kRightShoulder, kRightElbow, kRightWrist},
            {kLeftShoulder, kLeftElbow, kLeftWrist}}) {
        EXPECT_GT(length(shoulder, elbow), 0.2) << "frame " << f;
        EXPECT_LT(length(shoulder, elbow), 0.4) << "frame " << f;
        EXPECT_GT(length(elbow, wrist), 0.15) << "frame " << f;
        EXPECT_LT(length(elbow, wrist), 0.35) << "frame " << f;
      }
      // Y up: the head above the neck base above the pelvis above the
      // ankles (nobody lies down; some styles stoop or crouch).
      EXPECT_GT(p[kHead].y(), p[kNeckBase].y()) << "frame " << f;
      EXPECT_GT(p[kNeckBase].y(), p[kPelvis].y() + 0.1) << "frame " << f;
      EXPECT_GT(p[kPelvis].y(), std::max(p[kLeftAnkle].y(), p[kRightAnkle].y()) + 0.2)
          << "frame " << f;
      // The subject's right is on its right: shoulders ~0.3-0.45 m apart.
      EXPECT_GT(length(kRightShoulder, kLeftShoulder), 0.25) << "frame " << f;
      EXPECT_LT(length(kRightShoulder, kLeftShoulder), 0.5) << "frame " << f;
    }
    // Re-formatting a real file reads back exactly.
    if (path.filename() == "131_03.bvh" || path.filename() == "angry_13_000.bvh") {
      const BvhMotion again = ParseBvh(FormatBvh(m), "again");
      ExpectSameMotion(m, again);
    }
  }
}

TEST(Bvh, Cmu0101FrameZeroIsATPose) {
  const std::filesystem::path data = testing::SharedDataDir();
  const std::filesystem::path path = data / "mocap" / "cmu_01_11" / "01_01.bvh";
  if (data.empty() || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "no shared mocap data (../shared/data/mocap/cmu_01_11/01_01.bvh)";
  }
  const BvhMotion m = ReadBvh(path);
  const JointPositions p = MappedJointPositions(m, DetectBvhMapping(m), 0);
  // Arms straight out sideways at shoulder height.
  for (int j : {kRightElbow, kRightWrist, kLeftElbow, kLeftWrist}) {
    EXPECT_NEAR(p[j].y(), p[kNeckBase].y(), 0.12) << JointName(j);
  }
  const double span = (p[kRightWrist] - p[kLeftWrist]).norm();
  EXPECT_GT(span, 1.2);
  // Legs straight down.
  EXPECT_NEAR(p[kRightKnee].x(), p[kRightHip].x(), 0.05);
  EXPECT_NEAR(p[kLeftAnkle].x(), p[kLeftHip].x(), 0.05);
  EXPECT_LT(p[kLeftAnkle].y(), p[kLeftKnee].y() - 0.3);
}

}  // namespace
}  // namespace monocap
