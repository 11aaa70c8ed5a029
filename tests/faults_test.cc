// Integration tests of the CLI on bad input (docs/faults.md): every fault is
// made here, the CLI is run on it, and the test checks the exit code (2 for
// usage, 3 for input errors), that the message names the file and the place
// (frame, joint, segment, line, option), and that a failed run leaves no
// poses.json that looks complete (outputs whole or absent).
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "monocap/eval/experiments.h"
#include "monocap/eval/synthetic_motion.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/io/bvh.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/video/video_source.h"
#include "monocap/video/video_writer.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kUsage = 2;
constexpr int kInput = 3;

class FaultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("monocap-faults");
    ArmSpiralOptions a;
    a.frames = 6;
    a.lead_in_frames = 2;
    projected_ = ProjectMotion(MakeArmSpiralMotion(a), VirtualCameraOptions{});
    good_ = KeypointsToJson(projected_.keypoints);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path WriteJson(const std::string& name, const json& j) { return Write(name, j.dump(1)); }

  // Runs `monocap <args>`; the output in output_.
  // The last command and what it printed are recorded (--gtest_output=xml:...)
  // for docs/faults.md.
  int Run(const std::string& args) {
    const int code = testing::RunCli(args, &output_);
    RecordProperty("command", "monocap " + args);
    RecordProperty("exit_code", code);
    RecordProperty("output", output_);
    return code;
  }

  // `monocap lift <keypoints> -o <dir_>/out <extra>`; expects it to fail
  // with `code` and to leave no complete poses.json.
  int Lift(const fs::path& keypoints, const std::string& extra = "") {
    const int code = Run("lift '" + keypoints.string() + "' -o '" + Out().string() + "' " + extra);
    return code;
  }
  fs::path Out() const { return dir_ / "out"; }
  void ExpectNoCompletePoses() const {
    const fs::path poses = Out() / "poses.json";
    if (!fs::exists(poses)) return;
    std::ifstream in(poses);
    json j;
    ASSERT_NO_THROW(j = json::parse(in)) << poses << " exists but is not whole";
    EXPECT_FALSE(j["metadata"].value("complete", false)) << poses << " looks complete after a failed run";
  }
  void ExpectInputError(int code, const std::vector<std::string>& names) const {
    EXPECT_EQ(code, kInput) << output_;
    EXPECT_THAT(output_, HasSubstr("monocap: error: "));
    for (const auto& n : names) EXPECT_THAT(output_, HasSubstr(n));
    EXPECT_THAT(output_, Not(HasSubstr("internal error")));
    ExpectNoCompletePoses();
  }

  // The good keypoints with frame `frame`'s joint `joint` set to `value`.
  json WithJoint(int frame, const std::string& joint, const json& value) const {
    json j = good_;
    j["frames"][frame]["joints"][joint] = value;
    return j;
  }

  fs::path dir_;
  ProjectedMotion projected_;
  json good_;
  std::string output_;
};

// --- sanity: the good input lifts, so the failures below are the faults' ---

TEST_F(FaultsTest, GoodInputLiftsAndWritesCompletePoses) {
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Lift(k), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  const json j = json::parse(in);
  EXPECT_TRUE(j["metadata"]["complete"].get<bool>());
}

// --- usage errors: exit 2 ---

TEST_F(FaultsTest, NoCommandIsUsage) {
  EXPECT_EQ(Run(""), kUsage) << output_;
}

TEST_F(FaultsTest, UnknownCommandIsUsage) {
  // Named, with the commands there are (CLI11 alone said "A subcommand is
  // required" until session 20).
  EXPECT_EQ(Run("frobnicate"), kUsage) << output_;
  EXPECT_THAT(output_, HasSubstr("unknown command \"frobnicate\"; expected one of: lift, "));
  EXPECT_THAT(output_, HasSubstr("report"));
  EXPECT_THAT(output_, HasSubstr("--help"));
}

TEST_F(FaultsTest, UnknownOptionIsUsage) {
  const fs::path k = WriteJson("keys.json", good_);
  EXPECT_EQ(Lift(k, "--bogus 1"), kUsage) << output_;
  EXPECT_THAT(output_, HasSubstr("--bogus"));
  ExpectNoCompletePoses();
}

TEST_F(FaultsTest, MissingOutputFolderIsUsage) {
  const fs::path k = WriteJson("keys.json", good_);
  EXPECT_EQ(Run("lift '" + k.string() + "'"), kUsage) << output_;
  EXPECT_THAT(output_, HasSubstr("--out"));
}

TEST_F(FaultsTest, NonNumericFocalLengthIsUsage) {
  const fs::path k = WriteJson("keys.json", good_);
  EXPECT_EQ(Lift(k, "--focal-px abc"), kUsage) << output_;
  EXPECT_THAT(output_, HasSubstr("--focal-px"));
  ExpectNoCompletePoses();
}

TEST_F(FaultsTest, ConflictingCameraOptionsAreUsage) {
  const fs::path k = WriteJson("keys.json", good_);
  EXPECT_EQ(Lift(k, "--focal-px 800 --fov-deg 60"), kUsage) << output_;
  ExpectNoCompletePoses();
}

// --- unreadable, empty, truncated, corrupted keypoint files: exit 3 ---

TEST_F(FaultsTest, MissingKeypointFile) {
  ExpectInputError(Lift(dir_ / "nothere.json"), {"nothere.json"});
}

TEST_F(FaultsTest, EmptyKeypointFile) {
  ExpectInputError(Lift(Write("empty.json", "")), {"empty.json"});
}

TEST_F(FaultsTest, KeypointPathIsAFolderWithNothingInIt) {
  fs::create_directories(dir_ / "nothing");
  ExpectInputError(Lift(dir_ / "nothing"), {"nothing"});
}

TEST_F(FaultsTest, TruncatedKeypointJson) {
  const std::string text = good_.dump(1);
  ExpectInputError(Lift(Write("trunc.json", text.substr(0, text.size() / 2))),
                   {"trunc.json", "malformed JSON at byte"});
}

TEST_F(FaultsTest, CorruptedKeypointJson) {
  std::string text = good_.dump(1);
  for (size_t i = text.size() / 3; i < text.size() / 3 + 16; ++i) text[i] = '\x07';
  ExpectInputError(Lift(Write("corrupt.json", text)),
                   {"corrupt.json: not a JSON text file (byte ", " is 0x07; line ", ", near frames["});
}

TEST_F(FaultsTest, BinaryFileAsKeypoints) {
  std::string bytes;
  for (int i = 0; i < 512; ++i) bytes += static_cast<char>((i * 131 + 7) & 0xff);
  ExpectInputError(Lift(Write("binary.json", bytes)),
                   {"binary.json: not a JSON text file (byte 1 is 0x07"});
}

// A NUL byte was read by nlohmann as the end of the input ("unexpected end
// of input") before the audit fixes; a binary file is now named as such,
// with its first offending byte, by every JSON reader.
TEST_F(FaultsTest, NulFirstByteIsNotJsonText) {
  ExpectInputError(Lift(Write("nul.json", std::string("\0\x01\x02\x03binary", 10))),
                   {"nul.json: not a JSON text file (byte 1 is 0x00; line 1, column 1",
                    "expected UTF-8 JSON text"});
  EXPECT_THAT(output_, Not(HasSubstr("unexpected end of input")));
}

TEST_F(FaultsTest, BinaryFilesAreNotJsonText) {
  // A UTF-8 character where JSON has none is a syntax error, not binary.
  ExpectInputError(Lift(Write("utf8.json", "{\"image_size\": [640, 480], \xc3\xa9}")),
                   {"utf8.json: malformed JSON at byte"});
  EXPECT_THAT(output_, Not(HasSubstr("not a JSON text file")));
  ExpectInputError(Lift(Write("image.json", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16))),
                   {"image.json: not a JSON text file (byte 1 is 0x89", "UTF-8"});
  // A NUL after the first bytes of a document.
  const std::string text = good_.dump(1);
  ExpectInputError(Lift(Write("cut.json", text.substr(0, 40) + std::string(8, '\0'))),
                   {"cut.json: not a JSON text file (byte 41 is 0x00", "line "});
  // The same reader behind the other JSON inputs (skeleton, calibration, init, poses).
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--skeleton '" + Write("body.json", std::string("\0{}", 3)).string() + "'"),
                   {"body.json: not a JSON text file (byte 1 is 0x00"});
  // A whole document followed by a NUL and more bytes (accepted before the
  // audit fixes: the parse stopped at the NUL).
  ExpectInputError(Lift(Write("tail.json", text + std::string("\0\xff\xfe", 3))),
                   {"tail.json: not a JSON text file (byte " + std::to_string(text.size() + 1) +
                        " is 0x00",
                    "near the end of the document"});
}

TEST_F(FaultsTest, MalformedJsonNamesLineAndColumn) {
  ExpectInputError(Lift(Write("bad.json", "{\"image_size\": [640, 480],\n \"frames\": [{]}\n")),
                   {"bad.json", "line 2", "column"});
}

// --- bad coordinates: exit 3 naming the frame and the joint ---

TEST_F(FaultsTest, NaNCoordinateIsMalformedJson) {
  // JSON has no NaN: the literal is a syntax error at its place.
  std::string text = WithJoint(2, "left_knee", {1.0, 2.0}).dump();
  const std::string from = "[1.0,2.0]";
  text.replace(text.find(from), from.size(), "[NaN, 2.0]");
  ExpectInputError(Lift(Write("nan.json", text)), {"nan.json", "frames[2].joints.left_knee"});
}

TEST_F(FaultsTest, InfiniteCoordinate) {
  std::string text = WithJoint(3, "right_wrist", {1.0, 2.0}).dump();
  const std::string from = "[1.0,2.0]";
  text.replace(text.find(from), from.size(), "[1e999, 2.0]");
  ExpectInputError(Lift(Write("inf.json", text)),
                   {"inf.json", "frames[3].joints.right_wrist", "finite"});
}

TEST_F(FaultsTest, MissingCoordinate) {
  ExpectInputError(Lift(WriteJson("short.json", WithJoint(1, "head", {320.0}))),
                   {"short.json", "frames[1].joints.head", "[x, y]"});
}

TEST_F(FaultsTest, NonNumericCoordinate) {
  ExpectInputError(Lift(WriteJson("text.json", WithJoint(4, "pelvis", {"a", 1}))),
                   {"text.json", "frames[4].joints.pelvis"});
}

TEST_F(FaultsTest, JointOutsideTheImage) {
  ExpectInputError(Lift(WriteJson("outside.json", WithJoint(2, "left_wrist", {700.0, 20.0}))),
                   {"outside.json", "left_wrist", "frame index 2", "640x480"});
}

TEST_F(FaultsTest, NegativeCoordinate) {
  ExpectInputError(Lift(WriteJson("neg.json", WithJoint(0, "right_ankle", {-5.0, 20.0}))),
                   {"neg.json", "right_ankle", "frame index 0"});
}

TEST_F(FaultsTest, UnknownJointName) {
  ExpectInputError(Lift(WriteJson("name.json", WithJoint(0, "left_knuckle", {10.0, 20.0}))),
                   {"name.json", "left_knuckle"});
}

TEST_F(FaultsTest, RepeatedFrameIndex) {
  json j = good_;
  j["frames"][3]["index"] = j["frames"][1]["index"];
  ExpectInputError(Lift(WriteJson("repeat.json", j)), {"repeat.json", "frames[3]"});
}

TEST_F(FaultsTest, NegativeFrameIndex) {
  json j = good_;
  j["frames"][2]["index"] = -4;
  ExpectInputError(Lift(WriteJson("negidx.json", j)), {"negidx.json", "frames[2].index"});
}

TEST_F(FaultsTest, ZeroImageSize) {
  json j = good_;
  j["image_size"] = {0, 480};
  ExpectInputError(Lift(WriteJson("size.json", j)), {"size.json", "image_size"});
}

TEST_F(FaultsTest, NoFrames) {
  json j = good_;
  j.erase("frames");
  ExpectInputError(Lift(WriteJson("noframes.json", j)), {"noframes.json", "frames"});
}

// Every joint of a frame on one pixel: the skeleton points straight at the
// camera there. Lifting must either succeed or fail as an input error; it
// must not crash or report an internal error.
TEST_F(FaultsTest, CoincidentJointsDoNotCrash) {
  json j = good_;
  for (auto& [name, value] : j["frames"][2]["joints"].items()) value = {320.0, 240.0, 1.0};
  const int code = Lift(WriteJson("coincident.json", j));
  EXPECT_TRUE(code == 0 || code == kInput) << code << ": " << output_;
  EXPECT_THAT(output_, Not(HasSubstr("internal error")));
  if (code != 0) ExpectNoCompletePoses();
}

TEST_F(FaultsTest, AllJointsMissingInEveryFrame) {
  json j = good_;
  for (auto& f : j["frames"]) f["joints"] = json::object();
  ExpectInputError(Lift(WriteJson("empty_frames.json", j)),
                   {"empty_frames.json: nobody to lift",
                    "none of its " + std::to_string(j["frames"].size()) + " frames has a joint"});
  // Nor in the paper's frame-by-frame lifting.
  ExpectInputError(Lift(WriteJson("empty_frames.json", j), "--root first-frame-reference --signs paper"),
                   {"empty_frames.json: nobody to lift"});
  // Nor with lengths from the video (estimated before the lifting).
  ExpectInputError(Lift(WriteJson("empty_frames.json", j), "--lengths-from-video"),
                   {"empty_frames.json: nobody to lift"});
  // The performer from frame 3 on, its right forearm first seen on frame 4:
  // the paper's root scale is set on the first frame that can set it.
  json late = good_;
  for (int t = 0; t < 3; ++t) late["frames"][t]["joints"] = json::object();
  late["frames"][3]["joints"].erase("right_wrist");
  ASSERT_EQ(Lift(WriteJson("late.json", late), "--root first-frame-reference --signs paper"), 0)
      << output_;
  EXPECT_THAT(output_, HasSubstr("root scale of the first frame"));
  fs::remove_all(Out());
  for (auto& f : late["frames"]) f["joints"].erase("right_wrist");
  ExpectInputError(Lift(WriteJson("late.json", late), "--root first-frame-reference --signs paper"),
                   {"late.json: no frame can set the root scale; the first with someone in it: "
                    "frame 3: cannot set the root scale: segment right_lower_arm"});
}

// --- camera: exit 3 ---

TEST_F(FaultsTest, ZeroFocalLength) {
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--focal-px 0"), {"focal length", "got 0"});
}

TEST_F(FaultsTest, NegativeFocalLength) {
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--focal-px -800"), {"focal length", "-800"});
}

TEST_F(FaultsTest, FieldOfViewOutOfRange) {
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--fov-deg 180"), {"field of view", "180"});
}

TEST_F(FaultsTest, MalformedCalibrationFile) {
  const fs::path k = WriteJson("keys.json", good_);
  const fs::path c = Write("calibration.json", "{\"k\": ");
  ExpectInputError(Lift(k, "--calibration '" + c.string() + "'"), {"calibration.json"});
}

TEST_F(FaultsTest, CalibrationWithNegativeK) {
  const fs::path k = WriteJson("keys.json", good_);
  const fs::path c = WriteJson("calibration.json", json{{"k", -0.001}});
  ExpectInputError(Lift(k, "--calibration '" + c.string() + "'"), {"k"});
}

// --- skeleton file: exit 3 naming the segment ---

TEST_F(FaultsTest, SkeletonWithASegmentMissing) {
  json s = SkeletonToJson(projected_.skeleton);
  s["lengths"].erase("left_thigh");
  const fs::path k = WriteJson("keys.json", good_);
  const fs::path sk = WriteJson("body.json", s);
  ExpectInputError(Lift(k, "--skeleton '" + sk.string() + "'"), {"body.json", "left_thigh"});
}

TEST_F(FaultsTest, SkeletonWithZeroLength) {
  json s = SkeletonToJson(projected_.skeleton);
  s["lengths"]["right_upper_arm"] = 0;
  const fs::path k = WriteJson("keys.json", good_);
  const fs::path sk = WriteJson("body.json", s);
  ExpectInputError(Lift(k, "--skeleton '" + sk.string() + "'"),
                   {"body.json", "lengths.right_upper_arm", "positive"});
}

TEST_F(FaultsTest, SkeletonWithNegativeLength) {
  json s = SkeletonToJson(projected_.skeleton);
  s["lengths"]["left_leg"] = -0.4;
  const fs::path k = WriteJson("keys.json", good_);
  const fs::path sk = WriteJson("body.json", s);
  ExpectInputError(Lift(k, "--skeleton '" + sk.string() + "'"),
                   {"body.json", "lengths.left_leg", "-0.4"});
}

TEST_F(FaultsTest, SkeletonWithUnknownSegment) {
  json s = SkeletonToJson(projected_.skeleton);
  s["lengths"]["tail"] = 0.3;
  const fs::path k = WriteJson("keys.json", good_);
  const fs::path sk = WriteJson("body.json", s);
  ExpectInputError(Lift(k, "--skeleton '" + sk.string() + "'"), {"body.json", "tail"});
}

TEST_F(FaultsTest, NegativeHeight) {
  const fs::path k = WriteJson("keys.json", good_);
  const int code = Lift(k, "--height-m -1.7");
  EXPECT_EQ(code, kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("-1.7"));
  ExpectNoCompletePoses();
}

// --- BVH (monocap project): exit 3 naming the file and the line ---

class BvhFaultsTest : public FaultsTest {
 protected:
  std::string GoodBvh() const {
    return FormatBvh(BvhFromLifted(projected_.TruthFrames(), projected_.skeleton, 30.0));
  }
  int Project(const fs::path& bvh) {
    return Run("project '" + bvh.string() + "' -o '" + Out().string() + "'");
  }
};

TEST_F(BvhFaultsTest, GoodBvhProjects) {
  ASSERT_EQ(Project(Write("good.bvh", GoodBvh())), 0) << output_;
}

TEST_F(BvhFaultsTest, BadChannelCount) {
  std::string text = GoodBvh();
  const std::string from = "CHANNELS 3 Zrotation";
  text.replace(text.find(from), from.size(), "CHANNELS 4 Zrotation");
  EXPECT_EQ(Project(Write("channels.bvh", text)), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("channels.bvh:"));
  EXPECT_THAT(output_, HasSubstr("CHANNELS"));
  EXPECT_FALSE(fs::exists(Out() / "truth.json"));
}

TEST_F(BvhFaultsTest, WrongValueCountInAFrame) {
  std::string text = GoodBvh();
  text.erase(text.find_last_of(' '));  // drop the last value of the last frame
  text += "\n";
  EXPECT_EQ(Project(Write("values.bvh", text)), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("values.bvh:"));
  EXPECT_THAT(output_, HasSubstr("frame"));
}

TEST_F(BvhFaultsTest, TruncatedBvh) {
  const std::string text = GoodBvh();
  EXPECT_EQ(Project(Write("trunc.bvh", text.substr(0, text.size() / 3))), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("trunc.bvh:"));
}

TEST_F(BvhFaultsTest, EmptyBvh) {
  EXPECT_EQ(Project(Write("empty.bvh", "")), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("empty.bvh"));
}

TEST_F(BvhFaultsTest, NonFiniteBvhValue) {
  std::string text = GoodBvh();
  const size_t motion = text.find("Frame Time:");
  const size_t line = text.find('\n', motion) + 1;
  text.replace(line, text.find(' ', line) - line, "nan");
  EXPECT_EQ(Project(Write("nan.bvh", text)), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("nan.bvh:"));
  EXPECT_THAT(output_, HasSubstr("non-finite"));
}

TEST_F(BvhFaultsTest, HugeValueIsNamed) {
  // 1e20: a double keeps no centimetre of it, and every joint projected to
  // one point with exit 0 (session 18's robustness review).
  std::string text = GoodBvh();
  const size_t motion = text.find("Frame Time:");
  const size_t line = text.find('\n', motion) + 1;
  text.replace(line, text.find(' ', line) - line, "1e20");
  EXPECT_EQ(Project(Write("huge.bvh", text)), kInput) << output_;
  EXPECT_THAT(output_, AllOf(HasSubstr("huge.bvh:"), HasSubstr("'1e20' in frame 0"),
                             HasSubstr("beyond")));
  EXPECT_FALSE(fs::exists(Out() / "truth.json"));
}

TEST_F(BvhFaultsTest, MissingBvh) {
  EXPECT_EQ(Project(dir_ / "nothere.bvh"), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("nothere.bvh"));
}

// --- OpenPose folders: stray files, gaps, a corrupt frame ---

class OpenPoseFaultsTest : public FaultsTest {
 protected:
  // BODY_25 file for frame `i` of the good sequence (direct joints only).
  std::string OpenPoseFrame(size_t i) const { return OpenPoseFile({OpenPosePerson(i)}); }
  static std::string OpenPoseFile(const std::vector<json>& people) {
    return json{{"version", 1.3}, {"people", people}}.dump();
  }
  // The performer of frame `i` as an OpenPose person; or someone else, made
  // from it by scaling about its pelvis and shifting.
  json OpenPosePerson(size_t i, double scale = 1, double dx = 0) const {
    static const std::vector<std::pair<std::string, int>> kBody25 = {
        {"head", 0},           {"neck_base", 1},  {"right_shoulder", 2}, {"right_elbow", 3},
        {"right_wrist", 4},    {"left_shoulder", 5}, {"left_elbow", 6},  {"left_wrist", 7},
        {"pelvis", 8},         {"right_hip", 9},  {"right_knee", 10},    {"right_ankle", 11},
        {"left_hip", 12},      {"left_knee", 13}, {"left_ankle", 14}};
    std::vector<double> v(75, 0.0);
    const Keypoints2D& f = projected_.keypoints.frames[i].joints;
    const Eigen::Vector2d pelvis = f[kPelvis]->px;
    for (const auto& [name, index] : kBody25) {
      const auto& p = f[JointFromName(name)];
      if (!p) continue;
      const Eigen::Vector2d q = pelvis + scale * (p->px - pelvis) + Eigen::Vector2d(dx, 0);
      v[3 * index] = q.x();
      v[3 * index + 1] = q.y();
      v[3 * index + 2] = 0.9;
    }
    return {{"person_id", {-1}}, {"pose_keypoints_2d", v}};
  }
  static std::string Name(int frame) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "video_%012d_keypoints.json", frame);
    return buf;
  }
  fs::path Folder() const { return dir_ / "openpose"; }
};

TEST_F(OpenPoseFaultsTest, StrayFileIsIgnoredAndGapsAreKept) {
  for (int i : {0, 1, 2, 5}) Write("openpose/" + Name(i), OpenPoseFrame(i));
  Write("openpose/notes.txt", "not a frame");
  Write("openpose/desktop.ini", "\x01\x02");
  ASSERT_EQ(Lift(Folder(), "--image-size 640x480"), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  const json j = json::parse(in);
  std::vector<int> indices;
  for (const auto& f : j["frames"]) indices.push_back(f["index"].get<int>());
  EXPECT_EQ(indices, (std::vector<int>{0, 1, 2, 5}));
}

TEST_F(OpenPoseFaultsTest, SeveralPeopleThePerformerIsFollowed) {
  // A bystander 170 px to the side, listed first: smaller than the performer
  // on frames 0-2, larger on 3-5; on frame 4 the detector misses the performer.
  const int n = static_cast<int>(projected_.keypoints.frames.size());
  for (int i = 0; i < n; ++i) {
    std::vector<json> people{OpenPosePerson(i, i < 3 ? 0.9 : 1.02, -170)};
    if (i != 4) people.push_back(OpenPosePerson(i));
    Write("openpose/" + Name(i), OpenPoseFile(people));
  }
  // Each frame's pelvis x as lifted, or null.
  const auto pelvis_x = [&] {
    std::ifstream in(Out() / "poses.json");
    const json j = json::parse(in);
    std::vector<json> xs;
    for (const auto& f : j["frames"]) {
      const json& p = f["joints"]["pelvis"];
      xs.push_back(p.value("valid", false) ? json(std::round(p["image"][0].get<double>()))
                                           : json(nullptr));
    }
    return std::make_pair(xs, j["metadata"]);
  };
  std::vector<json> performer, bystander;
  for (int i = 0; i < n; ++i) {
    performer.push_back(std::round(projected_.keypoints.frames[i].joints[kPelvis]->px.x()));
    bystander.push_back(std::round(projected_.keypoints.frames[i].joints[kPelvis]->px.x() - 170));
  }
  // The lifted 2D as read (no smoothing across the frames).
  ASSERT_EQ(Lift(Folder(), "--image-size 640x480 --smooth-2d none"), 0) << output_;
  auto [xs, meta] = pelvis_x();
  std::vector<json> expected = performer;
  expected[4] = nullptr;  // left empty rather than given the bystander's joints
  EXPECT_EQ(xs, expected);
  EXPECT_EQ(meta["people"]["rule"], "follow");
  EXPECT_EQ(meta["people"]["frames_with_several_people"], n - 1);
  EXPECT_EQ(meta["people"]["frames_left_empty"], 1);
  EXPECT_THAT(output_, HasSubstr("the performer followed (1 frames without it left empty"));
  // Each frame's largest: the bystander from frame 3 on.
  ASSERT_EQ(Lift(Folder(), "--image-size 640x480 --smooth-2d none --person largest"), 0)
      << output_;
  std::tie(xs, meta) = pelvis_x();
  expected = performer;
  for (int i = 3; i < n; ++i) expected[i] = bystander[i];
  EXPECT_EQ(xs, expected);
  EXPECT_EQ(meta["people"]["rule"], "largest");
  fs::remove_all(Out());
  ExpectInputError(Lift(Folder(), "--image-size 640x480 --person biggest"),
                   {"--person", "biggest", "follow or largest"});
}

TEST_F(OpenPoseFaultsTest, CorruptFrameFileIsNamed) {
  for (int i : {0, 1, 2}) Write("openpose/" + Name(i), OpenPoseFrame(i));
  const std::string text = OpenPoseFrame(3);
  Write("openpose/" + Name(3), text.substr(0, text.size() - 10));
  ExpectInputError(Lift(Folder(), "--image-size 640x480"), {Name(3)});
}

TEST_F(OpenPoseFaultsTest, WrongKeypointCountIsNamed) {
  Write("openpose/" + Name(0), OpenPoseFrame(0));
  Write("openpose/" + Name(1),
        json{{"people", {{{"pose_keypoints_2d", std::vector<double>(74, 1.0)}}}}}.dump());
  ExpectInputError(Lift(Folder(), "--image-size 640x480"), {Name(1), "74"});
}

TEST_F(OpenPoseFaultsTest, MissingImageSizeIsExplained) {
  Write("openpose/" + Name(0), OpenPoseFrame(0));
  ExpectInputError(Lift(Folder()), {"--image-size"});
}

TEST_F(OpenPoseFaultsTest, BadImageSizeIsExplained) {
  Write("openpose/" + Name(0), OpenPoseFrame(0));
  ExpectInputError(Lift(Folder(), "--image-size 640by480"), {"--image-size", "640by480"});
}

TEST_F(OpenPoseFaultsTest, FolderWithoutFramesIsNamed) {
  Write("openpose/readme.txt", "nothing here");
  ExpectInputError(Lift(Folder(), "--image-size 640x480"), {"openpose"});
}

// --- Limits and paths found by session 18's robustness review ---

TEST_F(FaultsTest, FrameCountOptionsHaveAnUpperBound) {
  const fs::path k = WriteJson("keys.json", good_);
  // Were a segmentation fault and "internal error: cannot create std::vector".
  ExpectInputError(Lift(k, "--torso-lean-window 2147483646"),
                   {"torso lean half window must be at most 1000000 frames"});
  ExpectInputError(Lift(k, "--signs online --online-lag 2147483646"),
                   {"online lag must be at most 1000000 frames"});
  ExpectInputError(Lift(k, "--smooth-sigma 1e10"), {"at most 100000 frames"});
  EXPECT_FALSE(fs::exists(Out())) << "no output folder, no spill file";
  ExpectInputError(Run("demo -o '" + Out().string() + "' --frames 2147483647"),
                   {"at most 100000 frames"});
  ExpectInputError(Run("demo -o '" + Out().string() + "' --noise-px 100"), {"--noise-px", "100"});
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(FaultsTest, OutputThatIsNoRegularFileIsRefusedAndALinksFileWritten) {
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Lift(k), 0) << output_;
  const fs::path poses = Out() / "poses.json";
  // A FIFO (or a device) would have been replaced by a plain file.
  const fs::path fifo = dir_ / "fifo.md";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_EQ(Run("eval '" + poses.string() + "' --truth '" + poses.string() + "' --markdown '" +
                fifo.string() + "'"),
            kInput);
  EXPECT_THAT(output_, AllOf(HasSubstr("fifo.md"), HasSubstr("not a regular file")));
  EXPECT_TRUE(fs::is_fifo(fifo));
  // A symbolic link: the file it names is written, the link kept.
  const fs::path target = dir_ / "target.md", link = dir_ / "link.md";
  Write("target.md", "old");
  fs::create_symlink(target, link);
  ASSERT_EQ(Run("eval '" + poses.string() + "' --truth '" + poses.string() + "' --markdown '" +
                link.string() + "'"),
            0)
      << output_;
  EXPECT_TRUE(fs::is_symlink(link));
  std::ifstream in(target);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("average pixel error"));
  // A relative link to a file not there yet: created, the link kept.
  const fs::path dangling = dir_ / "dangling.md";
  fs::create_symlink("made.md", dangling);
  ASSERT_EQ(Run("eval '" + poses.string() + "' --truth '" + poses.string() + "' --markdown '" +
                dangling.string() + "'"),
            0)
      << output_;
  EXPECT_TRUE(fs::is_symlink(dangling));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "made.md"));
  // One bad output path: neither output written (the JSON was, before).
  fs::create_directory(dir_ / "a_folder");
  EXPECT_EQ(Run("eval '" + poses.string() + "' --truth '" + poses.string() + "' --json '" +
                (dir_ / "ok.json").string() + "' --markdown '" + (dir_ / "a_folder").string() +
                "'"),
            kInput);
  EXPECT_FALSE(fs::exists(dir_ / "ok.json"));
  // An output folder given as a dangling link: made where it points.
  fs::create_symlink("made_folder", dir_ / "folder_link");
  ASSERT_EQ(Run("lift '" + k.string() + "' -o '" + (dir_ / "folder_link").string() + "'"), 0)
      << output_;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "made_folder" / "poses.json"));
  // A lifting that fails leaves no empty folder.
  const fs::path nobody = Write("000003.json", "[]");
  EXPECT_EQ(Run("lift '" + nobody.string() + "' -o '" + (dir_ / "nobody_out").string() +
                "' --image-size 640x480"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("000003.json"));
  EXPECT_FALSE(fs::exists(dir_ / "nobody_out"));
}

TEST_F(FaultsTest, CalibrationOfAnotherImageSizeIsNamed) {
  const fs::path k = WriteJson("keys.json", good_);
  const fs::path c = WriteJson("cal.json", {{"k", 1.0 / 850}, {"image_size", {1920, 1080}}});
  ExpectInputError(Lift(k, "--calibration '" + c.string() + "'"),
                   {"cal.json: image_size", "1920x1080", "640x480"});
  const fs::path bad = WriteJson("bad.json", {{"k", 1.0 / 850}, {"image_size", {-1, 5}}});
  ExpectInputError(Lift(k, "--calibration '" + bad.string() + "'"), {"bad.json: image_size"});
  const fs::path far = WriteJson("far.json", {{"k", 1e-10}, {"image_size", {640, 480}}});
  ExpectInputError(Lift(k, "--calibration '" + far.string() + "'"), {"far.json: k:"});
  ExpectInputError(Run("calibrate '" + k.string() + "' -o '" + (dir_ / "c.json").string() +
                       "' --marking-sigma-px 0"),
                   {"--marking-sigma-px", "0.01 to 100"});
}

TEST_F(FaultsTest, SkeletonHeightAndCoincidentJointsAreNamed) {
  const fs::path k = WriteJson("keys.json", good_);
  json sk = SkeletonToJson(projected_.skeleton);
  sk["units"] = "relative";
  sk["height_m"] = 170;
  ExpectInputError(Lift(k, "--skeleton '" + WriteJson("tall.json", sk).string() + "'"),
                   {"tall.json: height_m", "170", "0.2 to 3"});
  // A forearm of zero length in the frame was averaged with the other: both half.
  const json& wrist = good_["frames"][0]["joints"]["left_elbow"];
  ExpectInputError(Lift(WriteJson("same.json", WithJoint(0, "left_wrist", wrist)),
                        "--lengths-from-frame 0"),
                   {"same.json", "--lengths-from-frame 0", "left_lower_arm has zero length"});
  ExpectInputError(Lift(k, "--image-size 640x480x3"), {"--image-size", "640x480x3"});
  ExpectInputError(Lift(k, "--image-size +640x+480"), {"--image-size"});
}

TEST_F(FaultsTest, EvalNamesAJointNeverValid) {
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Lift(k), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  json truth = json::parse(in);
  for (auto& f : truth["frames"]) f["joints"]["head"]["valid"] = false;
  const fs::path t = WriteJson("truth_nohead.json", truth);
  EXPECT_EQ(Run("eval '" + (Out() / "poses.json").string() + "' --truth '" + t.string() + "'"),
            kInput);
  EXPECT_THAT(output_, AllOf(HasSubstr("never valid: head (the truth)")));
  // The truth of another video's size.
  for (auto& f : truth["frames"]) f["joints"]["head"]["valid"] = true;
  truth["metadata"]["camera"]["image_size"] = {1920, 1080};
  const fs::path big = WriteJson("truth_1920.json", truth);
  EXPECT_EQ(Run("eval '" + (Out() / "poses.json").string() + "' --truth '" + big.string() + "'"),
            kInput);
  EXPECT_THAT(output_, AllOf(HasSubstr("truth_1920.json: metadata.camera.image_size is 1920x1080"),
                             HasSubstr("640x480")));
}

TEST_F(FaultsTest, VideoCommandsCheckBeforeTheLongRun) {
  const fs::path s = dir_ / "s";
  ASSERT_EQ(Run("synth --spiral --frames 8 --lead-in-frames 2 -o '" + s.string() + "'"), 0)
      << output_;
  const std::string video = (s / "video.mp4").string(), init = (s / "init.json").string(),
                    truth = (s / "truth.json").string();
  const auto baselines = [&](const std::string& extra, const std::string& truth_file) {
    return Run("baselines '" + video + "' --init '" + init + "' --truth '" + truth_file +
               "' -o '" + Out().string() + "' --frames 3 --methods lk " + extra);
  };
  EXPECT_EQ(baselines("--threads 70000", truth), kInput);  // was a segmentation fault
  EXPECT_THAT(output_, HasSubstr("--threads: expected 1 to 256"));
  EXPECT_EQ(baselines("--lk-window 100001", truth), kInput);  // was an internal error
  EXPECT_THAT(output_, HasSubstr("--lk-window: 100001; expected an odd number of pixels, 5 to 255"));
  // The flags are named, not the library's fields (until session 22:
  // "box_fraction must be in (0, 1]").
  EXPECT_EQ(baselines("--box-fraction 2", truth), kInput);
  EXPECT_THAT(output_, HasSubstr("--box-fraction: 2; expected a fraction of the person's height"));
  EXPECT_EQ(baselines("--lk-levels 0", truth), kInput);
  EXPECT_THAT(output_, HasSubstr("--lk-levels: 0; expected 1 to 8 pyramid levels"));
  EXPECT_EQ(baselines("--dis-preset slow", truth), kInput);
  EXPECT_THAT(output_, HasSubstr("--dis-preset: \"slow\"; expected medium, fast or ultrafast"));
  EXPECT_EQ(baselines("--lost-fraction -1", truth), kInput);  // after every tracker had run
  EXPECT_THAT(output_, HasSubstr("--lost-fraction: -1; expected a fraction of the person's "
                                 "height, more than 0 and at most 1"));
  EXPECT_EQ(baselines("--lost-fraction 1e308", truth), kInput);  // printed "inf%" (session 23)
  EXPECT_EQ(baselines("--height-px 1e-300", truth), kInput);     // a 300-digit percentage
  EXPECT_THAT(output_, HasSubstr("--height-px: 1e-300; expected the person's height in pixels, 16"));
  EXPECT_EQ(baselines("--scale nan", truth), kInput);
  EXPECT_THAT(output_, HasSubstr("--scale: nan; expected a resizing factor"));
  std::ifstream in(truth);
  json shifted = json::parse(in);
  for (auto& f : shifted["frames"]) f["index"] = f["index"].get<int>() + 1000;
  const fs::path other = WriteJson("other_truth.json", shifted);
  EXPECT_EQ(baselines("", other.string()), kInput);
  EXPECT_THAT(output_, HasSubstr("no frame among those to be tracked (0 to 2)"));
  EXPECT_EQ(Run("report '" + truth + "' --truth '" + other.string() + "' -o '" +
                Out().string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("other_truth.json: no frame index in common"));
  EXPECT_EQ(Run("report '" + truth + "' -o '" + Out().string() + "' --max-frames 0"), kInput);
  EXPECT_FALSE(fs::exists(Out())) << "every check before the output folder";
  // synth: an odd size came out a pixel smaller than its init.json said.
  EXPECT_EQ(Run("synth --spiral --frames 8 --lead-in-frames 2 --width 641 --height 481 -o '" +
                Out().string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("--width/--height: 641x481; expected even sizes"));
  EXPECT_EQ(Run("synth --spiral --frames 8 --lead-in-frames 2 --fps 1e9 -o '" +
                Out().string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("--fps: 1e+09; expected 1 to 1000 frames per second"));
  EXPECT_FALSE(fs::exists(Out()));
}

// The COCO-17 point a detector writes for each of our joints it has (the
// head at the nose; eyes and ears left unseen).
const std::vector<std::pair<int, std::string>>& CocoPointsOfOurJoints() {
  static const std::vector<std::pair<int, std::string>> points = {
      {0, "head"},        {5, "left_shoulder"}, {6, "right_shoulder"}, {7, "left_elbow"},
      {8, "right_elbow"}, {9, "left_wrist"},    {10, "right_wrist"},   {11, "left_hip"},
      {12, "right_hip"},  {13, "left_knee"},    {14, "right_knee"},    {15, "left_ankle"},
      {16, "right_ankle"}};
  return points;
}

// --- MMPose predictions ---

TEST_F(FaultsTest, MmposeVideoPredictionsAreLifted) {
  // The good sequence as MMPose's inferencer writes a video's predictions
  // (COCO-17 points as [x, y] with keypoint_scores; eyes and ears unseen).
  const auto& kCoco = CocoPointsOfOurJoints();
  json frames = json::array();
  const int n = static_cast<int>(projected_.keypoints.frames.size());
  for (int i = 0; i < n; ++i) {
    json xy = json::array(), scores = json::array();
    for (int p = 0; p < 17; ++p) {
      xy.push_back({0.0, 0.0});
      scores.push_back(0.0);
    }
    for (const auto& [index, name] : kCoco) {
      const auto& point = projected_.keypoints.frames[i].joints[JointFromName(name)];
      if (!point) continue;
      xy[index] = {point->px.x(), point->px.y()};
      scores[index] = 0.9;
    }
    frames.push_back({{"frame_id", i}, {"instances", {{{"keypoints", xy}, {"keypoint_scores", scores}}}}});
  }
  const fs::path path = Write("preds.json", frames.dump());
  ExpectInputError(Lift(path), {"preds.json", "MMPose files carry no image size", "--image-size"});
  ASSERT_EQ(Lift(path, "--image-size 640x480 --smooth-2d none"), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  const json j = json::parse(in);
  ASSERT_EQ(static_cast<int>(j["frames"].size()), n);
  EXPECT_TRUE(j["metadata"]["complete"].get<bool>());
  for (int i = 0; i < n; i += 7) {
    const auto& truth = projected_.keypoints.frames[i].joints[kLeftWrist];
    ASSERT_TRUE(truth.has_value());
    const json& wrist = j["frames"][i]["joints"]["left_wrist"]["image"];
    EXPECT_NEAR(wrist[0].get<double>(), truth->px.x(), 1e-6) << "frame " << i;
    EXPECT_NEAR(wrist[1].get<double>(), truth->px.y(), 1e-6) << "frame " << i;
  }
  fs::remove_all(Out());
  frames[3]["frame_id"] = 2;
  ExpectInputError(Lift(Write("dup.json", frames.dump()), "--image-size 640x480"),
                   {"dup.json", "[3].frame_id", "frame index 2 repeats [2].frame_id"});
}

TEST_F(FaultsTest, OpenPifPafVideoPredictionsAreLifted) {
  // The good sequence as openpifpaf.video --json-output writes it: one line
  // per frame, "frame" counted from 1, COCO-17 triples (eyes and ears not
  // found: 0, 0, 0).
  const auto& kCoco = CocoPointsOfOurJoints();
  const int n = static_cast<int>(projected_.keypoints.frames.size());
  std::vector<json> lines;
  for (int i = 0; i < n; ++i) {
    json values = json::array();
    for (int k = 0; k < 51; ++k) values.push_back(0.0);
    for (const auto& [index, name] : kCoco) {
      const auto& point = projected_.keypoints.frames[i].joints[JointFromName(name)];
      if (!point) continue;
      values[3 * index] = point->px.x();
      values[3 * index + 1] = point->px.y();
      values[3 * index + 2] = 0.9;
    }
    lines.push_back({{"frame", i + 1},
                     {"predictions", {{{"keypoints", values}, {"bbox", {0, 0, 10, 10}},
                                       {"score", 0.8}, {"category_id", 1}}}}});
  }
  const auto text = [&] {
    std::string t;
    for (const json& line : lines) t += line.dump() + "\n";
    return t;
  };
  const fs::path path = Write("clip.mp4.openpifpaf.json", text());
  ExpectInputError(Lift(path), {"clip.mp4.openpifpaf.json", "OpenPifPaf files carry no image size",
                                "--image-size"});
  ASSERT_EQ(Lift(path, "--image-size 640x480 --smooth-2d none"), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  const json j = json::parse(in);
  ASSERT_EQ(static_cast<int>(j["frames"].size()), n);
  EXPECT_TRUE(j["metadata"]["complete"].get<bool>());
  for (int i = 0; i < n; i += 7) {
    const auto& truth = projected_.keypoints.frames[i].joints[kLeftWrist];
    ASSERT_TRUE(truth.has_value());
    EXPECT_EQ(j["frames"][i]["index"].get<int>(), i) << "\"frame\": " << i + 1;
    const json& wrist = j["frames"][i]["joints"]["left_wrist"]["image"];
    EXPECT_NEAR(wrist[0].get<double>(), truth->px.x(), 1e-6) << "frame " << i;
    EXPECT_NEAR(wrist[1].get<double>(), truth->px.y(), 1e-6) << "frame " << i;
  }
  fs::remove_all(Out());
  lines[3]["frame"] = 3;
  ExpectInputError(Lift(Write("dup.openpifpaf.json", text()), "--image-size 640x480"),
                   {"dup.openpifpaf.json", "line 4: frame", "frame 3 repeats line 3"});
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(FaultsTest, NobodyToLiftAndAnotherLayoutAreNamed) {
  // A detector's output with nobody in it (MMPose's demo script on an
  // image without anyone; every point below the confidence), and a model of
  // another 17-point layout (an animal's), whose points are no person's.
  const fs::path empty = Write("results_000009.json", R"({"instance_info": []})");
  ExpectInputError(Lift(empty, "--image-size 640x480"),
                   {"results_000009.json: nobody to lift", "none of its 1 frame has a joint"});
  EXPECT_FALSE(fs::exists(Out())) << "a failed lift leaves no folder it made";
  // A failure found once the output folder exists (a head alone sets no
  // root depth) removes it, and the parents it made for it, through a link
  // and "..", but no folder that was there.
  json head_only = good_;
  for (auto& f : head_only["frames"]) f["joints"] = {{"head", {100.0, 100.0}}};
  const fs::path head = WriteJson("head_only.json", head_only);
  EXPECT_EQ(Run("lift '" + head.string() + "' -o '" + (dir_ / "a" / "b" / "c").string() + "/'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("cannot estimate the root depth"));
  EXPECT_FALSE(fs::exists(dir_ / "a")) << output_;
  fs::create_directories(dir_ / "kept" / "deep");
  fs::create_directory_symlink(dir_ / "kept" / "deep", dir_ / "link");
  EXPECT_EQ(Run("lift '" + head.string() + "' -o '" + (dir_ / "link" / ".." / "b").string() + "'"),
            kInput);
  EXPECT_FALSE(fs::exists(dir_ / "kept" / "b")) << "made through the link, removed through it";
  EXPECT_EQ(Run("lift '" + head.string() + "' -o '" + (dir_ / "kept" / "q" / "r" / "..").string() +
                "'"),
            kInput);
  EXPECT_FALSE(fs::exists(dir_ / "kept" / "q"));
  EXPECT_TRUE(fs::is_directory(dir_ / "kept" / "deep")) << "a folder that was there stays";
  ExpectInputError(Lift(Write("empty_coco.json", "[]"), "--image-size 640x480"),
                   {"empty_coco.json: nobody to lift: the input holds no frame"});
  json frames = json::array();
  for (int i = 1; i <= 3; ++i) {
    json xy = json::array(), scores = json::array();
    for (int p = 0; p < 17; ++p) {
      xy.push_back({300.0 + p, 200.0 + 5 * p});
      scores.push_back(0.01);  // below the default 0.05
    }
    frames.push_back({{"frame_id", i}, {"instances", {{{"keypoints", xy}, {"keypoint_scores", scores}}}}});
  }
  const fs::path unsure = Write("results_clip.json", json({{"instance_info", frames}}).dump());
  ExpectInputError(Lift(unsure, "--image-size 640x480"),
                   {"results_clip.json: nobody to lift", "none of its 3 frames has a joint",
                    "minimum confidence"});
  const json animal = {{"dataset_name", "ap10k"},
                       {"keypoint_id2name", {{"0", "L_Eye"}, {"1", "R_Eye"}, {"2", "Nose"}}}};
  ExpectInputError(
      Lift(Write("results_dog.json", json({{"meta_info", animal}, {"instance_info", frames}}).dump()),
           "--image-size 640x480"),
      {"results_dog.json: meta_info.keypoint_id2name.0", "point 0 is \"L_Eye\"",
       "expected \"nose\"", "ap10k"});
}

// --- poses.json (monocap eval) ---

TEST_F(FaultsTest, EvalOfATruthOfPartOfTheRunSaysWhatWasLeftOut) {
  // A truth of some frames scored "3 frames." as if it were the whole run.
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Run("lift '" + k.string() + "' -o '" + (dir_ / "run").string() + "'"), 0) << output_;
  const fs::path poses = dir_ / "run" / "poses.json";
  json truth = json::parse(std::ifstream(poses));
  const size_t n = truth["frames"].size();
  ASSERT_GE(n, 5u);
  truth["frames"].erase(truth["frames"].begin() + 3, truth["frames"].end());
  truth["frames"][1]["joints"]["head"] = {{"valid", false}};
  const fs::path part = WriteJson("part_truth.json", truth);
  ASSERT_EQ(Run("eval '" + poses.string() + "' --truth '" + part.string() + "'"), 0) << output_;
  EXPECT_THAT(output_, HasSubstr("2 of the run's " + std::to_string(n) + " frames scored (" +
                                 std::to_string(n - 3) + " without truth, 1 with a joint "
                                 "invalid in either file)"));
}

TEST_F(FaultsTest, EvalOfTruncatedPoses) {
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Lift(k), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const fs::path bad = Write("poses_trunc.json", text.substr(0, text.size() / 2));
  EXPECT_EQ(Run("eval '" + bad.string() + "' --truth '" + (Out() / "poses.json").string() + "'"),
            kInput)
      << output_;
  EXPECT_THAT(output_, HasSubstr("poses_trunc.json"));
}

TEST_F(FaultsTest, EvalOfPosesWithNullCamera) {
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Lift(k), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  json j = json::parse(in);
  j["frames"][1]["joints"]["left_knee"]["camera"] = nullptr;
  const fs::path bad = WriteJson("poses_null.json", j);
  EXPECT_EQ(Run("eval '" + bad.string() + "' --truth '" + (Out() / "poses.json").string() + "'"),
            kInput)
      << output_;
  EXPECT_THAT(output_, HasSubstr("poses_null.json"));
  EXPECT_THAT(output_, HasSubstr("left_knee"));
}

// --- session 9: inputs found by a black-box audit ---

TEST_F(FaultsTest, DeeplyNestedJsonIsRefusedNotACrash) {
  // 100 000 levels overflowed the stack of the code that copies a json
  // value (exit 139); every JSON reader now stops at 1000.
  const int depth = 100000;
  const std::string deep = std::string(depth, '[') + std::string(depth, ']');
  const fs::path k = Write("keys.json", "{\"image_size\": [640, 480], \"frames\": "
                                        "[{\"joints\": {\"pelvis\": " + deep + "}}]}");
  ExpectInputError(Lift(k), {"keys.json", "frames[0].joints.pelvis", "nested at most 1000"});
  const fs::path sk = Write("body.json", "{\"units\": \"m\", \"lengths\": " + deep + "}");
  ExpectInputError(Lift(WriteJson("good.json", good_), "--skeleton '" + sk.string() + "'"),
                   {"body.json", "nested at most 1000"});
}

TEST_F(FaultsTest, SkeletonLengthsThatAreNotOneBody) {
  json s = SkeletonToJson(projected_.skeleton);
  s["lengths"]["neck"] = 1e300;
  const fs::path k = WriteJson("keys.json", good_);
  const fs::path sk = WriteJson("body.json", s);
  ExpectInputError(Lift(k, "--skeleton '" + sk.string() + "'"),
                   {"body.json", "lengths.neck", "within a factor of 1000"});
}

TEST_F(FaultsTest, LiftFlagsOutOfRange) {
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--noise-px -1"), {"noise_px"});
  ExpectInputError(Lift(k, "--height-m 170"), {"--height-m", "0.2 to 3"});
  ExpectInputError(Lift(k, "--min-confidence 2"), {"--min-confidence", "[0, 1]"});
  ExpectInputError(Lift(k, "--root first-frame-reference --nearer tail"),
                   {"unknown segment 'tail'", "expected one of", "lower_torso"});
  ExpectInputError(Lift(k, "--root first-frame-reference --nearer left_thigh --farther left_thigh"),
                   {"left_thigh", "both nearer and farther"});
  // The paper's hints and rule belong to the frame-by-frame pipeline; the
  // default sequence lifter would have ignored them silently.
  ExpectInputError(Lift(k, "--nearer left_thigh"), {"--nearer", "first-frame-reference"});
  ExpectInputError(Lift(k, "--signs paper"), {"--signs paper", "first-frame-reference"});
}

TEST_F(FaultsTest, ImageSizeThatContradictsTheFile) {
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--image-size 320x240"), {"keys.json", "640x480", "320x240"});
}

// --lengths-from-video on degenerate 2D (audit of 18 Dec): a segment whose
// joints are never marked together, or coincide in every frame, is an input
// error naming the segment and its joints, and leaves no output folder (the
// estimate used to run after the folder was made). A zero-length forearm was
// accepted with exit 0 until then: averaged with its mirror, it halved the
// other forearm.
TEST_F(FaultsTest, LengthsFromVideoOfDegenerateKeypoints) {
  json j = good_;
  for (auto& f : j["frames"]) f["joints"].erase("left_wrist");
  ExpectInputError(Lift(WriteJson("nowrist.json", j), "--lengths-from-video"),
                   {"nowrist.json", "left_lower_arm", "left_elbow, left_wrist",
                    "never marked together"});
  EXPECT_FALSE(fs::exists(Out())) << "the estimate comes before the output folder is made";
  j = good_;
  for (auto& f : j["frames"]) f["joints"]["left_wrist"] = f["joints"]["left_elbow"];
  ExpectInputError(Lift(WriteJson("samewrist.json", j), "--lengths-from-video"),
                   {"samewrist.json", "segment left_lower_arm has zero length in every frame",
                    "left_elbow and left_wrist"});
  EXPECT_FALSE(fs::exists(Out()));
  // 1, 2 and 3 frames: estimated and lifted, every coordinate a number.
  for (int n : {1, 2, 3}) {
    j = good_;
    j["frames"].erase(j["frames"].begin() + n, j["frames"].end());
    ASSERT_EQ(Lift(WriteJson("short.json", j), "--lengths-from-video"), 0) << n << ": " << output_;
    std::ifstream in(Out() / "poses.json");
    const json poses = json::parse(in);
    EXPECT_EQ(poses["frames"].size(), static_cast<size_t>(n));
    EXPECT_EQ(poses.dump().find("null"), std::string::npos) << n << " frames";
    fs::remove_all(Out());
  }
}

// --lengths-from-video with the frame-by-frame lifter (--root
// first-frame-reference or first-frame-all): ignored, with exit 0 and the
// default lengths, until the audit of 18 Dec.
TEST_F(FaultsTest, LengthsFromVideoWithTheFrameByFrameLifter) {
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--lengths-from-video --root first-frame-reference"),
                   {"--lengths-from-video", "--root first-frame-reference", "--skeleton"});
  ExpectInputError(Lift(k, "--lengths-from-video --root first-frame-all --signs continuity"),
                   {"--lengths-from-video", "--root first-frame-all"});
  EXPECT_FALSE(fs::exists(Out())) << "checked before the output folder is made";
}

// eval and report: poses without a shape, coordinates beyond any body, an
// unknown joint; an incomplete run is scored but says so.
TEST_F(FaultsTest, EvalAndReportOfPosesThatCannotBeScored) {
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Lift(k), 0) << output_;
  const fs::path good = dir_ / "good_poses.json";
  fs::rename(Out() / "poses.json", good);
  std::ifstream in(good);
  const json poses = json::parse(in);
  const std::string truth = " --truth '" + good.string() + "'";

  json same = poses;
  for (auto& [name, joint] : same["frames"][2]["joints"].items()) joint["camera"] = {0, 0, 0};
  EXPECT_EQ(Run("eval '" + WriteJson("same.json", same).string() + "'" + truth), kInput);
  EXPECT_THAT(output_, HasSubstr("frame 2 of the estimate has every joint at one point"));
  EXPECT_EQ(Run("eval '" + good.string() + "' --truth '" + dir_.string() + "/same.json'"), kInput);
  EXPECT_THAT(output_, HasSubstr("frame 2 of the truth has every joint at one point"));

  // A truth whose camera looks down -Z (OpenGL's convention) is named, not
  // scored as it stands; so is an estimate with a joint behind the camera.
  json behind = poses;
  for (auto& frame : behind["frames"])
    for (auto& [name, joint] : frame["joints"].items())
      if (joint["valid"].get<bool>()) joint["camera"][2] = -joint["camera"][2].get<double>();
  const fs::path b = WriteJson("behind.json", behind);
  EXPECT_EQ(Run("eval '" + good.string() + "' --truth '" + b.string() + "'"), kInput);
  EXPECT_THAT(output_, AllOf(HasSubstr("frame 0 of the truth: pelvis is at Z = -"),
                             HasSubstr("not in front of the camera"),
                             HasSubstr("must be converted first")));
  EXPECT_EQ(Run("report '" + good.string() + "' --truth '" + b.string() + "' -o '" +
                (dir_ / "report_behind").string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("not in front of the camera"));
  EXPECT_FALSE(fs::exists(dir_ / "report_behind"))
      << "a failed run leaves no empty output folder it made";
  json one_behind = poses;
  one_behind["frames"][3]["joints"]["left_wrist"]["camera"][2] = 0.0;
  EXPECT_EQ(Run("eval '" + WriteJson("one_behind.json", one_behind).string() + "'" + truth),
            kInput);
  EXPECT_THAT(output_, HasSubstr("frame 3 of the estimate: left_wrist is at Z = 0"));

  json far = poses;
  far["frames"][1]["joints"]["pelvis"]["camera"] = {1e308, 1e308, 1e308};
  EXPECT_EQ(Run("report '" + WriteJson("far.json", far).string() + "' -o '" +
                (dir_ / "report").string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("far.json: frames[1].joints.pelvis.camera: expected [X, Y, Z] within"));

  EXPECT_EQ(Run("report '" + good.string() + "' -o '" + (dir_ / "report").string() +
                "' --joint toe"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("--joint: unknown joint 'toe'"));
  EXPECT_FALSE(fs::exists(dir_ / "report" / "report.html")) << "checked before any output";

  json partial = poses;
  partial["metadata"]["complete"] = false;
  const fs::path p = WriteJson("partial.json", partial);
  ASSERT_EQ(Run("eval '" + p.string() + "'" + truth), 0) << output_;
  EXPECT_THAT(output_, HasSubstr("Incomplete run"));
  ASSERT_EQ(Run("report '" + p.string() + "' -o '" + (dir_ / "report").string() + "'"), 0)
      << output_;
  EXPECT_THAT(output_, HasSubstr("incomplete run"));
  std::ifstream html(dir_ / "report" / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_THAT(page, HasSubstr("INCOMPLETE RUN"));
}

TEST_F(FaultsTest, ExperimentOnAFolderWithoutMotions) {
  fs::create_directories(dir_ / "nothing");
  EXPECT_EQ(Run("experiment lifting --mocap '" + (dir_ / "nothing").string() + "'"), kInput)
      << output_;
  EXPECT_THAT(output_, HasSubstr("no motion files"));
  EXPECT_THAT(output_, Not(HasSubstr("0.0 / 0.0")));
}

// --- ASF/AMC motions (experiment lifting --mocap) ---

// A CMU-like skeleton with the 16 bones the joint mapping needs (root
// translation and rotation the only degrees of freedom).
std::string CmuLikeAsf() {
  struct Bone { const char* name; const char* direction; double length; };
  const std::vector<Bone> bones = {
      {"lhipjoint", "1 -1 0", 1},   {"lfemur", "0 -1 0", 7},  {"ltibia", "0 -1 0", 7},
      {"rhipjoint", "-1 -1 0", 1},  {"rfemur", "0 -1 0", 7},  {"rtibia", "0 -1 0", 7},
      {"lowerback", "0 1 0", 4},    {"thorax", "0 1 0", 4},   {"upperneck", "0 1 0", 3},
      {"lclavicle", "1 0.2 0", 3},  {"lhumerus", "1 0 0", 5}, {"lradius", "1 0 0", 4},
      {"rclavicle", "-1 0.2 0", 3}, {"rhumerus", "-1 0 0", 5}, {"rradius", "-1 0 0", 4}};
  std::string t = ":version 1.10\n:name cmu_like\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n"
                  ":root\n   order TX TY TZ RX RY RZ\n   axis XYZ\n   position 0 0 0\n"
                  "   orientation 0 0 0\n:bonedata\n";
  for (size_t i = 0; i < bones.size(); ++i)
    t += "  begin\n    id " + std::to_string(i + 1) + "\n    name " + bones[i].name +
         "\n    direction " + bones[i].direction + "\n    length " +
         std::to_string(bones[i].length) + "\n    axis 0 0 0 XYZ\n  end\n";
  t += ":hierarchy\n  begin\n    root lhipjoint rhipjoint lowerback\n    lhipjoint lfemur\n"
       "    lfemur ltibia\n    rhipjoint rfemur\n    rfemur rtibia\n    lowerback thorax\n"
       "    thorax upperneck lclavicle rclavicle\n    lclavicle lhumerus\n    lhumerus lradius\n"
       "    rclavicle rhumerus\n    rhumerus rradius\n  end\n";
  return t;
}

// An AMC with these frame numbers (the root walking along X).
std::string AmcWithFrames(const std::vector<int>& numbers) {
  std::string t = ":FULLY-SPECIFIED\n:DEGREES\n";
  for (const int n : numbers)
    t += std::to_string(n) + "\nroot " + std::to_string(0.5 * n) + " 17 0 0 0 0\n";
  return t;
}

// A missing AMC frame (1, 2, 4) or frames numbered again (1, 2, 3, 1, 2)
// were taken as consecutive before the audit fixes, shifting the motion in time.
TEST_F(FaultsTest, AmcWithAMissingFrame) {
  Write("good/11.asf", CmuLikeAsf());
  const fs::path good = Write("good/11_01.amc", AmcWithFrames({1, 2, 3, 4}));
  EXPECT_EQ(LoadMocapMotion(good).world.size(), 4u);  // the skeleton maps; the frames load
  Write("gap/11.asf", CmuLikeAsf());
  Write("gap/11_01.amc", AmcWithFrames({1, 2, 4, 5}));
  ExpectInputError(Run("experiment lifting --mocap '" + (dir_ / "gap").string() + "'"),
                   {"gap/11_01.amc:7: frame number 4 follows frame 2; expected frame 3 "
                            "(frames numbered one by one from the first, 1)"});
}

TEST_F(FaultsTest, AmcWithRenumberedFrames) {
  Write("again/11.asf", CmuLikeAsf());
  Write("again/11_01.amc", AmcWithFrames({7, 8, 9, 1, 2}));
  ExpectInputError(Run("experiment lifting --mocap '" + (dir_ / "again").string() + "'"),
                   {"again/11_01.amc:9: frame number 1 follows frame 9; expected frame 10 "
                            "(frames numbered one by one from the first, 7)"});
}

// --- pose2sim-truth: calibration, TRC and video of one camera ---

class Pose2simFaultsTest : public FaultsTest {
 protected:
  // dir_/<name>: calibration/Calib_qualisys.toml (cam_01 calibrated at
  // calib_w x calib_h, f = 500 px, the principal point at the centre, 3 m
  // in front of the person),
  // pose-3d/take.trc with trc_frames frames, videos/cam01.mp4 with
  // video_frames frames of video_w x video_h.
  fs::path MakeFolder(const std::string& name, int calib_w, int calib_h, int trc_frames,
                      int video_w, int video_h, int video_frames) {
    const fs::path data = dir_ / name;
    Write(name + "/calibration/Calib_qualisys.toml",
          "[cam_01]\nname = \"cam_01\"\nsize = [ " + std::to_string(calib_w) + ".0, " +
              std::to_string(calib_h) + ".0]\n"
              "matrix = [ [ 500.0, 0.0, " + std::to_string(calib_w / 2) + ".0], [ 0.0, 500.0, " +
              std::to_string(calib_h / 2) + ".0], [ 0.0, 0.0, 1.0]]\n"
              "distortions = [ 0.0, 0.0, 0.0, 0.0]\nrotation = [ 0.0, 0.0, 0.0]\n"
              "translation = [ 0.0, 0.0, 3.0]\nfisheye = false\n\n[metadata]\nadjusted = false\n");
    Write(name + "/pose-3d/take.trc", Trc(trc_frames));
    fs::create_directories(data / "videos");
    VideoWriter video(data / "videos" / "cam01.mp4", video_w, video_h, 60);
    for (int f = 0; f < video_frames; ++f)
      video.Write(cv::Mat(video_h, video_w, CV_8UC3, cv::Scalar(40 + 10 * f, 90, 140)));
    video.Close();
    return data;
  }
  int Pose2sim(const fs::path& data) {
    return Run("pose2sim-truth --data '" + data.string() + "' --camera cam01 -o '" +
               Out().string() + "'");
  }
  void ExpectNoTruth() const {
    EXPECT_FALSE(fs::exists(Out() / "truth.json")) << "a failed run left truth.json";
    EXPECT_FALSE(fs::exists(Out() / "init.json")) << "a failed run left init.json";
  }

 private:
  // A person standing 3 m in front of the camera (camera X right, Y down):
  // TRC axes are (camera Y, camera Z - 3, camera X) for this calibration.
  static std::string Trc(int frames) {
    struct Marker { const char* name; double x, y, dz; };
    const std::vector<Marker> markers = {
        {"RHip", -0.1, 0, 0},       {"RKnee", -0.1, 0.4, 0},    {"RAnkle", -0.1, 0.8, 0},
        {"RBigToe", -0.1, 0.85, -0.1}, {"RSmallToe", -0.15, 0.85, -0.1}, {"RHeel", -0.1, 0.85, 0.05},
        {"LHip", 0.1, 0, 0},        {"LKnee", 0.1, 0.4, 0},     {"LAnkle", 0.1, 0.8, 0},
        {"LBigToe", 0.1, 0.85, -0.1}, {"LSmallToe", 0.15, 0.85, -0.1}, {"LHeel", 0.1, 0.85, 0.05},
        {"Neck", 0, -0.5, 0},       {"Head", 0, -0.75, 0},      {"Nose", 0, -0.7, -0.1},
        {"RShoulder", -0.2, -0.5, 0}, {"RElbow", -0.25, -0.25, 0}, {"RWrist", -0.3, 0, 0},
        {"LShoulder", 0.2, -0.5, 0},  {"LElbow", 0.25, -0.25, 0},  {"LWrist", 0.3, 0, 0}};
    std::string t = "PathFileType\t4\t(X/Y/Z)\ttake.trc\n"
                    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n60\t60\t" +
                    std::to_string(frames) + "\t" + std::to_string(markers.size()) + "\tm\n"
                    "Frame#\tTime";
    for (const auto& m : markers) t += std::string("\t") + m.name + "\t\t";
    t += "\n\t";
    for (size_t m = 1; m <= markers.size(); ++m)
      t += "\tX" + std::to_string(m) + "\tY" + std::to_string(m) + "\tZ" + std::to_string(m);
    t += "\n\n";
    for (int f = 0; f < frames; ++f) {
      t += std::to_string(f + 1) + "\t" + std::to_string((f + 1) / 60.0);
      for (const auto& m : markers)
        for (const double v : {m.y, m.dz, m.x + 0.01 * f}) t += "\t" + std::to_string(v);
      t += "\n";
    }
    return t;
  }
};

TEST_F(Pose2simFaultsTest, MatchingFolderWritesTheTruth) {
  ASSERT_EQ(Pose2sim(MakeFolder("ok", 640, 480, 5, 640, 480, 5)), 0) << output_;
  std::ifstream in(Out() / "truth.json");
  const json j = json::parse(in);
  EXPECT_TRUE(j["metadata"]["complete"].get<bool>());
  EXPECT_EQ(j["frames"].size(), 5u);
}

// Another number of video frames than TRC frames was accepted before the
// audit fixes (the truth then ran past the video, or stopped short of it).
TEST_F(Pose2simFaultsTest, VideoAndTrcFrameCountsDiffer) {
  const fs::path longer = MakeFolder("long", 640, 480, 5, 640, 480, 7);
  ExpectInputError(Pose2sim(longer), {"cam01.mp4: the video has 7 frames but ", "take.trc has 5"});
  ExpectNoTruth();
  const fs::path shorter = MakeFolder("short", 640, 480, 5, 640, 480, 4);
  ExpectInputError(Pose2sim(shorter), {(shorter / "videos" / "cam01.mp4").string() +
                                           ": the video has 4 frames but " +
                                           (shorter / "pose-3d" / "take.trc").string() +
                                           " has 5; expected the same number of frames"});
  ExpectNoTruth();
  EXPECT_FALSE(fs::exists(Out())) << "checked before the output folder is made";
}

// A video of another size than the camera's calibration was blamed on
// writing init.json before the audit fixes ("cannot write out/init.json:
// initialisation: ... outside the image").
TEST_F(Pose2simFaultsTest, VideoSizeDiffersFromTheCalibration) {
  // An encoder's padding (the demo's cam01: 1080 wide, calibrated 1088) is not a mismatch.
  ASSERT_EQ(Pose2sim(MakeFolder("padded", 648, 480, 5, 640, 480, 5)), 0) << output_;
  EXPECT_THAT(output_, HasSubstr("calibrated size 648x480 differs from the video's 640x480"));
  fs::remove_all(Out());
  const fs::path data = MakeFolder("size", 1280, 960, 5, 640, 480, 5);
  ExpectInputError(Pose2sim(data), {(data / "videos" / "cam01.mp4").string() +
                                        ": the video's size 640x480 does not match the size "
                                        "1280x960 that " +
                                        (data / "calibration" / "Calib_qualisys.toml").string() +
                                        " gives camera cam_01; expected the calibrated size"});
  EXPECT_THAT(output_, Not(HasSubstr("cannot write")));
  ExpectNoTruth();
  EXPECT_FALSE(fs::exists(Out())) << "checked before the output folder is made";
}

TEST_F(BvhFaultsTest, ProjectFlagsOutOfRangeAndZeroOffsets) {
  const fs::path bvh = Write("good.bvh", GoodBvh());
  const std::string o = " -o '" + Out().string() + "'";
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --fps 0"), kInput);
  EXPECT_THAT(output_, HasSubstr("--fps: 0; expected a positive frame rate"));
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --first -1"), kInput);
  EXPECT_THAT(output_, HasSubstr("--first: -1"));
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --first 100000"), kInput);
  EXPECT_THAT(output_, HasSubstr("expected a frame number below"));
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --azimuth-deg 1e308"), kInput);
  EXPECT_THAT(output_, HasSubstr("--azimuth-deg: 1e+308; expected -360 to 360 degrees"));
  // The camera's flags are named (until session 22: "virtual camera: focal
  // length must be positive").
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --focal-px -5"), kInput);
  EXPECT_THAT(output_, HasSubstr("--focal-px: -5; expected a focal length of 1 to 1e6 pixels"));
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --distance-m 0"), kInput);
  EXPECT_THAT(output_, HasSubstr("--distance-m: 0; expected a distance from the camera to the performer of more than 0"));
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --elevation-deg 90"), kInput);
  EXPECT_THAT(output_, HasSubstr("--elevation-deg: 90; expected more than -90"));
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --width 0"), kInput);
  EXPECT_THAT(output_, HasSubstr("--width/--height: 0x480"));
  // Cameras that put the body on a pixel or two (exit 0 until session 22).
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --width 1"), kInput);
  EXPECT_THAT(output_, HasSubstr("expected an image of at least 32x32 pixels"));
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --distance-m 1e9"), kInput);
  EXPECT_THAT(output_, HasSubstr("--distance-m: 1e+09; expected a distance"));
  EXPECT_EQ(Run("project '" + bvh.string() + "'" + o + " --distance-m 5000"), kInput);
  EXPECT_THAT(output_, HasSubstr("a person 1.7 m tall would be 0.289 px tall"));
  EXPECT_FALSE(fs::exists(Out() / "truth.json"));
  std::string text = GoodBvh();
  for (size_t at = text.find("OFFSET"); at != std::string::npos; at = text.find("OFFSET", at + 1))
    text.replace(at, text.find('\n', at) - at, "OFFSET 0 0 0");
  EXPECT_EQ(Project(Write("flat.bvh", text)), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("flat.bvh: segment"));
  EXPECT_THAT(output_, HasSubstr("has length 0"));
}

TEST_F(FaultsTest, SynthFlagsOutOfRangeAreNamed) {
  const std::string o = " -o '" + Out().string() + "'";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--focal-px 0", "--focal-px: 0; expected a focal length of 1 to 1e6 pixels"},
      {"--focal-px 1e308", "--focal-px: 1e+308; expected a focal length of 1 to 1e6"},
      {"--frames 0", "--frames: 0; expected 1 to 100000 frames"},
      {"--frames 2147483647", "--frames: 2147483647; expected 1 to 100000 frames"},
      {"--frames 10 --lead-in-frames 10", "--lead-in-frames: 10; expected fewer than the 10"},
      {"--lead-in-frames -1", "--lead-in-frames: -1; expected 0 to 100000 frames"},
      {"--lead-in-frames 2147483647", "--lead-in-frames: 2147483647; expected 0 to 100000"},
      {"--lead-in-frames 300", "--lead-in-frames: 300; expected fewer than the 300 frames of the spiral"},
      {"--width 641", "--width/--height: 641x480; expected even sizes"},
      {"--supersampling 9", "--supersampling: 9; expected 1 to 8"},
      {"--fps 0", "--fps: 0; expected 1 to 1000 frames per second"},
      {"--fps 0.5", "--fps: 0.5; expected 1 to 1000 frames per second"}};
  for (const auto& [flags, message] : cases) {
    SCOPED_TRACE(flags);
    ExpectInputError(Run("synth --spiral " + flags + o), {message});
    EXPECT_FALSE(fs::exists(Out())) << "checked before the output folder is made";
  }
}

TEST_F(FaultsTest, SynthImageTooLarge) {
  EXPECT_EQ(Run("synth --spiral --frames 3 --lead-in-frames 1 --width 100000 --height 100000 -o '" +
                Out().string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("--width/--height: 100000x100000; expected even sizes of at most 8192 pixels"));
  EXPECT_THAT(output_, Not(HasSubstr("internal error")));
}

TEST_F(FaultsTest, DevicesAndPipesAreNotInputFiles) {
  // /dev/zero never ends: the readers grew without bound until session 9.
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--skeleton /dev/zero"), {"/dev/zero", "not a regular file"});
  ExpectInputError(Lift(k, "--calibration /dev/zero"), {"/dev/zero", "not a regular file"});
  EXPECT_EQ(Run("eval /dev/zero --truth '" + k.string() + "'"), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("/dev/zero: not a regular file"));
  // A FIFO no one writes: refused at once, not waited on (pose2sim-truth's
  // TRC and track's --init waited until session 21, the TRC on /dev/zero
  // grew without bound).
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const fs::path data = testing::SharedDataDir() / "video" / "pose2sim";
  if (fs::exists(data)) {
    for (const std::string trc : {fifo.string(), std::string("/dev/zero")})
      ExpectInputError(Run("pose2sim-truth --data '" + data.string() + "' --camera cam01 --trc '" +
                           trc + "' -o '" + Out().string() + "'"),
                       {trc, "not a regular file", "the TRC file"});
  }
}

TEST_F(FaultsTest, SymlinkLoopIsNotAMissingFile) {
  fs::create_symlink(dir_ / "loop_b", dir_ / "loop_a");
  fs::create_symlink(dir_ / "loop_a", dir_ / "loop_b");
  ExpectInputError(Lift(dir_ / "loop_a"), {"loop_a", "symbolic links"});
  ExpectInputError(Lift(WriteJson("keys.json", good_), "--skeleton '" + (dir_ / "loop_a").string() + "'"),
                   {"loop_a", "symbolic links"});
}

TEST_F(FaultsTest, CameraNoLensHas) {
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--focal-px 1e300"), {"focal length", "a field of view between"});
  ExpectInputError(Lift(k, "--fov-deg 0.00001"), {"focal length", "a field of view between"});
  ExpectInputError(Lift(k, "--focal-px 850 --cx 1e9"), {"principal point", "within one image size"});
}

TEST_F(FaultsTest, CalibrateFrameGivenTwice) {
  const fs::path k = WriteJson("keys.json", good_);
  EXPECT_EQ(Run("calibrate '" + k.string() + "' --frame 3 --frame 3 -o '" +
                (dir_ / "c.json").string() + "'"),
            kInput)
      << output_;
  EXPECT_THAT(output_, HasSubstr("--frame 3: given more than once"));
}

TEST_F(FaultsTest, CalibrationThatCannotCalibrateNamesTheFileFrameAndSegments) {
  // Frames 0 and 1 with the right elbow 150 px lower: the upper arm looks
  // far longer than it is, so the default triple cannot calibrate (the file
  // was not named until session 22).
  json j = good_;
  for (int i : {0, 1}) j["frames"][i]["joints"]["right_elbow"][1] =
      j["frames"][i]["joints"]["right_elbow"][1].get<double>() + 150;
  const fs::path k = WriteJson("keys.json", j);
  const std::string o = " -o '" + (dir_ / "c.json").string() + "'";
  ExpectInputError(Run("calibrate '" + k.string() + "' --frame 0" + o),
                   {k.string() + ": frame 0 cannot calibrate with right_clavicle,"
                    "right_upper_arm,right_lower_arm"});
  ExpectInputError(Run("calibrate '" + k.string() + "' --frame 0 --frame 1" + o),
                   {k.string() + ": no frame could calibrate k"});
  ExpectInputError(Run("calibrate '" + k.string() + "' --segments a,b" + o),
                   {"--segments a,b: calibration segments: unknown segment 'a'"});
  EXPECT_FALSE(fs::exists(dir_ / "c.json"));
}

TEST_F(FaultsTest, SynthPersonTooSmall) {
  EXPECT_EQ(Run("synth --spiral --frames 3 --lead-in-frames 1 --distance-m 1000 -o '" +
                Out().string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("--distance-m 1000 with --focal-px 850: a person 1.7 m tall would be 1.445 px tall; expected at least 16 px"));
}

TEST_F(FaultsTest, ReportTooManyViews) {
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Lift(k), 0) << output_;
  EXPECT_EQ(Run("report '" + (Out() / "poses.json").string() + "' -o '" +
                (dir_ / "report").string() + "' --views 3000"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("--views: 3000; expected 1 to 24 frames"));
}

// --- monocap track: videos and image folders ---

// One short rendered video with its init.json (monocap synth), shared by the tests.
class TrackFaultsTest : public FaultsTest {
 protected:
  static void SetUpTestSuite() {
    std::string out;
    if (testing::RunCli("track --help", &out) != 0 || testing::RunCli("synth --help", &out) != 0)
      return;
    synth_ = new fs::path(testing::MakeTempDir("monocap-faults-synth"));
    const int code = testing::RunCli("synth --spiral --frames 8 --lead-in-frames 2 "
                                     "--supersampling 1 -o '" + synth_->string() + "'", &out);
    if (code != 0) {
      ADD_FAILURE() << "monocap synth failed: " << out;
      fs::remove_all(*synth_);
      delete synth_;
      synth_ = nullptr;
    }
  }
  static void TearDownTestSuite() {
    if (synth_) fs::remove_all(*synth_);
    delete synth_;
    synth_ = nullptr;
  }
  void SetUp() override {
    FaultsTest::SetUp();
    if (!synth_) GTEST_SKIP() << "no `monocap track`/`monocap synth`, or synth failed";
  }
  fs::path Video() const { return *synth_ / "video.mp4"; }
  fs::path Init() const { return *synth_ / "init.json"; }
  std::string ReadVideoBytes() const {
    std::ifstream in(Video(), std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  int Track(const fs::path& video, const fs::path& init, const std::string& extra = "") {
    return Run("track '" + video.string() + "' --init '" + init.string() + "' -o '" +
               Out().string() + "' --no-overlay " + extra);
  }
  json InitJson() const {
    std::ifstream in(Init());
    return json::parse(in);
  }
  // The video's frames as numbered PNGs in `folder`, leaving out `skip`.
  void WriteImageFolder(const fs::path& folder, int skip) const {
    fs::create_directories(folder);
    auto source = VideoSource::Open(Video());
    VideoFrame frame;
    while (source->Next(&frame)) {
      if (frame.index == skip) continue;
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", frame.index);
      ASSERT_TRUE(cv::imwrite((folder / name).string(), frame.image));
    }
  }
  static fs::path* synth_;
};
fs::path* TrackFaultsTest::synth_ = nullptr;

TEST_F(TrackFaultsTest, GoodVideoTracks) {
  ASSERT_EQ(Track(Video(), Init()), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  EXPECT_TRUE(json::parse(in)["metadata"]["complete"].get<bool>());
}

TEST_F(TrackFaultsTest, NegativeMaxFrames) {
  ExpectInputError(Track(Video(), Init(), "--max-frames -1"), {"--max-frames: -1"});
  EXPECT_FALSE(fs::exists(Out())) << "checked before the output folder is made";
}

TEST_F(TrackFaultsTest, EnsembleCountAndSearchChecked) {
  ExpectInputError(Track(Video(), Init(), "--ensemble 0"),
                   {"--ensemble: ensemble members: 0; expected 1 or more"});
  EXPECT_FALSE(fs::exists(Out())) << "checked before the output folder is made";
  ExpectInputError(Track(Video(), Init(), "--ensemble 10"),
                   {"--ensemble: ensemble members: 10; at most 9"});
  ExpectInputError(Track(Video(), Init(), "--ensemble 2"),
                   {"--ensemble: ensemble members: 2; two members are always equally far"});
  ExpectInputError(Track(Video(), Init(), "--ensemble 3 --exhaustive"),
                   {"--ensemble 3", "need the fast search"});
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(TrackFaultsTest, InitWidthWiderThanTheImage) {
  json init = InitJson();
  init["widths"] = {{"lower_torso", 1e8}};
  const fs::path i = WriteJson("wide.json", init);
  ExpectInputError(Track(Video(), i), {"wide.json", "widths.lower_torso", "from 1 to 640"});
}

TEST_F(TrackFaultsTest, BaselinesScaleAndAddedRunsChecked) {
  const std::string base = "baselines '" + Video().string() + "' --init '" + Init().string() +
                           "' --truth '" + (*synth_ / "truth.json").string() + "' -o '" +
                           Out().string() + "' --methods still";
  EXPECT_EQ(Run(base + " --scale 0.001"), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("expected at least 32 px a side"));
  EXPECT_EQ(Run(base + " --add 'a|b=" + (*synth_ / "truth.json").string() + "'"), kInput);
  EXPECT_THAT(output_, HasSubstr("may not contain |"));
  const std::string truth = (*synth_ / "truth.json").string();
  EXPECT_EQ(Run(base + " --add x=" + truth + " --add x=" + truth), kInput);
  EXPECT_THAT(output_, HasSubstr("is given twice"));
  EXPECT_EQ(Run(base + " --add still=" + truth), kInput);
  EXPECT_THAT(output_, HasSubstr("is a baseline's name"));
  EXPECT_EQ(Run(base + " --height-px 1e300"), kInput);
  EXPECT_THAT(output_, HasSubstr("--height-px"));
}

TEST_F(TrackFaultsTest, MissingVideo) {
  ExpectInputError(Track(dir_ / "nothere.mp4", Init()), {"nothere.mp4"});
}

TEST_F(TrackFaultsTest, EmptyVideo) {
  ExpectInputError(Track(Write("empty.mp4", ""), Init()), {"empty.mp4", "empty"});
}

TEST_F(TrackFaultsTest, TruncatedVideo) {
  ExpectInputError(Track(Write("trunc.mp4", ReadVideoBytes().substr(0, 3000)), Init()),
                   {"trunc.mp4", "cannot be opened as a video"});
}

TEST_F(TrackFaultsTest, NonVideoFile) {
  ExpectInputError(Track(Write("notvideo.mp4", good_.dump()), Init()),
                   {"notvideo.mp4", "cannot be opened as a video"});
}

// Damaged frames in the middle of a readable file are skipped (or the file
// is rejected); never a crash or an internal error.
TEST_F(TrackFaultsTest, CorruptedVideoDoesNotCrash) {
  std::string bytes = ReadVideoBytes();
  for (size_t i = bytes.size() / 4; i < bytes.size() / 4 + 4000 && i < bytes.size(); ++i)
    bytes[i] = static_cast<char>((i * 7) & 0xff);
  const int code = Track(Write("corrupt.mp4", bytes), Init());
  EXPECT_TRUE(code == 0 || code == kInput) << code << ": " << output_;
  EXPECT_THAT(output_, Not(HasSubstr("internal error")));
  if (code != 0) ExpectNoCompletePoses();
}

TEST_F(TrackFaultsTest, MissingInitFile) {
  ExpectInputError(Track(Video(), dir_ / "nothere.json"), {"nothere.json"});
}

TEST_F(TrackFaultsTest, InitWithAJointMissing) {
  json j = InitJson();
  j["joints"].erase("left_knee");
  ExpectInputError(Track(Video(), WriteJson("init_missing.json", j)),
                   {"init_missing.json", "left_knee"});
}

TEST_F(TrackFaultsTest, CombinedMatcherTermsWithThePaperMatcherAreRefused) {
  // They changed nothing there, and were recorded as applied (session 21).
  for (const std::string flag :
       {"--background", "--hip-segment-weight 2", "--hip-child-weight 2"})
    ExpectInputError(Track(Video(), Init(), "--matcher paper " + flag),
                     {flag.substr(0, flag.find(' ')), "combined matcher's cost"});
}

TEST_F(TrackFaultsTest, InitThatIsAPipeIsRefusedNotWaitedOn) {
  const fs::path fifo = dir_ / "init.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  ExpectInputError(Track(Video(), fifo), {"init.fifo", "not a regular file"});
}

TEST_F(TrackFaultsTest, InitJointOutsideTheImage) {
  json j = InitJson();
  j["joints"]["head"] = {900, 10};
  ExpectInputError(Track(Video(), WriteJson("init_out.json", j)),
                   {"init_out.json", "joints.head", "640x480"});
}

TEST_F(TrackFaultsTest, InitCoincidentJointsDoNotCrash) {
  json j = InitJson();
  for (auto& [name, value] : j["joints"].items()) value = {320, 240};
  const int code = Track(Video(), WriteJson("init_coincident.json", j));
  EXPECT_TRUE(code == 0 || code == kInput) << code << ": " << output_;
  EXPECT_THAT(output_, Not(HasSubstr("internal error")));
  if (code != 0) ExpectNoCompletePoses();
}

TEST_F(TrackFaultsTest, InitImageSizeDiffersFromTheVideo) {
  json j = InitJson();
  j["image_size"] = {320, 240};
  for (auto& [name, value] : j["joints"].items())
    value = {value[0].get<double>() / 2, value[1].get<double>() / 2};
  ExpectInputError(Track(Video(), WriteJson("init_size.json", j)),
                   {"init_size.json", "320x240", "640x480"});
}

TEST_F(TrackFaultsTest, InitFrameNotInTheVideo) {
  json j = InitJson();
  j["frame"] = 500;
  ExpectInputError(Track(Video(), WriteJson("init_frame.json", j)),
                   {"init_frame.json", "frame 500"});
}

// --init with another detector's keypoints (monocap's keypoint JSON here):
// the faults of choosing the frame to start from.
json KeypointsFromInit(const json& init, std::vector<int> indices) {
  json kp = {{"image_size", init["image_size"]}, {"fps", 30}, {"frames", json::array()}};
  for (int i : indices) kp["frames"].push_back({{"index", i}, {"joints", init["joints"]}});
  return kp;
}

TEST_F(TrackFaultsTest, InitKeypointsWithoutACompleteFrame) {
  json kp = KeypointsFromInit(InitJson(), {0, 1, 2});
  for (auto& f : kp["frames"]) f["joints"]["left_wrist"] = nullptr;
  ExpectInputError(Track(Video(), WriteJson("detector.json", kp)),
                   {"detector.json", "no frame has all 16 joints", "frame 0, has 15",
                    "left_wrist missing"});
  EXPECT_FALSE(fs::exists(Out())) << "checked before the output folder is made";
}

TEST_F(TrackFaultsTest, InitKeypointsFrameNotInThem) {
  const fs::path kp = WriteJson("detector.json", KeypointsFromInit(InitJson(), {0, 1, 2}));
  ExpectInputError(Track(Video(), kp, "--init-frame 7"),
                   {"detector.json", "frame 7 is not in the keypoints (frames 0 to 2)"});
  ExpectInputError(Track(Video(), kp, "--init-min-confidence 2"),
                   {"--init-min-confidence: 2", "expected a detector confidence in [0, 1]"});
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(TrackFaultsTest, InitPersonRuleIsChecked) {
  const fs::path kp = WriteJson("detector.json", KeypointsFromInit(InitJson(), {0, 1, 2}));
  ExpectInputError(Track(Video(), kp, "--init-person biggest"),
                   {"--init-person", "biggest", "expected follow or largest"});
  ExpectInputError(Track(Video(), Init(), "--init-person largest"),
                   {"init.json", "--init-person applies to keypoints only"});
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(TrackFaultsTest, InitIsASymlinkLoop) {
  fs::create_symlink(dir_ / "loop_b", dir_ / "loop_a");
  fs::create_symlink(dir_ / "loop_a", dir_ / "loop_b");
  ExpectInputError(Track(Video(), dir_ / "loop_a"), {"loop_a", "symbolic links"});
}

TEST_F(TrackFaultsTest, InitFrameWithAnInitFile) {
  ExpectInputError(Track(Video(), Init(), "--init-frame 2"),
                   {"init.json", "names its own frame (0)", "applies to keypoints only"});
}

TEST_F(TrackFaultsTest, InitKeypointsOfAnotherImageSize) {
  json init = InitJson();
  init["image_size"] = {320, 240};
  for (auto& [name, value] : init["joints"].items())
    value = {value[0].get<double>() / 2, value[1].get<double>() / 2};
  ExpectInputError(Track(Video(), WriteJson("small.json", KeypointsFromInit(init, {0}))),
                   {"small.json", "320x240", "640x480"});
}

TEST_F(TrackFaultsTest, ZeroFocalLength) {
  ExpectInputError(Track(Video(), Init(), "--focal-px 0"), {"focal length", "got 0"});
}

// An image folder with a stray file and a gap in the numbering: the stray
// file is ignored, the gap stays visible in the frame numbers.
TEST_F(TrackFaultsTest, ImageFolderWithStrayFileAndGap) {
  const fs::path folder = dir_ / "frames";
  WriteImageFolder(folder, 4);
  Write("frames/notes.txt", "not an image");
  ASSERT_EQ(Track(folder, Init()), 0) << output_;
  std::ifstream in(Out() / "poses.json");
  const json j = json::parse(in);
  std::vector<int> indices;
  for (const auto& f : j["frames"]) indices.push_back(f["index"].get<int>());
  EXPECT_EQ(indices, (std::vector<int>{0, 1, 2, 3, 5, 6, 7}));
}

TEST_F(TrackFaultsTest, ImageFolderWithACorruptImage) {
  const fs::path folder = dir_ / "frames";
  WriteImageFolder(folder, -1);
  Write("frames/frame_0005.png", "\x89PNG\r\n\x1a\n broken");
  const int code = Track(folder, Init());
  EXPECT_TRUE(code == 0 || code == kInput) << code << ": " << output_;
  EXPECT_THAT(output_, Not(HasSubstr("internal error")));
  if (code != 0) ExpectNoCompletePoses();
}

TEST_F(TrackFaultsTest, ImageFolderWithAnImageOfAnotherSize) {
  const fs::path folder = dir_ / "frames";
  WriteImageFolder(folder, -1);
  cv::Mat small(100, 100, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite((folder / "frame_0006.png").string(), small));
  ExpectInputError(Track(folder, Init()), {"frame_0006", "100x100"});
}

TEST_F(TrackFaultsTest, EmptyImageFolder) {
  fs::create_directories(dir_ / "frames");
  Write("frames/readme.txt", "no images");
  ExpectInputError(Track(dir_ / "frames", Init()), {"frames"});
}

// --- outputs whole or absent ---

TEST_F(FaultsTest, OutputFolderIsAFile) {
  const fs::path k = WriteJson("keys.json", good_);
  Write("out", "I am a file");
  EXPECT_EQ(Lift(k), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("out"));
}

// motion.bvh cannot be written (a folder is in its way) after poses.csv was:
// the run fails and poses.json, written last, is absent.
TEST_F(FaultsTest, FailedOutputLeavesNoPosesJson) {
  const fs::path k = WriteJson("keys.json", good_);
  fs::create_directories(Out() / "motion.bvh" / "blocker");
  EXPECT_EQ(Lift(k), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("motion.bvh"));
  EXPECT_FALSE(fs::exists(Out() / "poses.json"));
  for (const auto& e : fs::directory_iterator(Out()))
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".partial-")));
}

TEST_F(FaultsTest, AnOutputOverAnInputOrAnotherOutputIsRefused) {
  // Until session 21 each was overwritten silently (exit 0).
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Run("lift '" + k.string() + "' -o '" + (dir_ / "run").string() + "'"), 0) << output_;
  const std::string poses = (dir_ / "run" / "poses.json").string();
  ExpectInputError(Run("eval '" + poses + "' --truth '" + poses + "' -o '" + poses + "'"),
                   {"--json", "is the poses file", "overwrite the input"});
  ExpectInputError(Run("eval '" + poses + "' --truth '" + poses + "' -o '" + (dir_ / "a.json").string() +
                       "' --markdown '" + (dir_ / "." / "a.json").string() + "'"),
                   {"--markdown and --json both name"});
  EXPECT_FALSE(fs::exists(dir_ / "a.json"));
  ExpectInputError(Run("calibrate '" + k.string() + "' -o '" + k.string() + "'"),
                   {"--out", "is the keypoint file"});
  EXPECT_EQ(ReadPosesJson(poses).frames.size(), good_["frames"].size());
}

TEST_F(FaultsTest, ValuesThatMadeNonsenseAreRefused) {
  // Session 21's robustness audit: each exited 0 with nonsense before.
  const fs::path k = WriteJson("keys.json", good_);
  ExpectInputError(Lift(k, "--outside-tolerance-px 1e308"),
                   {"--outside-tolerance-px", "expected 0 to"});  // non-finite joints, "valid"
  ExpectInputError(Lift(k, "--input-fps 1e300"), {"--input-fps", "up to"});  // Frame Time 1e-300
  // A report of a run with no valid joint drew blank pictures with axes of 1e308.
  ASSERT_EQ(Run("lift '" + k.string() + "' -o '" + (dir_ / "run").string() + "'"), 0) << output_;
  json poses = json::parse(std::ifstream(dir_ / "run" / "poses.json"));
  for (auto& f : poses["frames"])
    for (auto& [name, j] : f["joints"].items()) j = {{"valid", false}};
  const fs::path empty = WriteJson("empty_poses.json", poses);
  ExpectInputError(Run("report '" + empty.string() + "' -o '" + (dir_ / "rep").string() + "'"),
                   {"no joint is valid", "nothing to draw"});
  EXPECT_FALSE(fs::exists(dir_ / "rep"));
  // A report that cannot be written to stdout is not a success.
  const std::string good_poses = (dir_ / "run" / "poses.json").string();
  // (stderr goes to /dev/full too here, so only the exit code is seen.)
  EXPECT_EQ(Run("eval '" + good_poses + "' --truth '" + good_poses + "' > /dev/full"), kInput);
}

TEST_F(FaultsTest, ExperimentLevelGivenTwiceIsRefused) {
  // A repeated level made a table whose rows had more cells than its header.
  ExpectInputError(Run("experiment lifting --mocap /nonexistent --noise-px 0 1 0"),
                   {"--noise-px", "0 is given twice"});
  // An output folder that does not exist is named before the sweep runs
  // (until session 22, after all its work).
  ExpectInputError(Run("experiment lifting --mocap /nonexistent -o /nonexistent/x.md"),
                   {"cannot write /nonexistent/x.md: folder /nonexistent does not exist"});
}

TEST_F(FaultsTest, FailedRerunLeavesNoEarlierPosesJsonBesideItsFiles) {
  // A folder with a complete earlier run; the next run into it fails while
  // writing: the earlier poses.json must not stay beside the new poses.csv.
  const fs::path k = WriteJson("keys.json", good_);
  ASSERT_EQ(Lift(k), 0) << output_;
  ASSERT_TRUE(fs::exists(Out() / "poses.json"));
  fs::remove(Out() / "motion.bvh");
  fs::create_directories(Out() / "motion.bvh" / "blocker");
  EXPECT_EQ(Lift(k), kInput) << output_;
  EXPECT_THAT(output_, HasSubstr("motion.bvh"));
  EXPECT_FALSE(fs::exists(Out() / "poses.json"));
}

}  // namespace
// The audit of session 23: outputs that would overwrite inputs, a truth of
// another video, flags a command ignored.
TEST_F(FaultsTest, NoCommandWritesOverItsInputs) {
  const fs::path s = dir_ / "s";
  ASSERT_EQ(Run("synth --spiral --frames 8 --lead-in-frames 2 -o '" + s.string() + "'"), 0)
      << output_;
  const std::string video = (s / "video.mp4").string(), init = (s / "init.json").string(),
                    truth = (s / "truth.json").string();
  const auto size_of = [](const fs::path& p) { return fs::file_size(p); };
  const auto video_bytes = size_of(video);
  // mark --preview over the video turned it into a PNG.
  EXPECT_EQ(Run("mark '" + video + "' --from '" + init + "' --preview '" + video + "' -o '" +
                (dir_ / "m.json").string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("--preview " + video + " is the video"));
  EXPECT_EQ(size_of(video), video_bytes);
  EXPECT_EQ(Run("mark '" + video + "' --from '" + init + "' --preview '" +
                (dir_ / "p.png").string() + "' -o '" + init + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("is the --from file"));
  // baselines: a --truth where a method writes its run.
  fs::create_directories(dir_ / "b" / "still");
  fs::copy_file(truth, dir_ / "b" / "still" / "poses.json");
  EXPECT_EQ(Run("baselines '" + video + "' --init '" + init + "' --truth '" +
                (dir_ / "b" / "still" / "poses.json").string() + "' -o '" +
                (dir_ / "b").string() + "' --methods still"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("is the --truth file"));
  // project: an output named as the motion.
  const fs::path bvh = dir_ / "pj" / "truth.json";
  fs::create_directories(bvh.parent_path());
  std::ofstream(bvh) << "not read";
  EXPECT_EQ(Run("project '" + bvh.string() + "' -o '" + bvh.parent_path().string() + "'"), kInput);
  EXPECT_THAT(output_, HasSubstr("is the motion"));
  // experiment: -o onto a motion of --mocap.
  const fs::path mocap = dir_ / "mocap";
  fs::create_directories(mocap);
  std::ofstream(mocap / "a.bvh") << "HIERARCHY\n";
  EXPECT_EQ(Run("experiment lifting --mocap '" + mocap.string() + "' -o '" +
                (mocap / "a.bvh").string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("is the motion"));
  EXPECT_EQ(size_of(mocap / "a.bvh"), 10u);
}

TEST_F(FaultsTest, FlagsThatDoNothingAreRefused) {
  const fs::path mocap = dir_ / "mocap";
  fs::create_directories(mocap);
  std::ofstream(mocap / "a.bvh") << "HIERARCHY\n";
  for (const char* flag : {"--azimuth-deg 90", "--seed 7", "--configs bogus"}) {
    EXPECT_EQ(Run("experiment calibration --mocap '" + mocap.string() + "' " + flag), kInput)
        << flag;
    EXPECT_THAT(output_, HasSubstr("applies to experiment lifting")) << flag;
  }
  const fs::path k = WriteJson("keys.json", good_);
  EXPECT_EQ(Run("calibrate '" + k.string() + "' --input-fps 5 -o '" + (dir_ / "c.json").string() +
                "'"),
            kUsage);
  const std::string triple = "right_clavicle,right_upper_arm,right_lower_arm";
  EXPECT_EQ(Run("calibrate '" + k.string() + "' --segments " + triple + " --segments " + triple +
                " -o '" + (dir_ / "c.json").string() + "'"),
            kInput);
  EXPECT_THAT(output_, HasSubstr("given more than once"));
  // One frame whose k is ill-conditioned (f = 37 488 px for a camera of 850,
  // the uncertainty 82 times k) was written and used by lift --calibration.
  ASSERT_EQ(Run("demo --frames 40 -o '" + (dir_ / "d").string() + "'"), 0) << output_;
  EXPECT_EQ(Run("calibrate '" + (dir_ / "d" / "keypoints.json").string() + "' --frame 5 -o '" +
                (dir_ / "c5.json").string() + "'"),
            kInput);
  EXPECT_THAT(output_, AllOf(HasSubstr("frame 5 cannot calibrate"), HasSubstr("ill-conditioned")));
  EXPECT_FALSE(fs::exists(dir_ / "c5.json"));
}

}  // namespace monocap
