#include "monocap/io/keypoints_io.h"

#include <array>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/io/atomic_file.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

// The InputError message of f(), or a text that no test expects.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<not an InputError: ") + e.what() + ">";
  }
  return "<no exception>";
}

void ExpectPoint(const std::optional<Keypoint>& point, double x, double y, double confidence,
                 const char* what) {
  ASSERT_TRUE(point.has_value()) << what;
  EXPECT_NEAR(point->px.x(), x, 1e-12) << what;
  EXPECT_NEAR(point->px.y(), y, 1e-12) << what;
  EXPECT_NEAR(point->confidence, confidence, 1e-12) << what;
}

class KeypointsIoTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("monocap-keypoints-io"); }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes `text` to <dir>/<name> and returns the path.
  fs::path File(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    WriteText(path, text);
    return path;
  }

  // An own-format file with one frame whose joints are `joints`.
  fs::path OwnFile(const std::string& joints, const std::string& name = "keys.json") {
    return File(name, R"({"image_size": [640, 480], "fps": 30, "frames": [{"index": 0, "joints": )" +
                          joints + "}]}");
  }

  fs::path dir_;
};

// ---------------------------------------------------------------------------
// Own format.

KeypointSequence ExampleSequence() {
  KeypointSequence sequence;
  sequence.width = 640;
  sequence.height = 480;
  sequence.fps = 25.0;
  for (int index : {0, 3, 7}) {
    KeypointFrame frame;
    frame.index = index;
    for (int j = 0; j < kNumJoints; ++j) {
      if ((j + index) % 5 == 0) continue;  // some joints missing
      frame.joints[j] = Keypoint{Eigen::Vector2d(10.123456789012345 + 37.1 * j + index / 3.0,
                                                 470.0 - 29.987654321 * j),
                                 0.1 + 0.05 * j};
    }
    sequence.frames.push_back(frame);
  }
  return sequence;
}

void ExpectSameSequence(const KeypointSequence& a, const KeypointSequence& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fps, b.fps);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t f = 0; f < a.frames.size(); ++f) {
    EXPECT_EQ(a.frames[f].index, b.frames[f].index);
    for (int j = 0; j < kNumJoints; ++j) {
      const auto& pa = a.frames[f].joints[j];
      const auto& pb = b.frames[f].joints[j];
      ASSERT_EQ(pa.has_value(), pb.has_value()) << "frame " << f << " joint " << JointName(j);
      if (!pa) continue;
      // Exact: the writer keeps every digit.
      EXPECT_EQ(pa->px, pb->px) << "frame " << f << " joint " << JointName(j);
      EXPECT_EQ(pa->confidence, pb->confidence);
    }
  }
}

TEST_F(KeypointsIoTest, OwnFormatRoundTripIsExact) {
  const KeypointSequence sequence = ExampleSequence();
  const fs::path path = dir_ / "keys.json";
  WriteKeypointsJson(path, sequence);
  const KeypointSequence read = ReadKeypoints(path);
  ExpectSameSequence(sequence, read);
  EXPECT_EQ(read.source, path.string());
  // In memory too, and with the format forced.
  ExpectSameSequence(sequence, KeypointsFromJson(KeypointsToJson(sequence), "memory"));
  KeypointReadOptions options;
  options.format = KeypointFormat::kMonocap;
  ExpectSameSequence(sequence, ReadKeypoints(path, options));
}

TEST_F(KeypointsIoTest, OwnFormatWritesNamedJointsAndSkipsMissingOnes) {
  const json j = KeypointsToJson(ExampleSequence());
  EXPECT_EQ(j["image_size"], json::array({640, 480}));
  EXPECT_EQ(j["fps"], 25.0);
  ASSERT_EQ(j["frames"].size(), 3u);
  EXPECT_EQ(j["frames"][1]["index"], 3);
  EXPECT_TRUE(j["frames"][0]["joints"].contains("chest"));
  EXPECT_FALSE(j["frames"][0]["joints"].contains("pelvis"));  // missing in frame 0
  EXPECT_EQ(j["frames"][0]["joints"]["chest"].size(), 3u);
}

TEST_F(KeypointsIoTest, OwnFormatMissingNullAndLowConfidenceJoints) {
  const fs::path path = OwnFile(
      R"({"pelvis": [100, 200], "chest": null, "head": [300, 50, 0.01], "left_knee": [5, 6, 0.5]})");
  const KeypointSequence read = ReadKeypoints(path);
  ASSERT_EQ(read.frames.size(), 1u);
  const Keypoints2D& joints = read.frames[0].joints;
  ExpectPoint(joints[kPelvis], 100, 200, 1.0, "pelvis without confidence");
  EXPECT_FALSE(joints[kChest].has_value());
  EXPECT_FALSE(joints[kHead].has_value()) << "confidence 0.01 < 0.05";
  ExpectPoint(joints[kLeftKnee], 5, 6, 0.5, "left_knee");
  EXPECT_FALSE(joints[kRightWrist].has_value()) << "absent";
  KeypointReadOptions options;
  options.min_confidence = 0.0;
  ExpectPoint(ReadKeypoints(path, options).frames[0].joints[kHead], 300, 50, 0.01, "head kept");
  options.min_confidence = 0.6;
  EXPECT_FALSE(ReadKeypoints(path, options).frames[0].joints[kLeftKnee].has_value());
}

TEST_F(KeypointsIoTest, OwnFormatFramesComeOutSortedAndFpsDefaults) {
  const fs::path path = File("keys.json", R"({"image_size": [640, 480], "frames": [
      {"index": 9, "joints": {}}, {"index": 2, "joints": {"pelvis": [1, 2]}},
      {"index": 5, "joints": {}}]})");
  KeypointReadOptions options;
  options.fps = 12.5;
  const KeypointSequence read = ReadKeypoints(path, options);
  ASSERT_EQ(read.frames.size(), 3u);
  EXPECT_EQ(read.frames[0].index, 2);
  EXPECT_EQ(read.frames[1].index, 5);
  EXPECT_EQ(read.frames[2].index, 9);
  EXPECT_TRUE(read.frames[0].joints[kPelvis].has_value());
  EXPECT_EQ(read.fps, 12.5);
}

TEST_F(KeypointsIoTest, OwnFormatOutsideTolerance) {
  const fs::path path = OwnFile(R"({"right_wrist": [642, -1.5]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }), HasSubstr("outside"));
  KeypointReadOptions options;
  options.outside_tolerance_px = 2.0;
  EXPECT_TRUE(ReadKeypoints(path, options).frames[0].joints[kRightWrist].has_value());
}

TEST_F(KeypointsIoTest, OwnFormatErrorMalformedJsonNamesFileAndByte) {
  const fs::path path = File("keys.json", R"({"image_size": [640, 480], "frames": [)");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("keys.json"), HasSubstr("malformed JSON at byte"),
                    HasSubstr("line 1")));
}

TEST_F(KeypointsIoTest, OwnFormatErrorMalformedJsonNamesNearestPath) {
  const fs::path path = File("keys.json", "{\"image_size\": [640, 480],\n \"frames\": [{\"index\": 0, "
                                          "\"joints\": {\"pelvis\": [1, ]}}]}");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("keys.json"), HasSubstr("malformed JSON at byte"),
                    HasSubstr("line 2"), HasSubstr("near frames[0].joints.pelvis[1]")));
}

TEST_F(KeypointsIoTest, OwnFormatErrorNumberTooLargeIsNotFinite) {
  const fs::path path = OwnFile(R"({"pelvis": [1e999, 2]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("keys.json: frames[0].joints.pelvis[0]"), HasSubstr("finite")));
}

TEST_F(KeypointsIoTest, OwnFormatErrorNonFiniteInMemory) {
  json j = {{"image_size", {640, 480}},
            {"frames", {{{"index", 0},
                         {"joints", {{"neck_base", {std::numeric_limits<double>::quiet_NaN(), 1.0}}}}}}}};
  EXPECT_THAT(ErrorOf([&] { KeypointsFromJson(j, "mem.json"); }),
              AllOf(HasSubstr("mem.json: frames[0].joints.neck_base"),
                    HasSubstr("of finite numbers")));
}

TEST_F(KeypointsIoTest, OwnFormatErrorWrongJointValueType) {
  const fs::path path = File("keys.json", R"({"image_size": [640, 480], "frames": [
      {"index": 0, "joints": {}}, {"index": 1, "joints": {}}, {"index": 2, "joints": {}},
      {"index": 3, "joints": {"left_knee": [1, "a"]}}]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              HasSubstr("keys.json: frames[3].joints.left_knee: expected [x, y] or "
                        "[x, y, confidence] of finite numbers, got [1,\"a\"]"));
  const fs::path four = OwnFile(R"({"left_knee": [1, 2, 0.5, 7]})", "four.json");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(four); }),
              AllOf(HasSubstr("four.json: frames[0].joints.left_knee"), HasSubstr("[1,2,0.5,7]")));
  const fs::path object = OwnFile(R"({"head": {"x": 1}})", "object.json");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(object); }),
              HasSubstr("object.json: frames[0].joints.head: expected [x, y]"));
}

TEST_F(KeypointsIoTest, OwnFormatErrorUnknownJointNameListsValidNames) {
  const fs::path path = OwnFile(R"({"pelvis": [1, 2], "left_kne": [1, 2]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("keys.json: frames[0].joints.left_kne"),
                    HasSubstr("unknown joint name \"left_kne\""),
                    HasSubstr("valid names: pelvis, chest, neck_base, right_shoulder"),
                    HasSubstr("left_ankle, head")));
}

TEST_F(KeypointsIoTest, OwnFormatErrorMissingImageSize) {
  const fs::path path = File("keys.json", R"({"frames": []})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path, {.format = KeypointFormat::kMonocap}); }),
              AllOf(HasSubstr("keys.json: image_size"), HasSubstr("missing")));
}

TEST_F(KeypointsIoTest, OwnFormatErrorMissingOrWrongFrames) {
  const fs::path missing = File("keys.json", R"({"image_size": [640, 480]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(missing); }),
              AllOf(HasSubstr("keys.json: frames"), HasSubstr("missing")));
  const fs::path wrong = File("wrong.json", R"({"image_size": [640, 480], "frames": {}})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(wrong); }),
              HasSubstr("wrong.json: frames: expected an array of frames, got {}"));
  const fs::path frame = File("frame.json", R"({"image_size": [640, 480], "frames": [3]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(frame); }),
              HasSubstr("frame.json: frames[0]: expected a frame object"));
  const fs::path joints = File("joints.json", R"({"image_size": [640, 480], "frames": [{"index": 0}]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(joints); }),
              AllOf(HasSubstr("joints.json: frames[0].joints"), HasSubstr("missing")));
  const fs::path top = File("top.json", "[1, 2]");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(top, {.format = KeypointFormat::kMonocap}); }),
              HasSubstr("top.json: expected a JSON object"));
}

TEST_F(KeypointsIoTest, OwnFormatErrorBadImageSize) {
  for (const std::string size : {"[640]", "[640, 0]", "[640.5, 480]", "\"640x480\"", "[-1, 480]",
                                 "[640, 480, 3]", "[640, null]"}) {
    const fs::path path = File("keys.json", "{\"image_size\": " + size + ", \"frames\": []}");
    EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
                AllOf(HasSubstr("keys.json: image_size: expected [width, height] of two "
                                "positive integers"),
                      HasSubstr("got " + json::parse(size).dump())))
        << size;
  }
  // Integral floating-point values are accepted.
  const fs::path ok = File("ok.json", R"({"image_size": [640.0, 480], "frames": []})");
  EXPECT_EQ(ReadKeypoints(ok).width, 640);
}

TEST_F(KeypointsIoTest, OwnFormatErrorBadFps) {
  const fs::path path = File("keys.json", R"({"image_size": [640, 480], "fps": -3, "frames": []})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }), HasSubstr("keys.json: fps: expected a positive"));
}

TEST_F(KeypointsIoTest, OwnFormatErrorNegativeOrNonIntegerFrameIndex) {
  const fs::path path = File("keys.json", R"({"image_size": [640, 480], "frames": [
      {"index": 0, "joints": {}}, {"index": -4, "joints": {}}]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("keys.json: frames[1].index"), HasSubstr("non-negative integer"),
                    HasSubstr("got -4")));
  const fs::path text = File("text.json", R"({"image_size": [640, 480], "frames": [
      {"index": "a", "joints": {}}]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(text); }), HasSubstr("text.json: frames[0].index"));
}

TEST_F(KeypointsIoTest, OwnFormatErrorRepeatedFrameIndex) {
  const fs::path path = File("keys.json", R"({"image_size": [640, 480], "frames": [
      {"index": 4, "joints": {}}, {"index": 1, "joints": {}}, {"index": 4, "joints": {}}]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("keys.json: frames[2].index"), HasSubstr("frame index 4"),
                    HasSubstr("repeats frames[0].index")));
}

TEST_F(KeypointsIoTest, OwnFormatErrorJointOutsideImage) {
  const fs::path path = File("keys.json", R"({"image_size": [640, 480], "frames": [
      {"index": 4, "joints": {"pelvis": [320, 240], "right_wrist": [700, 20]}}]})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("keys.json: frames[0].joints.right_wrist"), HasSubstr("frame index 4"),
                    HasSubstr("joint right_wrist"), HasSubstr("(700, 20)"),
                    HasSubstr("640x480 image")));
  // A low-confidence (dropped) joint is not checked.
  const fs::path dropped = OwnFile(R"({"right_wrist": [700, 20, 0.01]})", "dropped.json");
  EXPECT_FALSE(ReadKeypoints(dropped).frames[0].joints[kRightWrist].has_value());
}

TEST_F(KeypointsIoTest, ErrorMissingFileNamesIt) {
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(dir_ / "nope.json"); }),
              AllOf(HasSubstr("nope.json"), HasSubstr("no such file")));
}

TEST_F(KeypointsIoTest, ErrorUnknownContentAsksForFormat) {
  const fs::path path = File("other.json", R"({"hello": 1})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("other.json"), HasSubstr("cannot tell the keypoint format")));
}

// ReadKeypoints converts our format's frames while it parses the file (so
// that a long sequence is never a JSON tree); it must accept and reject
// exactly what parsing whole and KeypointsFromJson (or, detected, the COCO
// reader) do, with the same messages.
std::string ReadWholeThenConvert(const std::string& text, const std::string& source,
                                 const KeypointReadOptions& options, KeypointSequence* out) {
  return ErrorOf([&] {
    const json root = ParseJsonText(text, source);
    const bool coco = root.is_array() || root.contains("annotations") || root.contains("images");
    *out = coco ? CocoKeypointsFromJson(root, source, options)
                : KeypointsFromJson(root, source, options);
  });
}

void ExpectSameSequences(const KeypointSequence& a, const KeypointSequence& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.source, b.source);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(a.frames[i].index, b.frames[i].index);
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_EQ(a.frames[i].joints[j].has_value(), b.frames[i].joints[j].has_value());
      if (!a.frames[i].joints[j]) continue;
      EXPECT_EQ(a.frames[i].joints[j]->px, b.frames[i].joints[j]->px);
      EXPECT_EQ(a.frames[i].joints[j]->confidence, b.frames[i].joints[j]->confidence);
    }
  }
}

TEST_F(KeypointsIoTest, StreamedReadingMatchesParsingWhole) {
  const std::string frame0 = R"({"index": 3, "joints": {"pelvis": [10, 20], "head": [11, 5, 0.9]}})";
  const std::string frame1 = R"({"joints": {"pelvis": [12, 21, 0.01], "neck_base": null}})";
  const std::string outside = R"({"index": 7, "joints": {"head": [700, 5]}})";
  const std::string unknown = R"({"index": 8, "joints": {"elbow": [1, 5]}})";
  const std::string cases[] = {
      // Valid: image_size before the frames (streamed), after them, none.
      R"({"image_size": [640, 480], "fps": 25, "frames": [)" + frame0 + "," + frame1 + "]}",
      R"({"fps": 25, "frames": [)" + frame0 + "," + frame1 + R"(], "image_size": [640, 480]})",
      R"({"image_size": [640, 480], "frames": []})",
      R"({"frames": [)" + frame0 + "]}",
      // The first bad frame is the one named.
      R"({"image_size": [640, 480], "frames": [)" + frame0 + "," + outside + "," + unknown + "]}",
      R"({"image_size": [640, 480], "frames": [)" + frame0 + "," + unknown + "," + outside + "]}",
      R"({"image_size": [640, 480], "frames": [)" + frame0 + R"(, 5, [1]]})",
      // A bad frame and malformed JSON later: the malformed JSON is named.
      R"({"image_size": [640, 480], "frames": [)" + outside + "," + frame0 + "] x",
      R"({"image_size": [640, 480], "frames": [)" + outside + "," + frame0 + ", {\"index\": ]}",
      // A bad frame and a bad fps after the frames: the fps is named first.
      R"({"image_size": [640, 480], "frames": [)" + unknown + R"(], "fps": -1})",
      // Bad or repeated image_size, repeated frames key, repeated index.
      R"({"image_size": [640, -480], "frames": [)" + frame0 + "]}",
      R"({"image_size": [640, 480], "frames": [)" + outside + R"(], "image_size": [800, 600]})",
      R"({"image_size": [640, 480], "frames": [)" + outside + R"(], "frames": [)" + frame0 + "]}",
      R"({"image_size": [640, 480], "frames": [)" + frame0 + "," + frame0 + "]}",
      R"({"image_size": [640, 480], "frames": )" + frame0 + "}",
      // Not our format after all: COCO with a "frames" key.
      R"({"image_size": [640, 480], "frames": [)" + unknown + R"(], "images": [], "annotations": []})",
  };
  int n = 0;
  for (const std::string& text : cases) {
    SCOPED_TRACE(text);
    const fs::path path = File("case" + std::to_string(n++) + ".json", text);
    KeypointSequence whole, streamed;
    const std::string whole_error = ReadWholeThenConvert(text, path.string(), {}, &whole);
    const std::string streamed_error = ErrorOf([&] { streamed = ReadKeypoints(path); });
    EXPECT_EQ(streamed_error, whole_error);
    if (whole_error == "<no exception>") ExpectSameSequences(streamed, whole);
  }
}

TEST_F(KeypointsIoTest, StreamedReadingOfAWrittenSequence) {
  KeypointSequence sequence;
  sequence.width = 640;
  sequence.height = 480;
  sequence.fps = 50;
  for (int i = 0; i < 300; ++i) {
    KeypointFrame frame;
    frame.index = 299 - i;
    for (int j = 0; j < kNumJoints; ++j)
      if ((i + j) % 5 != 0)
        frame.joints[j] = Keypoint{Eigen::Vector2d(i + 0.25 * j, 479.5 - j), 0.5 + j / 40.0};
    sequence.frames.push_back(frame);
  }
  const fs::path path = dir_ / "long.json";
  WriteKeypointsJson(path, sequence);
  KeypointReadOptions options;
  options.min_confidence = 0.6;
  KeypointSequence whole;
  ASSERT_EQ(ReadWholeThenConvert(ReadTextFile(path), path.string(), options, &whole),
            "<no exception>");
  const KeypointSequence streamed = ReadKeypoints(path, options);
  ExpectSameSequences(streamed, whole);
  ASSERT_EQ(streamed.frames.size(), 300u);
  EXPECT_EQ(streamed.frames.front().index, 0);
  options.format = KeypointFormat::kMonocap;
  ExpectSameSequences(ReadKeypoints(path, options), whole);
}

TEST(KeypointFormatTest, Names) {
  EXPECT_EQ(KeypointFormatFromName("auto"), KeypointFormat::kAuto);
  EXPECT_EQ(KeypointFormatFromName("monocap"), KeypointFormat::kMonocap);
  EXPECT_EQ(KeypointFormatFromName("openpose"), KeypointFormat::kOpenPose);
  EXPECT_EQ(KeypointFormatFromName("coco"), KeypointFormat::kCoco);
  EXPECT_EQ(KeypointFormatFromName("openpifpaf"), KeypointFormat::kOpenPifPaf);
  for (auto f : {KeypointFormat::kAuto, KeypointFormat::kMonocap, KeypointFormat::kOpenPose,
                 KeypointFormat::kCoco, KeypointFormat::kMmpose, KeypointFormat::kYolo,
                 KeypointFormat::kOpenPifPaf})
    EXPECT_EQ(KeypointFormatFromName(KeypointFormatName(f)), f);
  EXPECT_THAT(ErrorOf([] { KeypointFormatFromName("mpii"); }),
              AllOf(HasSubstr("\"mpii\""),
                    HasSubstr("auto, monocap, openpose, coco, mmpose, yolo, openpifpaf")));
}

TEST(KeypointReadOptionsTest, Check) {
  EXPECT_EQ(KeypointReadOptions{}.Check(), "");
  KeypointReadOptions o;
  o.image_width = 640;
  EXPECT_THAT(o.Check(), HasSubstr("image size"));
  o.image_height = 480;
  EXPECT_EQ(o.Check(), "");
  o.fps = 0;
  EXPECT_THAT(o.Check(), HasSubstr("fps"));
  o = {};
  o.min_confidence = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(o.Check(), HasSubstr("min_confidence"));
  o = {};
  o.outside_tolerance_px = -1;
  EXPECT_THAT(o.Check(), HasSubstr("outside_tolerance_px"));
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints("whatever.json", o); }),
              HasSubstr("keypoint options"));
}

// ---------------------------------------------------------------------------
// OpenPose.

using Triple = std::array<double, 3>;

// A person of `n` keypoints (25 or 18), zero triples except `points`.
json OpenPosePerson(int n, const std::map<int, Triple>& points) {
  std::vector<double> values(3 * n, 0.0);
  for (const auto& [i, p] : points)
    for (int k = 0; k < 3; ++k) values[3 * i + k] = p[k];
  return {{"person_id", {-1}},
          {"pose_keypoints_2d", values},
          {"face_keypoints_2d", json::array()},
          {"hand_left_keypoints_2d", json::array()}};
}

std::string OpenPoseFile(const std::vector<json>& people) {
  return json{{"version", 1.3}, {"people", people}}.dump();
}

// A standing person facing the camera, BODY_25 indices, shifted by dx.
std::map<int, Triple> Body25Points(double dx) {
  return {{0, {320 + dx, 100, 0.9}},  {1, {320 + dx, 140, 0.8}},  {2, {290 + dx, 140, 0.9}},
          {3, {280 + dx, 180, 0.9}},  {4, {275 + dx, 220, 0.9}},  {5, {350 + dx, 140, 0.9}},
          {6, {360 + dx, 180, 0.9}},  {7, {365 + dx, 220, 0.9}},  {8, {320 + dx, 240, 0.7}},
          {9, {305 + dx, 240, 0.9}},  {10, {303 + dx, 300, 0.9}}, {11, {302 + dx, 360, 0.9}},
          {12, {335 + dx, 240, 0.9}}, {13, {337 + dx, 300, 0.9}}, {14, {338 + dx, 360, 0.9}},
          {15, {315 + dx, 95, 0.9}},  {16, {325 + dx, 95, 0.9}},  {17, {310 + dx, 100, 0.6}},
          {18, {330 + dx, 100, 0.5}}, {19, {340 + dx, 370, 0.9}}, {22, {300 + dx, 370, 0.9}}};
}

// The same person in COCO-18 order.
std::map<int, Triple> Coco18Points(double dx) {
  const auto b = Body25Points(dx);
  const int body25_of_coco18[18] = {0, 1, 2, 3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18};
  std::map<int, Triple> out;
  for (int i = 0; i < 18; ++i) out[i] = b.at(body25_of_coco18[i]);
  return out;
}

constexpr double kChestFraction = 20.0 / 54.0;  // Table 2: L1 / (L1 + L2)

// Checks the standing person of Body25Points(dx) mapped to our joints.
void ExpectStandingPerson(const Keypoints2D& j, double dx, double pelvis_confidence) {
  ExpectPoint(j[kPelvis], 320 + dx, 240, pelvis_confidence, "pelvis");
  ExpectPoint(j[kNeckBase], 320 + dx, 140, 0.8, "neck_base");
  ExpectPoint(j[kChest], 320 + dx, 240 + kChestFraction * (140 - 240), std::min(pelvis_confidence, 0.8),
              "chest at 20/54 from the pelvis");
  ExpectPoint(j[kHead], 320 + dx, 100, 0.5, "head = ears' midpoint");
  ExpectPoint(j[kRightShoulder], 290 + dx, 140, 0.9, "right_shoulder");
  ExpectPoint(j[kRightElbow], 280 + dx, 180, 0.9, "right_elbow");
  ExpectPoint(j[kRightWrist], 275 + dx, 220, 0.9, "right_wrist");
  ExpectPoint(j[kLeftShoulder], 350 + dx, 140, 0.9, "left_shoulder");
  ExpectPoint(j[kLeftElbow], 360 + dx, 180, 0.9, "left_elbow");
  ExpectPoint(j[kLeftWrist], 365 + dx, 220, 0.9, "left_wrist");
  ExpectPoint(j[kRightHip], 305 + dx, 240, 0.9, "right_hip");
  ExpectPoint(j[kRightKnee], 303 + dx, 300, 0.9, "right_knee");
  ExpectPoint(j[kRightAnkle], 302 + dx, 360, 0.9, "right_ankle");
  ExpectPoint(j[kLeftHip], 335 + dx, 240, 0.9, "left_hip");
  ExpectPoint(j[kLeftKnee], 337 + dx, 300, 0.9, "left_knee");
  ExpectPoint(j[kLeftAnkle], 338 + dx, 360, 0.9, "left_ankle");
}

KeypointReadOptions WithSize(int width = 640, int height = 480) {
  KeypointReadOptions options;
  options.image_width = width;
  options.image_height = height;
  return options;
}

TEST_F(KeypointsIoTest, OpenPoseBody25FolderWithGapStrayFileAndTwoPeople) {
  const fs::path folder = dir_ / "openpose";
  fs::create_directory(folder);
  // Frame 0: one person. Frame 1: a small person listed first, then the big one.
  WriteText(folder / "clip_000000000000_keypoints.json",
            OpenPoseFile({OpenPosePerson(25, Body25Points(0))}));
  WriteText(folder / "clip_000000000001_keypoints.json",
            OpenPoseFile({OpenPosePerson(25, {{0, {10, 10, 0.9}}, {8, {20, 30, 0.9}}}),
                          OpenPosePerson(25, Body25Points(10))}));
  // Frame 2 is missing (a gap). Frame 3: no person. Frame 4: ears and nose gone,
  // a (0, 0, 0) wrist and a low-confidence one.
  WriteText(folder / "clip_000000000003_keypoints.json", OpenPoseFile({}));
  auto points = Body25Points(40);  // on its way, 10 px a frame
  points[17] = {0, 0, 0};
  points[18] = {390, 100, 0.01};
  points[0] = {0, 0, 0};
  points[7] = {0, 0, 0};
  points[4] = {335, 220, 0.02};
  WriteText(folder / "clip_000000000004_keypoints.json",
            OpenPoseFile({OpenPosePerson(25, points)}));
  // Files to ignore.
  WriteText(folder / "notes.txt", "not json");
  WriteText(folder / "clip_keypoints.json", "{}");
  WriteText(folder / "clip_000000000009_keypoints.json.bak", "garbage");
  fs::create_directory(folder / "sub_000000000005_keypoints.json");

  KeypointReadOptions options = WithSize(640, 480);
  options.fps = 24;
  const KeypointSequence read = ReadKeypoints(folder, options);
  EXPECT_EQ(read.width, 640);
  EXPECT_EQ(read.height, 480);
  EXPECT_EQ(read.fps, 24);
  ASSERT_EQ(read.frames.size(), 4u);
  EXPECT_EQ(read.frames[0].index, 0);
  EXPECT_EQ(read.frames[1].index, 1);
  EXPECT_EQ(read.frames[2].index, 3);
  EXPECT_EQ(read.frames[3].index, 4);
  ExpectStandingPerson(read.frames[0].joints, 0, 0.7);
  ExpectStandingPerson(read.frames[1].joints, 10, 0.7);  // the larger person, followed
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_FALSE(read.frames[2].joints[j].has_value()) << "no person: " << JointName(j);
  const Keypoints2D& j4 = read.frames[3].joints;
  ExpectPoint(j4[kHead], 360, 95, 0.9, "head = eyes' midpoint without ears and nose");
  EXPECT_FALSE(j4[kLeftWrist].has_value()) << "(0, 0, 0) is missing";
  EXPECT_FALSE(j4[kRightWrist].has_value()) << "confidence 0.02 < 0.05";
  ExpectPoint(j4[kLeftElbow], 400, 180, 0.9, "left_elbow");
}

TEST_F(KeypointsIoTest, OpenPoseHeadFallsBackToNose) {
  const fs::path folder = dir_ / "op";
  fs::create_directory(folder);
  auto points = Body25Points(0);
  points.erase(18);  // one ear only
  WriteText(folder / "x_000000000007_keypoints.json", OpenPoseFile({OpenPosePerson(25, points)}));
  const KeypointSequence read = ReadKeypoints(folder, WithSize());
  ASSERT_EQ(read.frames.size(), 1u);
  EXPECT_EQ(read.frames[0].index, 7);
  ExpectPoint(read.frames[0].joints[kHead], 320, 100, 0.9, "head = nose");
}

TEST_F(KeypointsIoTest, OpenPoseDerivedJointMissingWithItsSource) {
  const fs::path folder = dir_ / "op";
  fs::create_directory(folder);
  auto points = Body25Points(0);
  points[8] = {0, 0, 0};  // MidHip missing: pelvis and chest missing
  WriteText(folder / "x_000000000000_keypoints.json", OpenPoseFile({OpenPosePerson(25, points)}));
  const Keypoints2D j = ReadKeypoints(folder, WithSize()).frames[0].joints;
  EXPECT_FALSE(j[kPelvis].has_value());
  EXPECT_FALSE(j[kChest].has_value());
  EXPECT_TRUE(j[kNeckBase].has_value());
  EXPECT_TRUE(j[kRightHip].has_value());
}

TEST_F(KeypointsIoTest, OpenPoseCoco18Folder) {
  const fs::path folder = dir_ / "coco18";
  fs::create_directory(folder);
  WriteText(folder / "run_000000000010_keypoints.json",
            OpenPoseFile({OpenPosePerson(18, Coco18Points(0))}));
  WriteText(folder / "run_000000000012_keypoints.json",
            OpenPoseFile({OpenPosePerson(18, Coco18Points(30)),
                          OpenPosePerson(18, {{1, {600, 400, 0.9}}, {2, {610, 420, 0.9}}})}));
  WriteText(folder / "README.md", "stray");
  const KeypointSequence read = ReadKeypoints(folder, WithSize());
  ASSERT_EQ(read.frames.size(), 2u);
  EXPECT_EQ(read.frames[0].index, 10);
  EXPECT_EQ(read.frames[1].index, 12);
  // COCO-18 has no MidHip: the pelvis is the hips' midpoint (confidence 0.9).
  ExpectStandingPerson(read.frames[0].joints, 0, 0.9);
  ExpectStandingPerson(read.frames[1].joints, 30, 0.9);
}

TEST_F(KeypointsIoTest, OpenPoseSingleFile) {
  const fs::path path =
      File("shot_000000000042_keypoints.json", OpenPoseFile({OpenPosePerson(25, Body25Points(0))}));
  const KeypointSequence read = ReadKeypoints(path, WithSize());
  ASSERT_EQ(read.frames.size(), 1u);
  EXPECT_EQ(read.frames[0].index, 42);
  ExpectStandingPerson(read.frames[0].joints, 0, 0.7);
}

TEST_F(KeypointsIoTest, OpenPoseErrorNoImageSize) {
  const fs::path folder = dir_ / "op_folder";
  fs::create_directory(folder);
  WriteText(folder / "x_000000000000_keypoints.json", OpenPoseFile({}));
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder); }),
              AllOf(HasSubstr("op_folder"), HasSubstr("--image-size WxH")));
}

TEST_F(KeypointsIoTest, OpenPoseErrorFolderWithoutOpenPoseFiles) {
  const fs::path folder = dir_ / "empty_folder";
  fs::create_directory(folder);
  WriteText(folder / "notes.txt", "hello");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("empty_folder"), HasSubstr("no keypoint files"),
                    HasSubstr("_keypoints.json"), HasSubstr("000012.json")));
  KeypointReadOptions openpose = WithSize();
  openpose.format = KeypointFormat::kOpenPose;
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, openpose); }),
              AllOf(HasSubstr("empty_folder"), HasSubstr("no OpenPose files")));
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, {.format = KeypointFormat::kCoco}); }),
              AllOf(HasSubstr("empty_folder"), HasSubstr("is a folder")));
}

TEST_F(KeypointsIoTest, OpenPoseErrorFileThatFailsToParse) {
  const fs::path folder = dir_ / "op";
  fs::create_directory(folder);
  WriteText(folder / "x_000000000000_keypoints.json", OpenPoseFile({}));
  WriteText(folder / "x_000000000001_keypoints.json", R"({"people": [)");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("x_000000000001_keypoints.json"), HasSubstr("malformed JSON")));
}

TEST_F(KeypointsIoTest, OpenPoseErrorWrongStructure) {
  const fs::path folder = dir_ / "op";
  fs::create_directory(folder);
  const fs::path file = folder / "x_000000000003_keypoints.json";
  const auto error = [&](const std::string& text) {
    WriteText(file, text);
    return ErrorOf([&] { ReadKeypoints(folder, WithSize()); });
  };
  EXPECT_THAT(error(R"({"version": 1.3})"),
              AllOf(HasSubstr("x_000000000003_keypoints.json: people"), HasSubstr("missing")));
  EXPECT_THAT(error(R"({"people": 3})"),
              HasSubstr("x_000000000003_keypoints.json: people: expected an array"));
  EXPECT_THAT(error(R"({"people": [{"face_keypoints_2d": []}]})"),
              AllOf(HasSubstr("x_000000000003_keypoints.json: people[0].pose_keypoints_2d"),
                    HasSubstr("missing")));
  EXPECT_THAT(error(json{{"people", {{{"pose_keypoints_2d", std::vector<double>(51, 1.0)}}}}}.dump()),
              AllOf(HasSubstr("x_000000000003_keypoints.json: people[0].pose_keypoints_2d"),
                    HasSubstr("75 numbers (BODY_25) or 54"), HasSubstr("got 51")));
  json person = OpenPosePerson(25, Body25Points(0));
  person["pose_keypoints_2d"][4] = "a";
  EXPECT_THAT(error(json{{"people", {OpenPosePerson(25, {}), person}}}.dump()),
              AllOf(HasSubstr("x_000000000003_keypoints.json: people[1].pose_keypoints_2d[4]"),
                    HasSubstr("finite number (Neck y)")));
}

TEST_F(KeypointsIoTest, OpenPoseErrorJointOutsideImage) {
  const fs::path folder = dir_ / "op";
  fs::create_directory(folder);
  WriteText(folder / "x_000000000002_keypoints.json",
            OpenPoseFile({OpenPosePerson(25, Body25Points(0))}));
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize(320, 480)); }),
              AllOf(HasSubstr("x_000000000002_keypoints.json: people[0]"), HasSubstr("frame index 2"),
                    HasSubstr("joint left_shoulder"), HasSubstr("(350, 140)"),
                    HasSubstr("320x480 image")));
}

TEST_F(KeypointsIoTest, OpenPoseErrorRepeatedFrameNumber) {
  const fs::path folder = dir_ / "op";
  fs::create_directory(folder);
  WriteText(folder / "a_000000000002_keypoints.json", OpenPoseFile({}));
  WriteText(folder / "b_2_keypoints.json", OpenPoseFile({}));
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("_keypoints.json"), HasSubstr("frame number 2 repeats")));
}

// ---------------------------------------------------------------------------
// COCO.

// A standing person as COCO-17 keypoints (x, y, v), shifted by dx.
std::vector<double> Coco17Keypoints(double dx, double v = 2) {
  const std::array<std::array<double, 2>, 17> xy = {{{320, 100}, {325, 95}, {315, 95},
                                                     {330, 100}, {310, 100}, {350, 140},
                                                     {290, 140}, {360, 180}, {280, 180},
                                                     {365, 220}, {275, 220}, {335, 240},
                                                     {305, 240}, {337, 300}, {303, 300},
                                                     {338, 360}, {302, 360}}};
  std::vector<double> out;
  for (const auto& p : xy) {
    out.push_back(p[0] + dx);
    out.push_back(p[1]);
    out.push_back(v);
  }
  return out;
}

// Checks Coco17Keypoints(dx) mapped to our joints with confidence c.
void ExpectCocoPerson(const Keypoints2D& j, double dx, double c) {
  ExpectPoint(j[kPelvis], 320 + dx, 240, c, "pelvis = hips' midpoint");
  ExpectPoint(j[kNeckBase], 320 + dx, 140, c, "neck_base = shoulders' midpoint");
  ExpectPoint(j[kChest], 320 + dx, 240 - kChestFraction * 100, c, "chest");
  ExpectPoint(j[kHead], 320 + dx, 100, c, "head = ears' midpoint");
  ExpectPoint(j[kLeftShoulder], 350 + dx, 140, c, "left_shoulder");
  ExpectPoint(j[kRightShoulder], 290 + dx, 140, c, "right_shoulder");
  ExpectPoint(j[kLeftElbow], 360 + dx, 180, c, "left_elbow");
  ExpectPoint(j[kRightElbow], 280 + dx, 180, c, "right_elbow");
  ExpectPoint(j[kLeftWrist], 365 + dx, 220, c, "left_wrist");
  ExpectPoint(j[kRightWrist], 275 + dx, 220, c, "right_wrist");
  ExpectPoint(j[kLeftHip], 335 + dx, 240, c, "left_hip");
  ExpectPoint(j[kRightHip], 305 + dx, 240, c, "right_hip");
  ExpectPoint(j[kLeftKnee], 337 + dx, 300, c, "left_knee");
  ExpectPoint(j[kRightKnee], 303 + dx, 300, c, "right_knee");
  ExpectPoint(j[kLeftAnkle], 338 + dx, 360, c, "left_ankle");
  ExpectPoint(j[kRightAnkle], 302 + dx, 360, c, "right_ankle");
}

json CocoImage(const json& id, int width = 640, int height = 480) {
  return {{"id", id}, {"width", width}, {"height", height}, {"file_name", "x.jpg"}};
}

json CocoAnnotation(const json& image_id, const std::vector<double>& keypoints) {
  return {{"image_id", image_id}, {"category_id", 1}, {"keypoints", keypoints},
          {"num_keypoints", 17}, {"iscrowd", 0}};
}

TEST_F(KeypointsIoTest, CocoDatasetForm) {
  std::vector<double> small(51, 0.0);
  small[0] = 10, small[1] = 10, small[2] = 2;
  small[33] = 12, small[34] = 20, small[35] = 2;
  std::vector<double> no_ears = Coco17Keypoints(-40);
  no_ears[3 * 3 + 2] = 0;  // left ear not labelled: head = nose
  json dataset = {
      {"images", {CocoImage(7), CocoImage(3), CocoImage(5)}},
      {"annotations",
       {CocoAnnotation(7, small), CocoAnnotation(7, Coco17Keypoints(-20)),
        CocoAnnotation(3, no_ears)}},
      {"categories", {{{"id", 1}, {"name", "person"}}}}};
  const fs::path path = File("person_keypoints.json", dataset.dump());
  const KeypointSequence read = ReadKeypoints(path);  // auto: COCO
  EXPECT_EQ(read.width, 640);
  EXPECT_EQ(read.height, 480);
  ASSERT_EQ(read.frames.size(), 3u);
  EXPECT_EQ(read.frames[0].index, 3);
  EXPECT_EQ(read.frames[1].index, 5);
  EXPECT_EQ(read.frames[2].index, 7);
  ExpectPoint(read.frames[0].joints[kHead], 280, 100, 1.0, "head = nose");
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_FALSE(read.frames[1].joints[j].has_value()) << "image 5 has no annotation";
  ExpectCocoPerson(read.frames[2].joints, -20, 1.0);  // the larger person, followed
}

// Coco17Keypoints(dx) scaled by `scale` about its pelvis (320 + dx, 240).
std::vector<double> ScaledCoco17(double dx, double scale) {
  std::vector<double> v = Coco17Keypoints(dx);
  for (int p = 0; p < 17; ++p) {
    v[3 * p] = 320 + dx + scale * (v[3 * p] - 320 - dx);
    v[3 * p + 1] = 240 + scale * (v[3 * p + 1] - 240);
  }
  return v;
}

TEST_F(KeypointsIoTest, CocoFollowsThePerformerAcrossImages) {
  // A performer walking right 5 px an image and a bystander 200 px to its
  // right, listed first, larger (and of higher score) on image 2 only.
  json dataset = {{"images", {CocoImage(1), CocoImage(2), CocoImage(3)}},
                  {"annotations",
                   {CocoAnnotation(1, ScaledCoco17(200, 0.9)), CocoAnnotation(1, Coco17Keypoints(0)),
                    CocoAnnotation(2, ScaledCoco17(205, 1.1)), CocoAnnotation(2, Coco17Keypoints(5)),
                    CocoAnnotation(3, ScaledCoco17(210, 0.9)),
                    CocoAnnotation(3, Coco17Keypoints(10))}}};
  json results = json::array();
  const double scores[3][2] = {{0.5, 0.9}, {0.8, 0.4}, {0.3, 0.9}};
  for (int i = 0; i < 3; ++i) {
    results.push_back({{"image_id", i + 1}, {"keypoints", Coco17Keypoints(200 + 5 * i, 0.9)},
                       {"score", scores[i][0]}});
    results.push_back({{"image_id", i + 1}, {"keypoints", Coco17Keypoints(5 * i, 0.9)},
                       {"score", scores[i][1]}});
  }
  const fs::path dataset_path = File("dataset.json", dataset.dump());
  const fs::path results_path = File("results.json", results.dump());
  for (const PersonRule rule : {PersonRule::kFollow, PersonRule::kLargest}) {
    KeypointReadOptions o = WithSize();
    o.people.rule = rule;
    PersonChoiceSummary people;
    for (const fs::path& path : {dataset_path, results_path}) {
      SCOPED_TRACE(path.filename().string() + " " + PersonRuleName(rule));
      const KeypointSequence read = ReadKeypoints(path, o, nullptr, &people);
      ASSERT_EQ(read.frames.size(), 3u);
      for (int i = 0; i < 3; ++i) {
        const double x = rule == PersonRule::kLargest && i == 1 ? 525 : 320 + 5 * i;
        EXPECT_NEAR(read.frames[i].joints[kPelvis]->px.x(), x, 1e-9) << "image " << i + 1;
      }
      EXPECT_EQ(people.rule, rule);
      EXPECT_EQ(people.frames, 3);
      EXPECT_EQ(people.frames_with_several, 3);
      EXPECT_EQ(people.frames_left_empty, 0);
    }
  }
}

TEST_F(KeypointsIoTest, AlphaPoseResultsFileNamesAndTrackIds) {
  // AlphaPose's results: image ids are file names (frame 2 has nobody and
  // is absent), "idx" its tracker's identities; the performer (idx 1) is
  // listed second and is not the highest score on image 3.
  json results = json::array();
  const double score_of_1[3] = {0.9, 0.9, 0.5};
  const char* names[3] = {"000000.jpg", "000001.jpg", "000003.jpg"};
  for (int i = 0; i < 3; ++i) {
    results.push_back({{"image_id", names[i]}, {"category_id", 1},
                       {"keypoints", Coco17Keypoints(200, 0.9)}, {"score", 0.6}, {"idx", 2}});
    results.push_back({{"image_id", names[i]}, {"category_id", 1},
                       {"keypoints", Coco17Keypoints(2 * i, 0.9)}, {"score", score_of_1[i]},
                       {"idx", json::array({1})}});
  }
  PersonChoiceSummary people;
  const KeypointSequence read =
      ReadKeypoints(File("alphapose-results.json", results.dump()), WithSize(), nullptr, &people);
  ASSERT_EQ(read.frames.size(), 3u);
  EXPECT_EQ(read.frames[0].index, 0);
  EXPECT_EQ(read.frames[1].index, 1);
  EXPECT_EQ(read.frames[2].index, 3) << "the number in the file name, not the list position";
  for (int i = 0; i < 3; ++i) ExpectCocoPerson(read.frames[i].joints, 2 * i, 0.9);
  EXPECT_EQ(people.by_track_id, 2);
  // Names that repeat a number, or without one, keep the list order.
  results[4]["image_id"] = results[5]["image_id"] = "cam2_000001.jpg";
  const KeypointSequence again = ReadKeypoints(File("repeat.json", results.dump()), WithSize());
  EXPECT_EQ(again.frames[2].index, 2);
}

TEST_F(KeypointsIoTest, OpenPoseTrackingPersonIds) {
  // OpenPose run with --tracking: person_id >= 0 (-1 means untracked).
  const fs::path folder = dir_ / "op_tracked";
  fs::create_directory(folder);
  for (int i = 0; i < 3; ++i) {
    json far = OpenPosePerson(25, Body25Points(i == 2 ? 180 : 2 * i));
    far["person_id"] = {4};
    json other = OpenPosePerson(25, Body25Points(i == 2 ? 4 : 150));
    other["person_id"] = {5};
    WriteText(folder / ("t_00000000000" + std::to_string(i) + "_keypoints.json"),
              OpenPoseFile({far, other}));
  }
  PersonChoiceSummary people;
  const KeypointSequence read = ReadKeypoints(folder, WithSize(), nullptr, &people);
  ASSERT_EQ(read.frames.size(), 3u);
  ExpectStandingPerson(read.frames[1].joints, 2, 0.7);  // id 4
  // Frame 2: id 4 is 178 px away, more than any motion goes, while id 5 is
  // where the performer was: the tracker swapped the ids.
  ExpectStandingPerson(read.frames[2].joints, 4, 0.7);
  EXPECT_EQ(people.by_track_id, 1);
  EXPECT_EQ(people.track_id_overruled, 1);
}

TEST_F(KeypointsIoTest, CocoDatasetStringIdsFollowTheImagesList) {
  json dataset = {{"images", {CocoImage("b"), CocoImage("a")}},
                  {"annotations", {CocoAnnotation("a", Coco17Keypoints(5))}}};
  const KeypointSequence read = CocoKeypointsFromJson(dataset, "ds.json");
  ASSERT_EQ(read.frames.size(), 2u);
  EXPECT_EQ(read.frames[0].index, 0);
  EXPECT_FALSE(read.frames[0].joints[kPelvis].has_value());  // image "b"
  EXPECT_EQ(read.frames[1].index, 1);
  ExpectCocoPerson(read.frames[1].joints, 5, 1.0);
}

TEST_F(KeypointsIoTest, PoseTrackIdsBeyondIntNumberFramesByFileName) {
  // PoseTrack 2018/21: image ids 1, the video's number and the frame's in
  // four digits (10003420000), beyond a 32-bit int; no image size; frames
  // without labels listed too; ears never labelled (head = nose); track ids.
  const long long base = 10003420000LL;
  json images = json::array(), annotations = json::array();
  for (int f = 0; f < 4; ++f) {
    char name[64];
    std::snprintf(name, sizeof name, "images/val/000342_mpii_test/%06d.jpg", f + 2);
    images.push_back({{"id", base + f + 2}, {"frame_id", base + f + 2}, {"vid_id", "000342"},
                      {"file_name", name}, {"is_labeled", f != 1}, {"nframes", 6}});
    if (f == 1) continue;
    std::vector<double> k = Coco17Keypoints(3 * f, 1);
    for (int ear : {3, 4}) k[3 * ear] = k[3 * ear + 1] = k[3 * ear + 2] = 0;
    k[1] = 104;  // the nose below the ears' midpoint (100): head = nose is told apart
    json a = {{"image_id", base + f + 2}, {"keypoints", k}, {"track_id", 0}, {"id", f}};
    annotations.push_back(a);
  }
  const fs::path path = File("000342_mpii_test.json",
                             json({{"images", images}, {"annotations", annotations}}).dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }), HasSubstr("--image-size WxH"));
  const KeypointSequence read = ReadKeypoints(path, WithSize());
  ASSERT_EQ(read.frames.size(), 4u);
  for (int f = 0; f < 4; ++f)
    EXPECT_EQ(read.frames[f].index, f + 2) << "the frame its file name numbers";
  EXPECT_FALSE(read.frames[1].joints[kPelvis].has_value()) << "an unlabelled frame";
  ExpectPoint(read.frames[0].joints[kHead], 320, 104, 1.0, "head = nose");
  ExpectPoint(read.frames[3].joints[kPelvis], 329, 240, 1.0, "pelvis");
  // File names that do not number the frames: PoseTrack's frame digits.
  for (json& image : images) image["file_name"] = "frame.jpg";
  const KeypointSequence unnamed = ReadKeypoints(
      File("unnamed.json", json({{"images", images}, {"annotations", annotations}}).dump()),
      WithSize());
  ASSERT_EQ(unnamed.frames.size(), 4u);
  EXPECT_EQ(unnamed.frames[0].index, 2);
  EXPECT_EQ(unnamed.frames[3].index, 5);
  // Detector results on such images (no file names): the same numbers as
  // the dataset's, though the first frames have no result.
  json results = json::array();
  for (int f : {5, 7})
    results.push_back({{"image_id", base + f}, {"keypoints", Coco17Keypoints(f, 0.9)}, {"score", 0.8}});
  const KeypointSequence res = ReadKeypoints(File("res_big.json", results.dump()), WithSize());
  ASSERT_EQ(res.frames.size(), 2u);
  EXPECT_EQ(res.frames[0].index, 5);
  EXPECT_EQ(res.frames[1].index, 7);
  // Large ids of no PoseTrack layout: the offset from the smallest.
  results[0]["image_id"] = 5'000'000'005LL;
  results[1]["image_id"] = 5'000'000'007LL;
  const KeypointSequence offsets = ReadKeypoints(File("res_off.json", results.dump()), WithSize());
  ASSERT_EQ(offsets.frames.size(), 2u);
  EXPECT_EQ(offsets.frames[0].index, 0);
  EXPECT_EQ(offsets.frames[1].index, 2);
  // Ids too far apart to number frames: named, with the largest.
  results[0]["image_id"] = base + 5;
  results[1]["image_id"] = base + 3000000000LL;
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(File("res_far.json", results.dump()), WithSize()); }),
              AllOf(HasSubstr("res_far.json: [1].image_id"), HasSubstr("image id 13003420000"),
                    HasSubstr("after the smallest, 10003420005")));
}

// An MMPose instance of Coco17Keypoints(dx) with score c, in a layout of
// `points` points (17 COCO, 26 Halpe, 133 COCO-WholeBody: the extra points
// elsewhere, at a high score).
json MmposeInstance(double dx, double c, int points = 17) {
  const std::vector<double> t = Coco17Keypoints(dx, c);
  json xy = json::array(), scores = json::array();
  for (int p = 0; p < points; ++p) {
    xy.push_back(p < 17 ? json::array({t[3 * p], t[3 * p + 1]}) : json::array({5.0, 6.0}));
    scores.push_back(p < 17 ? c : 0.99);
  }
  return {{"keypoints", xy}, {"keypoint_scores", scores},
          {"bbox", {{10.0, 20.0, 300.0, 400.0}}}, {"bbox_score", 0.9}};
}

TEST_F(KeypointsIoTest, MmposeVideoFileFollowsThePerformer) {
  // MMPose's inferencer on a video (pred_out_dir): one file, a frame per
  // element. A bystander 200 px right, listed first, larger on frame 1; the
  // performer Halpe-26 on frame 2, COCO-WholeBody on frame 0; listed out of
  // order.
  // The bystander at 200 + 5 f, scaled about its pelvis (0.9, then 1.5 on frame 1).
  const auto bystander = [](int f) {
    json b = MmposeInstance(200 + 5 * f, 0.8);
    const double scale = f == 1 ? 1.5 : 0.9, cx = 520 + 5 * f;
    for (auto& xy : b["keypoints"]) {
      xy[0] = cx + scale * (xy[0].get<double>() - cx);
      xy[1] = 240 + scale * (xy[1].get<double>() - 240);
    }
    return b;
  };
  json frames = json::array();
  for (int f : {1, 0, 2}) {
    const int points = f == 0 ? 133 : f == 2 ? 26 : 17;
    frames.push_back(
        {{"frame_id", f}, {"instances", {bystander(f), MmposeInstance(5 * f, 0.9, points)}}});
  }
  frames[1]["instances"][1]["keypoint_scores"][9] = 0.01;  // left wrist, frame 0: missing
  const fs::path path = File("video.json", frames.dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("video.json"), HasSubstr("MMPose files carry no image size"),
                    HasSubstr("--image-size WxH")));
  KeypointFormat format = KeypointFormat::kAuto;
  PersonChoiceSummary people;
  const KeypointSequence read = ReadKeypoints(path, WithSize(), &format, &people);
  EXPECT_EQ(format, KeypointFormat::kMmpose);
  EXPECT_EQ(KeypointFormatName(format), "mmpose");
  ASSERT_EQ(read.frames.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(read.frames[f].index, f);
    if (f == 0) {
      EXPECT_FALSE(read.frames[0].joints[kLeftWrist].has_value()) << "score below the threshold";
      ExpectPoint(read.frames[0].joints[kPelvis], 320, 240, 0.9, "pelvis, WholeBody's first 17");
    } else {
      ExpectCocoPerson(read.frames[f].joints, 5 * f, 0.9);
    }
  }
  EXPECT_EQ(people.frames_with_several, 3);
  KeypointReadOptions largest = WithSize();
  largest.people.rule = PersonRule::kLargest;
  EXPECT_NEAR(ReadKeypoints(path, largest).frames[1].joints[kPelvis]->px.x(), 525, 1e-9)
      << "the bystander is the largest on frame 1";
  KeypointReadOptions named = WithSize();
  named.format = KeypointFormat::kMmpose;
  EXPECT_EQ(ReadKeypoints(path, named).frames.size(), 3u);
  EXPECT_EQ(KeypointFormatFromName("mmpose"), KeypointFormat::kMmpose);
}

TEST_F(KeypointsIoTest, MmposeImageFilesAndTheirFolder) {
  // MMPose on images: one file per image, named after it, an array of
  // instances.
  const fs::path folder = dir_ / "mmpose_preds";
  fs::create_directory(folder);
  WriteText(folder / "000012.json", json::array({MmposeInstance(4, 0.7)}).dump());
  WriteText(folder / "000010.json", json::array({MmposeInstance(2, 0.7, 133)}).dump());
  WriteText(folder / "000011.json", json::array().dump());  // nobody on this image
  WriteText(folder / "notes.txt", "not a keypoint file");
  const KeypointSequence one = ReadKeypoints(folder / "000012.json", WithSize());
  ASSERT_EQ(one.frames.size(), 1u);
  EXPECT_EQ(one.frames[0].index, 12) << "the number in the file name";
  ExpectCocoPerson(one.frames[0].joints, 4, 0.7);
  KeypointFormat format = KeypointFormat::kAuto;
  const KeypointSequence all = ReadKeypoints(folder, WithSize(), &format);
  EXPECT_EQ(format, KeypointFormat::kMmpose);
  ASSERT_EQ(all.frames.size(), 3u);
  EXPECT_EQ(all.frames[0].index, 10);
  ExpectCocoPerson(all.frames[0].joints, 2, 0.7);
  EXPECT_EQ(all.frames[1].index, 11);
  EXPECT_FALSE(all.frames[1].joints[kPelvis].has_value());
  ExpectCocoPerson(all.frames[2].joints, 4, 0.7);
  // A folder with OpenPose files is OpenPose's.
  WriteText(folder / "v_000000000003_keypoints.json", OpenPoseFile({}));
  EXPECT_EQ(ReadKeypoints(folder, WithSize(), &format).frames.size(), 1u);
  EXPECT_EQ(format, KeypointFormat::kOpenPose);
  KeypointReadOptions mmpose = WithSize();
  mmpose.format = KeypointFormat::kMmpose;
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, mmpose); }),
              AllOf(HasSubstr("v_000000000003_keypoints.json"),
                    HasSubstr("expected an MMPose image's array of instances")));
  fs::remove(folder / "v_000000000003_keypoints.json");
  WriteText(folder / "summary.json", "{}");  // no number in its name: not a frame
  EXPECT_EQ(ReadKeypoints(folder, WithSize()).frames.size(), 3u);
  WriteText(folder / "frame_12.json", "[]");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("frame number 12 repeats"), HasSubstr("000012.json")));
}

TEST_F(KeypointsIoTest, MmposeErrorsNameTheFrameInstanceAndPoint) {
  const auto error = [&](const json& frames) {
    const fs::path path = File("mm.json", frames.dump());
    return ErrorOf([&] { ReadKeypoints(path, WithSize()); });
  };
  const auto video = [](const json& instance) {
    return json::array({{{"frame_id", 0}, {"instances", {instance}}}});
  };
  EXPECT_THAT(error(video(MmposeInstance(0, 0.9, 18))),
              AllOf(HasSubstr("mm.json: [0].instances[0].keypoints"), HasSubstr("17 [x, y] points"),
                    HasSubstr("got 18 points")));
  json short_scores = MmposeInstance(0, 0.9);
  short_scores["keypoint_scores"].erase(0);
  EXPECT_THAT(error(video(short_scores)),
              AllOf(HasSubstr("[0].instances[0].keypoint_scores"), HasSubstr("expected 17 scores"),
                    HasSubstr("got 16 values")));
  json bad_point = MmposeInstance(0, 0.9);
  bad_point["keypoints"][7] = 3;
  EXPECT_THAT(error(video(bad_point)),
              AllOf(HasSubstr("[0].instances[0].keypoints[7]"), HasSubstr("left_elbow")));
  json nan_x = MmposeInstance(0, 0.9);
  nan_x["keypoints"][9][1] = nullptr;
  EXPECT_THAT(error(video(nan_x)),
              AllOf(HasSubstr("[0].instances[0].keypoints[9][1]"), HasSubstr("finite number"),
                    HasSubstr("left_wrist y")));
  json no_scores = MmposeInstance(0, 0.9);
  no_scores.erase("keypoint_scores");
  EXPECT_THAT(error(json::array({no_scores})),
              AllOf(HasSubstr("mm.json: [0].keypoint_scores"), HasSubstr("missing")));
  EXPECT_THAT(error(json::array({{{"instances", json::array()}}})),
              AllOf(HasSubstr("mm.json: [0].frame_id"), HasSubstr("missing")));
  EXPECT_THAT(error(json::array({{{"frame_id", "a"}, {"instances", json::array()}}})),
              AllOf(HasSubstr("[0].frame_id"), HasSubstr("an integer")));
  EXPECT_THAT(error(json::array({{{"frame_id", 3}, {"instances", json::array()}},
                                 {{"frame_id", 3}, {"instances", json::array()}}})),
              AllOf(HasSubstr("[1].frame_id"), HasSubstr("repeats [0].frame_id")));
  EXPECT_THAT(error(json::array({{{"frame_id", 0}, {"instances", 5}}})),
              AllOf(HasSubstr("[0].instances"), HasSubstr("expected an array of instances")));
  json outside = MmposeInstance(600, 0.9);
  EXPECT_THAT(error(video(outside)),
              AllOf(HasSubstr("mm.json"), HasSubstr("frame index 0"), HasSubstr("outside the 640x480 image")));
  json three = MmposeInstance(0, 0.9);
  three["keypoints"][2] = {1.0, 2.0, 3.0};
  EXPECT_THAT(error(video(three)),
              AllOf(HasSubstr("[0].instances[0].keypoints[2]"), HasSubstr("3D points")));
  // A video's file in a folder of image files.
  const fs::path folder = dir_ / "mixed";
  fs::create_directory(folder);
  WriteText(folder / "000001.json", video(MmposeInstance(0, 0.9)).dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("000001.json"), HasSubstr("is a video's MMPose predictions")));
  // A pred_out_dir holding only a video's file (named after the video).
  const fs::path video_dir = dir_ / "video_preds";
  fs::create_directory(video_dir);
  WriteText(video_dir / "clip.json", video(MmposeInstance(0, 0.9)).dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(video_dir, WithSize()); }),
              AllOf(HasSubstr("no keypoint files"), HasSubstr("clip.json has no number"),
                    HasSubstr("pass it, not its folder")));
  EXPECT_EQ(ReadKeypoints(video_dir / "clip.json", WithSize()).frames.size(), 1u);
  KeypointReadOptions mmpose = WithSize();
  mmpose.format = KeypointFormat::kMmpose;
  const fs::path object = File("obj.json", json({{"people", json::array()}}).dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(object, mmpose); }),
              AllOf(HasSubstr("obj.json"), HasSubstr("expected MMPose predictions")));
}

TEST_F(KeypointsIoTest, MmposeDemoScriptFiles) {
  // MMPose's demo scripts (topdown_demo_with_mmdet.py --save-predictions):
  // {"meta_info": the dataset's description, "instance_info": ...}; a
  // video's frames counted from 1, an image's instances alone.
  json names = json::object();
  const char* coco[17] = {"nose",          "left_eye",       "right_eye",  "left_ear",
                          "right_ear",     "left_shoulder",  "right_shoulder", "left_elbow",
                          "right_elbow",   "left_wrist",     "right_wrist", "left_hip",
                          "right_hip",     "left_knee",      "right_knee", "left_ankle",
                          "right_ankle"};
  for (int p = 0; p < 17; ++p) names[std::to_string(p)] = coco[p];
  for (int p = 17; p < 26; ++p) names[std::to_string(p)] = "halpe_" + std::to_string(p);
  const json meta = {{"dataset_name", "halpe"}, {"num_keypoints", 26}, {"keypoint_id2name", names}};
  const json frames = json::array(
      {{{"frame_id", 2}, {"instances", {MmposeInstance(3, 0.8, 26)}}},
       {{"frame_id", 1}, {"instances", {MmposeInstance(1, 0.8, 26)}}}});
  const fs::path video =
      File("results_clip.json", json({{"meta_info", meta}, {"instance_info", frames}}).dump());
  KeypointFormat format = KeypointFormat::kAuto;
  const KeypointSequence seq = ReadKeypoints(video, WithSize(), &format);
  EXPECT_EQ(format, KeypointFormat::kMmpose);
  ASSERT_EQ(seq.frames.size(), 2u);
  EXPECT_EQ(seq.frames[0].index, 0) << "frame_id 1 is the video's first frame";
  ExpectCocoPerson(seq.frames[0].joints, 1, 0.8);
  EXPECT_EQ(seq.frames[1].index, 1);
  ExpectCocoPerson(seq.frames[1].joints, 3, 0.8);

  // An image's file, alone and in a folder of them (named results_<image>).
  const fs::path folder = dir_ / "demo_preds";
  fs::create_directory(folder);
  WriteText(folder / "results_000004.json",
            json({{"meta_info", meta}, {"instance_info", {MmposeInstance(2, 0.6, 26)}}}).dump());
  WriteText(folder / "results_000005.json",
            json({{"instance_info", {MmposeInstance(5, 0.6)}}}).dump());  // without meta_info
  const KeypointSequence image = ReadKeypoints(folder / "results_000004.json", WithSize());
  ASSERT_EQ(image.frames.size(), 1u);
  EXPECT_EQ(image.frames[0].index, 4);
  ExpectCocoPerson(image.frames[0].joints, 2, 0.6);
  const KeypointSequence both = ReadKeypoints(folder, WithSize());
  ASSERT_EQ(both.frames.size(), 2u);
  EXPECT_EQ(both.frames[1].index, 5);
  ExpectCocoPerson(both.frames[1].joints, 5, 0.6);

  // Errors: a layout that is not COCO's (an animal's 17 points), frame 0,
  // no instance_info, a video's file among image files.
  json animal = meta;
  animal["dataset_name"] = "ap10k";
  animal["keypoint_id2name"]["0"] = "L_Eye";
  const auto error = [&](const json& root) {
    return ErrorOf([&] { ReadKeypoints(File("demo.json", root.dump()), WithSize()); });
  };
  EXPECT_THAT(error({{"meta_info", animal}, {"instance_info", frames}}),
              AllOf(HasSubstr("demo.json: meta_info.keypoint_id2name.0"), HasSubstr("\"L_Eye\""),
                    HasSubstr("expected \"nose\""), HasSubstr("ap10k")));
  json zero = frames;
  zero[1]["frame_id"] = 0;
  EXPECT_THAT(error({{"meta_info", meta}, {"instance_info", zero}}),
              AllOf(HasSubstr("instance_info[1].frame_id"), HasSubstr("counts frames from 1")));
  json bad_point = frames;
  bad_point[0]["instances"][0]["keypoints"][7] = 3;
  EXPECT_THAT(error({{"instance_info", bad_point}}),
              HasSubstr("instance_info[0].instances[0].keypoints[7]"));
  KeypointReadOptions mmpose = WithSize();
  mmpose.format = KeypointFormat::kMmpose;
  EXPECT_THAT(ErrorOf([&] {
                ReadKeypoints(File("demo2.json", json({{"meta_info", meta}, {"instance_info", 3}}).dump()),
                              mmpose);
              }),
              AllOf(HasSubstr("demo2.json: instance_info"), HasSubstr("got 3")));
  WriteText(folder / "results_000006.json",
            json({{"meta_info", meta}, {"instance_info", frames}}).dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("results_000006.json: instance_info"),
                    HasSubstr("is a video's MMPose predictions")));
}

// A YOLO pose label line of Coco17Keypoints(dx) in a 640x480 image: class 0,
// the box, (x, y, confidence c) per point normalised (or (x, y) without c),
// then `tail` (the box's confidence, a track id).
std::string YoloLine(double dx, double c, bool with_confidence = true,
                     const std::string& tail = "", double scale = 1) {
  const std::vector<double> t = ScaledCoco17(dx, scale);
  std::string line = "0 0.5 0.5 0.2 0.6";
  for (int p = 0; p < 17; ++p) {
    line += " " + std::to_string(t[3 * p] / 640) + " " + std::to_string(t[3 * p + 1] / 480);
    if (with_confidence) line += " " + std::to_string(c);
  }
  return line + (tail.empty() ? "" : " " + tail) + "\n";
}

TEST_F(KeypointsIoTest, YoloLabelsOfAVideo) {
  // Ultralytics' save_txt on a video: "<video>_<frame>.txt", frames counted
  // from 1, no file for a frame with nobody; tracking adds a track id, the
  // bystander (id 7, listed first) larger on the third frame.
  const fs::path folder = dir_ / "labels";
  fs::create_directory(folder);
  WriteText(folder / "clip_1.txt",
            YoloLine(200, 0.8, true, "0.9 7", 0.9) + YoloLine(0, 0.9, true, "0.95 3"));
  WriteText(folder / "clip_2.txt",
            YoloLine(205, 0.8, true, "0.9 7", 0.9) + YoloLine(5, 0.9, true, "0.95 3"));
  WriteText(folder / "clip_4.txt",
            YoloLine(215, 0.8, true, "0.9 7", 1.2) + "\n" + YoloLine(15, 0.9, true, "0.95 3"));
  WriteText(folder / "notes.txt", "not a label file");
  KeypointFormat format = KeypointFormat::kAuto;
  PersonChoiceSummary people;
  const KeypointSequence read = ReadKeypoints(folder, WithSize(), &format, &people);
  EXPECT_EQ(format, KeypointFormat::kYolo);
  EXPECT_EQ(KeypointFormatName(format), "yolo");
  ASSERT_EQ(read.frames.size(), 3u);
  EXPECT_EQ(read.frames[0].index, 0) << "Ultralytics counts a video's frames from 1";
  EXPECT_EQ(read.frames[1].index, 1);
  EXPECT_EQ(read.frames[2].index, 3);
  for (int i = 0; i < 3; ++i) {
    const double dx = read.frames[i].index * 5;
    EXPECT_NEAR(read.frames[i].joints[kLeftWrist]->px.x(), 365 + dx, 1e-3);
    EXPECT_NEAR(read.frames[i].joints[kLeftWrist]->px.y(), 220, 1e-3);
    EXPECT_NEAR(read.frames[i].joints[kLeftWrist]->confidence, 0.9, 1e-6);
  }
  EXPECT_EQ(people.by_track_id, 2);
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder); }),
              AllOf(HasSubstr("labels"), HasSubstr("YOLO labels carry no image size"),
                    HasSubstr("--image-size WxH")));
  // Without keypoint confidences (39 numbers): confidence 1; (0, 0) unseen.
  std::string pairs = YoloLine(0, 0.9, false);
  const size_t wrist = pairs.find(std::to_string(365.0 / 640));
  ASSERT_NE(wrist, std::string::npos);
  pairs.replace(wrist, std::to_string(365.0 / 640).size() + 1 + std::to_string(220.0 / 480).size(),
                "0 0");
  const KeypointSequence one = ReadKeypoints(File("frame_7.txt", pairs), WithSize());
  ASSERT_EQ(one.frames.size(), 1u);
  EXPECT_EQ(one.frames[0].index, 6) << "a single label file of a video frame";
  EXPECT_FALSE(one.frames[0].joints[kLeftWrist].has_value());
  EXPECT_NEAR(one.frames[0].joints[kLeftElbow]->confidence, 1.0, 0);
  // Images named as a video's frames (img_7.jpg, img_8.jpg), saved beside
  // labels/ by Ultralytics: the labels are an image folder's, numbered as
  // the images are.
  const fs::path run = dir_ / "predict";
  fs::create_directories(run / "labels");
  WriteText(run / "labels" / "img_7.txt", YoloLine(0, 0.9));
  WriteText(run / "labels" / "img_8.txt", YoloLine(5, 0.9));
  EXPECT_EQ(ReadKeypoints(run / "labels", WithSize()).frames[0].index, 6) << "no images: a video";
  WriteText(run / "img_7.jpg", "an annotated image");
  const KeypointSequence images = ReadKeypoints(run / "labels", WithSize());
  ASSERT_EQ(images.frames.size(), 2u);
  EXPECT_EQ(images.frames[0].index, 7);
  EXPECT_EQ(images.frames[1].index, 8);
}

TEST_F(KeypointsIoTest, YoloLabelsOfImagesAndTheirErrors) {
  const fs::path folder = dir_ / "image_labels";
  fs::create_directory(folder);
  WriteText(folder / "000010.txt", YoloLine(2, 0.7));
  WriteText(folder / "000012.txt", YoloLine(4, 0.7, true, "0.88"));
  const KeypointSequence read = ReadKeypoints(folder, WithSize());
  ASSERT_EQ(read.frames.size(), 2u);
  EXPECT_EQ(read.frames[0].index, 10) << "an image's number as it is";
  EXPECT_EQ(read.frames[1].index, 12);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(read.frames[i].joints[kPelvis]->px.x(), 320 + 2 * (i + 1), 1e-3);
    EXPECT_NEAR(read.frames[i].joints[kHead]->px.y(), 100, 1e-3);
  }
  const auto error = [&](const std::string& name, const std::string& text) {
    return ErrorOf([&] { ReadKeypoints(File(name, text), WithSize()); });
  };
  EXPECT_THAT(error("short.txt", YoloLine(0, 0.9) + "0 0.5 0.5 0.1 0.1 0.2 0.2 1\n"),
              AllOf(HasSubstr("short.txt: line 2"), HasSubstr("56 numbers"), HasSubstr("got 8 numbers")));
  std::string word = YoloLine(0, 0.9);
  word.replace(word.find(" 0.5 0.5"), 4, " abc");
  EXPECT_THAT(error("word.txt", word),
              AllOf(HasSubstr("word.txt: line 1"), HasSubstr("value 2 is \"abc\""),
                    HasSubstr("finite number")));
  EXPECT_THAT(error("outside.txt", YoloLine(400, 0.9)),
              AllOf(HasSubstr("outside.txt"), HasSubstr("outside the 640x480 image")));
  KeypointReadOptions yolo = WithSize();
  yolo.format = KeypointFormat::kYolo;
  EXPECT_EQ(ReadKeypoints(folder, yolo).frames.size(), 2u);
  EXPECT_EQ(KeypointFormatFromName("yolo"), KeypointFormat::kYolo);
  // A stray classes.json does not make the folder MMPose's.
  WriteText(folder / "classes.json", "{}");
  KeypointFormat format = KeypointFormat::kAuto;
  EXPECT_EQ(ReadKeypoints(folder, WithSize(), &format).frames.size(), 2u);
  EXPECT_EQ(format, KeypointFormat::kYolo);
  // Tracking without save_conf: one extra value per line, the track id,
  // counted from 1 (a whole number in every line of the file).
  PersonChoiceSummary people;
  const fs::path tracked = dir_ / "tracked";
  fs::create_directory(tracked);
  for (int f = 1; f <= 3; ++f)
    WriteText(tracked / ("v_" + std::to_string(f) + ".txt"),
              YoloLine(200 + f, 0.8, true, "2", f == 3 ? 1.3 : 0.9) + YoloLine(f, 0.9, true, "1"));
  const KeypointSequence ids = ReadKeypoints(tracked, WithSize(), nullptr, &people);
  ASSERT_EQ(ids.frames.size(), 3u);
  EXPECT_NEAR(ids.frames[2].joints[kPelvis]->px.x(), 323, 1e-3) << "id 1 followed";
  EXPECT_EQ(people.by_track_id, 2);
  EXPECT_THAT(error("badid.txt", YoloLine(0, 0.9, true, "0.9 -1")),
              AllOf(HasSubstr("badid.txt: line 1"), HasSubstr("track id"), HasSubstr(">= 0")));
  EXPECT_THAT(error("nul.txt", YoloLine(0, 0.9) + std::string("\0\0", 2)),
              AllOf(HasSubstr("nul.txt: not a text file (byte"), HasSubstr("is 0x00")));
  EXPECT_THAT(error("f_99999999999.txt", YoloLine(0, 0.9)),
              AllOf(HasSubstr("f_99999999999.txt"), HasSubstr("beyond 2147483647")));
}

// An OpenPifPaf annotation of Coco17Keypoints(dx) with confidence c:
// COCO's 17 points, or COCO-WholeBody's 133 (the extra points elsewhere);
// `track_id` as a tracking decoder's "id_".
json OpenPifPafAnnotation(double dx, double c, int points = 17, int track_id = 0) {
  const std::vector<double> t = Coco17Keypoints(dx, c);
  json values = json::array();
  for (int p = 0; p < points; ++p)
    for (int k = 0; k < 3; ++k) values.push_back(p < 17 ? t[3 * p + k] : k == 2 ? 0.99 : 7.0);
  json a = {{"keypoints", values}, {"bbox", {270 + dx, 90, 100, 280}}, {"score", 0.6},
            {"category_id", 1}};
  if (track_id > 0) a["id_"] = track_id;
  return a;
}

TEST_F(KeypointsIoTest, OpenPifPafImageFilesAndTheirFolder) {
  // openpifpaf.predict --json-output: "<image>.predictions.json" per image,
  // an array of annotations (no image_id: the file is the image).
  const fs::path folder = dir_ / "pifpaf";
  fs::create_directory(folder);
  // A bystander 200 px right, listed first, smaller than the performer.
  const auto bystander = [](double dx) {
    json b = OpenPifPafAnnotation(dx, 0.8);
    for (size_t i = 0; i < b["keypoints"].size(); i += 3)
      b["keypoints"][i + 1] = 240 + 0.8 * (b["keypoints"][i + 1].get<double>() - 240);
    return b;
  };
  WriteText(folder / "000012.jpg.predictions.json",
            json::array({bystander(204), OpenPifPafAnnotation(4, 0.7)}).dump());
  WriteText(folder / "000010.jpg.predictions.json",
            json::array({OpenPifPafAnnotation(2, 0.7, 133)}).dump());
  WriteText(folder / "000011.jpg.predictions.json", "[]");  // nobody on this image
  WriteText(folder / "000011.jpg.predictions.jpeg", "not a keypoint file");
  WriteText(folder / "000012.jpg", "an image");
  KeypointFormat format = KeypointFormat::kAuto;
  const KeypointSequence one =
      ReadKeypoints(folder / "000012.jpg.predictions.json", WithSize(), &format);
  EXPECT_EQ(format, KeypointFormat::kOpenPifPaf);
  EXPECT_EQ(KeypointFormatName(format), "openpifpaf");
  ASSERT_EQ(one.frames.size(), 1u);
  EXPECT_EQ(one.frames[0].index, 12) << "the number in the image's name";
  ExpectCocoPerson(one.frames[0].joints, 4, 0.7);
  const KeypointSequence all = ReadKeypoints(folder, WithSize(), &format);
  EXPECT_EQ(format, KeypointFormat::kOpenPifPaf);
  ASSERT_EQ(all.frames.size(), 3u);
  EXPECT_EQ(all.frames[0].index, 10);
  ExpectCocoPerson(all.frames[0].joints, 2, 0.7);  // COCO-WholeBody's first 17
  EXPECT_EQ(all.frames[1].index, 11);
  EXPECT_FALSE(all.frames[1].joints[kPelvis].has_value());
  ExpectCocoPerson(all.frames[2].joints, 4, 0.7);
  // Without the name, an array of annotations whose points are numbers and
  // that have no image_id is OpenPifPaf's too; with --format, any name.
  const fs::path renamed = File("frame_5.json", json::array({OpenPifPafAnnotation(0, 0.9)}).dump());
  EXPECT_EQ(ReadKeypoints(renamed, WithSize(), &format).frames[0].index, 5);
  EXPECT_EQ(format, KeypointFormat::kOpenPifPaf);
  KeypointReadOptions named = WithSize();
  named.format = KeypointFormatFromName("openpifpaf");
  EXPECT_EQ(ReadKeypoints(folder, named).frames.size(), 3u);
  EXPECT_EQ(ReadKeypoints(File("7.json", "[]"), named).frames.at(0).index, 7);
  // Every error names the file, the annotation and the point.
  WriteText(folder / "000013.jpg.predictions.json",
            json::array({OpenPifPafAnnotation(0, 0.9, 14)}).dump());  // CrowdPose's 14
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("000013.jpg.predictions.json: [0].keypoints"),
                    HasSubstr("expected 51 numbers"), HasSubstr("got 42 values")));
  json wholebody = json::array({OpenPifPafAnnotation(0, 0.9, 133)});
  wholebody[0]["keypoints"][3 * 40 + 1] = "x";
  WriteText(folder / "000013.jpg.predictions.json", wholebody.dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("[0].keypoints[121]"), HasSubstr("(point 40 y)")));
  WriteText(folder / "000013.jpg.predictions.json",
            R"([{"category_id": 1, "category": "person", "score": 0.9, "bbox": [1, 2, 3, 4]}])");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              AllOf(HasSubstr("000013.jpg.predictions.json: [0].keypoints"),
                    HasSubstr("an object detection")));
  WriteText(folder / "000013.jpg.predictions.json", "{}");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder, WithSize()); }),
              HasSubstr("000013.jpg.predictions.json: expected an OpenPifPaf image's array"));
  fs::remove(folder / "000013.jpg.predictions.json");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(folder); }),
              AllOf(HasSubstr("OpenPifPaf files carry no image size"),
                    HasSubstr("--image-size WxH")));
  // Other numbered .json files beside them (MMPose's of the same images, a
  // video's OpenPifPaf lines) are ignored, also when their numbers repeat.
  WriteText(folder / "000012.json", json::array({MmposeInstance(9, 0.7)}).dump());
  WriteText(folder / "clip.mp4.openpifpaf.json", R"({"frame": 1, "predictions": []})");
  EXPECT_EQ(ReadKeypoints(folder, WithSize(), &format).frames.size(), 3u);
  EXPECT_EQ(format, KeypointFormat::kOpenPifPaf);
  // A name is no format: COCO results and our own keypoints keep theirs.
  const json coco = json::array({{{"image_id", 1}, {"category_id", 1}, {"score", 0.9},
                                  {"keypoints", Coco17Keypoints(0, 0.9)}},
                                 {{"image_id", 2}, {"category_id", 1}, {"score", 0.9},
                                  {"keypoints", Coco17Keypoints(1, 0.9)}}});
  EXPECT_EQ(ReadKeypoints(File("val.predictions.json", coco.dump()), WithSize(), &format)
                .frames.size(),
            2u);
  EXPECT_EQ(format, KeypointFormat::kCoco);
  WriteKeypointsJson(dir_ / "ours.openpifpaf.json", ExampleSequence());
  EXPECT_EQ(ReadKeypoints(dir_ / "ours.openpifpaf.json", {}, &format).frames.size(), 3u);
  EXPECT_EQ(format, KeypointFormat::kMonocap);
  // A folder of a video's lines alone says to pass the file.
  const fs::path video_folder = dir_ / "pifpaf_video";
  fs::create_directory(video_folder);
  WriteText(video_folder / "clip.mp4.openpifpaf.json", R"({"frame": 1, "predictions": []})");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(video_folder, WithSize()); }),
              AllOf(HasSubstr("no keypoint files in this folder"),
                    HasSubstr("clip.mp4.openpifpaf.json is a video's OpenPifPaf predictions "
                              "(one file: pass it")));
  // A folder without numbered predictions files is not OpenPifPaf's.
  const fs::path empty = dir_ / "pifpaf_none";
  fs::create_directory(empty);
  WriteText(empty / "summary.predictions.json", "[]");
  KeypointReadOptions pifpaf = WithSize();
  pifpaf.format = KeypointFormat::kOpenPifPaf;
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(empty, pifpaf); }),
              HasSubstr("no OpenPifPaf files in this folder"));
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(empty, WithSize()); }),
              HasSubstr("no keypoint files in this folder"));
  WriteText(empty / "7.json", "[]");
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(empty, pifpaf); }),
              AllOf(HasSubstr("no OpenPifPaf files in this folder"),
                    HasSubstr("000012.jpg.predictions.json")));
}

TEST(KeypointsIo, DerivedChestMovesToTheSkeletonsSplitOfTheTorso) {
  EXPECT_DOUBLE_EQ(ChestFraction(), 20.0 / 54.0);
  EXPECT_DOUBLE_EQ(ChestFraction(Skeleton()), 20.0 / 54.0);
  KeypointFrame f;
  f.joints[kPelvis] = Keypoint{Eigen::Vector2d(100, 300), 0.9};
  f.joints[kNeckBase] = Keypoint{Eigen::Vector2d(100, 100), 0.8};
  f.joints[kChest] = Keypoint{Eigen::Vector2d(100, 300 - 200 * 20.0 / 54.0), 0.8};
  MoveDerivedChest(&f, 0.5);
  EXPECT_NEAR((f.joints[kChest]->px - Eigen::Vector2d(100, 200)).norm(), 0, 1e-12);
  EXPECT_EQ(f.joints[kChest]->confidence, 0.8);
  KeypointFrame no_neck;
  no_neck.joints[kPelvis] = f.joints[kPelvis];
  MoveDerivedChest(&no_neck, 0.5);
  EXPECT_FALSE(no_neck.joints[kChest]);
}

TEST_F(KeypointsIoTest, LineReaderGivesEachFrameAsItsLineComes) {
  // monocap's frames, one per line: a byte order mark, CRLF, a blank line,
  // an index left out (the one after the last).
  std::istringstream ours(
      "\xEF\xBB\xBF{\"index\": 4, \"joints\": {\"pelvis\": [320, 240], \"head\": [321, 100, 0.9]}}\r\n"
      "\n"
      "{\"joints\": {\"pelvis\": [322, 241]}}\n"
      "{\"index\": 9, \"joints\": {\"pelvis\": [323, 242, 0.01]}}\n");
  KeypointLineReader reader(ours, "live", WithSize());
  EXPECT_EQ(reader.format(), KeypointFormat::kAuto);
  std::optional<KeypointFrame> f = reader.Next();
  ASSERT_TRUE(f);
  EXPECT_EQ(reader.format(), KeypointFormat::kMonocap);
  EXPECT_EQ(f->index, 4);
  EXPECT_EQ(f->joints[kHead]->px, Eigen::Vector2d(321, 100));
  f = reader.Next();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->index, 5);
  EXPECT_EQ(f->joints[kPelvis]->px, Eigen::Vector2d(322, 241));
  f = reader.Next();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->index, 9);
  EXPECT_FALSE(f->joints[kPelvis]) << "below the minimum confidence";
  EXPECT_FALSE(reader.Next());
  EXPECT_EQ(reader.frames_read(), 3);

  // OpenPifPaf's video lines: frame n is index n - 1.
  std::string text;
  for (int n : {1, 2})
    text += json{{"frame", n}, {"predictions", {OpenPifPafAnnotation(5 * n, 0.9)}}}.dump() + "\n";
  std::istringstream pifpaf(text);
  KeypointLineReader pp(pifpaf, "pp", WithSize());
  f = pp.Next();
  ASSERT_TRUE(f);
  EXPECT_EQ(pp.format(), KeypointFormat::kOpenPifPaf);
  EXPECT_EQ(f->index, 0);
  ExpectCocoPerson(f->joints, 5, 0.9);
  ASSERT_TRUE(pp.Next());
  EXPECT_FALSE(pp.Next());

  // Errors name the line.
  const auto error = [&](const std::string& lines, KeypointReadOptions o = {}) {
    if (o.image_width == 0) o = WithSize();
    std::istringstream in(lines);
    return ErrorOf([&] {
      KeypointLineReader r(in, "s.jsonl", o);
      while (r.Next()) {
      }
    });
  };
  EXPECT_THAT(error("{\"index\": 3, \"joints\": {}}\n{\"index\": 2, \"joints\": {}}\n"),
              AllOf(HasSubstr("s.jsonl: line 2.index"), HasSubstr("comes after frame 3 (line 1)")));
  EXPECT_THAT(error("{\"index\": 3, \"joints\": {}}\n{\"index\": 3, \"joints\": {}}\n"),
              HasSubstr("repeats line 1"));
  EXPECT_THAT(error("{\"joints\": {}}\n{\"joints\": {\"head\": [1, \"a\"]}}\n"),
              AllOf(HasSubstr("s.jsonl: line 2.joints.head"), HasSubstr("finite numbers")));
  EXPECT_THAT(error("{\"joints\": {}}\n{\"joints\": \n"),
              AllOf(HasSubstr("s.jsonl: line 2"), HasSubstr("one frame's JSON object per line")));
  EXPECT_THAT(error("[1, 2]\n"), HasSubstr("line 1: expected a frame: monocap's"));
  EXPECT_THAT(error("{\"joints\": {\"head\": [900, 10]}}\n"),
              AllOf(HasSubstr("line 1.joints.head"), HasSubstr("outside the 640x480 image")));
  KeypointReadOptions coco = WithSize();
  coco.format = KeypointFormat::kCoco;
  EXPECT_THAT(error("", coco), HasSubstr("--format coco has no line form"));
  std::istringstream none("");
  EXPECT_THAT(ErrorOf([&] { KeypointLineReader r(none, "s.jsonl", KeypointReadOptions{}); }),
              HasSubstr("--image-size"));
}

TEST_F(KeypointsIoTest, OpenPifPafVideoLinesFollowThePerformer) {
  // openpifpaf.video --json-output: "<video>.openpifpaf.json", one object
  // per line, "frame" counted from 1 (video frame 0 is "frame": 1), in order.
  std::string text;
  for (int f : {1, 2, 3}) {
    json bystander = OpenPifPafAnnotation(200 + 5 * (f - 1), 0.8, 17, 7);
    // Smaller than the performer, but larger on frame 2 (index 1).
    const double scale = f == 2 ? 1.5 : 0.9;
    for (size_t i = 0; i < bystander["keypoints"].size(); i += 3)
      bystander["keypoints"][i + 1] = 240 + scale * (bystander["keypoints"][i + 1].get<double>() - 240);
    json performer = OpenPifPafAnnotation(5 * (f - 1), 0.9, f == 3 ? 133 : 17, 3);
    text += json{{"frame", f}, {"predictions", {bystander, performer}}}.dump() + "\r\n";
    if (f == 1) text += "\n";  // a blank line
  }
  const fs::path path = File("clip.mp4.openpifpaf.json", text);
  KeypointFormat format = KeypointFormat::kAuto;
  PersonChoiceSummary people;
  const KeypointSequence read = ReadKeypoints(path, WithSize(), &format, &people);
  EXPECT_EQ(format, KeypointFormat::kOpenPifPaf);
  ASSERT_EQ(read.frames.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(read.frames[f].index, f);
    ExpectCocoPerson(read.frames[f].joints, 5 * f, 0.9);
  }
  EXPECT_EQ(people.frames_with_several, 3);
  EXPECT_EQ(people.by_track_id, 2) << "the tracking decoder's id_ (3) decides after frame 0";
  KeypointReadOptions largest = WithSize();
  largest.people.rule = PersonRule::kLargest;
  EXPECT_NEAR(ReadKeypoints(path, largest).frames[1].joints[kPelvis]->px.x(), 525, 1e-9)
      << "the bystander is the largest on frame 1";
  // The library's reader of a file's text gives the same.
  const KeypointSequence from_text = OpenPifPafKeypointsFromText(text, path, WithSize());
  ASSERT_EQ(from_text.frames.size(), 3u);
  ExpectCocoPerson(from_text.frames[2].joints, 10, 0.9);
  // A UTF-8 byte order mark and leading blank lines; one frame's object
  // written over several lines.
  const KeypointSequence bom = ReadKeypoints(File("bom.json", "\xEF\xBB\xBF\r\n" + text), WithSize());
  ASSERT_EQ(bom.frames.size(), 3u);
  ExpectCocoPerson(bom.frames[1].joints, 5, 0.9);
  const json one = {{"frame", 4}, {"predictions", {OpenPifPafAnnotation(1, 0.9)}}};
  const KeypointSequence pretty = ReadKeypoints(File("pretty.openpifpaf.json", one.dump(2)), WithSize());
  ASSERT_EQ(pretty.frames.size(), 1u);
  EXPECT_EQ(pretty.frames[0].index, 3);
  ExpectCocoPerson(pretty.frames[0].joints, 1, 0.9);
  // Any name with --format openpifpaf; a first line of more than 4 MiB is
  // not told by its content, but read when named.
  const std::string pad(5 << 20, 'x');
  const std::string long_first =
      json{{"frame", 1}, {"predictions", json::array()}, {"pad", pad}}.dump() + "\n" + text;
  const fs::path long_path = File("long.json", long_first);
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(long_path, WithSize()); }),
              HasSubstr("long.json: malformed JSON"));
  KeypointReadOptions pifpaf = WithSize();
  pifpaf.format = KeypointFormat::kOpenPifPaf;
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(long_path, pifpaf); }),
              HasSubstr("line 2: frame: frame 1 repeats line 1"));
  EXPECT_EQ(ReadKeypoints(File("any_name.txt.json", text), pifpaf).frames.size(), 3u);
  // Nesting beyond the limit, in a line or in a frame over several lines, is
  // an input error (no stack overflow, no document built).
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  for (const std::string& bad : {R"({"frame": 1, "predictions": [], "x": )" + deep + "}",
                                 "{\n\"frame\": 1, \"predictions\": [], \"x\": " + deep + "}"})
    EXPECT_THAT(ErrorOf([&] { ReadKeypoints(File("deep.json", bad), WithSize()); }),
                HasSubstr("nested at most 1000 levels deep"));
  // Errors name the file, the line and the place in it.
  const auto error = [&](const std::string& lines) {
    const fs::path bad = File("bad.openpifpaf.json", lines);
    return ErrorOf([&] { ReadKeypoints(bad, WithSize()); });
  };
  const std::string ok = R"({"frame": 1, "predictions": []})" "\n";
  EXPECT_THAT(error(R"({"frame": 0, "predictions": []})"),
              AllOf(HasSubstr("bad.openpifpaf.json: line 1: frame: frame 0"),
                    HasSubstr("from 1 to 2147483648")));
  EXPECT_THAT(error(ok + R"({"frame": 2.5, "predictions": []})"),
              HasSubstr("line 2: frame: expected a frame number (an integer), got 2.5"));
  EXPECT_THAT(error(ok + R"({"predictions": []})"), HasSubstr("line 2: frame: missing"));
  EXPECT_THAT(error(ok + R"({"frame": 2})"), HasSubstr("line 2: predictions: missing"));
  EXPECT_THAT(error(ok + "\n" + ok), HasSubstr("line 3: frame: frame 1 repeats line 1"));
  EXPECT_THAT(error(R"({"frame": 5, "predictions": []})" "\n" + ok),
              AllOf(HasSubstr("line 2: frame: frame 1 comes after frame 5 (line 1)"),
                    HasSubstr("expected increasing frame numbers")));
  EXPECT_THAT(error(ok + R"({"frame": 2, "predictions": [{"keypoints": [1, 2, 3]}]})"),
              AllOf(HasSubstr("line 2: predictions[0].keypoints"), HasSubstr("got 3 values")));
  EXPECT_THAT(error(ok + R"({"frame": 2, "predi)"),
              AllOf(HasSubstr("bad.openpifpaf.json: line 2: malformed JSON"),
                    HasSubstr("one {\"frame\", \"predictions\"} object per line")));
  EXPECT_THAT(error("\n\n" + ok + "{\"frame\": 0, \"predictions\": []}"),
              HasSubstr("bad.openpifpaf.json: line 4: frame: frame 0"));
  EXPECT_THAT(error(ok + "[1]"), HasSubstr("line 2: expected a frame {\"frame\", \"predictions\"}"));
  json outside = OpenPifPafAnnotation(0, 0.9);
  outside["keypoints"][9 * 3] = 700;  // left wrist
  EXPECT_THAT(error(json{{"frame", 4}, {"predictions", {outside}}}.dump()),
              AllOf(HasSubstr("bad.openpifpaf.json"), HasSubstr("700")));
  // The point named is one the failing joint was made from: the pelvis from
  // the hips, not the nose (outside too, but unused: the head is the ears').
  json hips = OpenPifPafAnnotation(0, 0.9);
  hips["keypoints"][11 * 3] = 700;  // left hip
  hips["keypoints"][12 * 3] = 690;  // right hip
  hips["keypoints"][0] = -50;       // nose
  EXPECT_THAT(error(json{{"frame", 4}, {"predictions", {hips}}}.dump()),
              AllOf(HasSubstr("right_hip (used for joint pelvis): point (690, 240)"),
                    Not(HasSubstr("nose"))));
}

TEST_F(KeypointsIoTest, CocoDatasetSizeFromOptionsWhenImagesLackIt) {
  json dataset = {{"annotations", {CocoAnnotation(2, Coco17Keypoints(0)),
                                   CocoAnnotation(1, Coco17Keypoints(1))}}};
  const fs::path path = File("ann.json", dataset.dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("ann.json"), HasSubstr("--image-size WxH")));
  const KeypointSequence read = ReadKeypoints(path, WithSize(800, 600));
  EXPECT_EQ(read.width, 800);
  ASSERT_EQ(read.frames.size(), 2u);
  EXPECT_EQ(read.frames[0].index, 1);
  ExpectCocoPerson(read.frames[0].joints, 1, 1.0);
}

TEST_F(KeypointsIoTest, CocoDatasetErrors) {
  const auto error = [&](const json& dataset) {
    const fs::path path = File("coco.json", dataset.dump());
    return ErrorOf([&] { ReadKeypoints(path); });
  };
  EXPECT_THAT(error({{"images", {CocoImage(1), CocoImage(2, 1280, 720)}}, {"annotations", json::array()}}),
              AllOf(HasSubstr("coco.json: images[1]"), HasSubstr("1280x720 differs from images[0]"),
                    HasSubstr("640x480")));
  EXPECT_THAT(error({{"images", {CocoImage(1)}},
                     {"annotations", {CocoAnnotation(1, std::vector<double>(48, 1.0))}}}),
              AllOf(HasSubstr("coco.json: annotations[0].keypoints"), HasSubstr("51 numbers"),
                    HasSubstr("got 48 values")));
  EXPECT_THAT(error({{"images", {CocoImage(1)}},
                     {"annotations", {CocoAnnotation(1, Coco17Keypoints(0)),
                                      CocoAnnotation(9, Coco17Keypoints(0))}}}),
              AllOf(HasSubstr("coco.json: annotations[1].image_id"),
                    HasSubstr("image 9 is not in the images list")));
  std::vector<double> bad_v = Coco17Keypoints(0);
  bad_v[2] = 3;
  EXPECT_THAT(error({{"images", {CocoImage(1)}}, {"annotations", {CocoAnnotation(1, bad_v)}}}),
              AllOf(HasSubstr("coco.json: annotations[0].keypoints[2]"), HasSubstr("visibility")));
  EXPECT_THAT(error({{"images", {CocoImage(-2)}}, {"annotations", json::array()}}),
              AllOf(HasSubstr("coco.json: images[0].id"), HasSubstr("non-negative")));
  EXPECT_THAT(error({{"images", {CocoImage(4), CocoImage(4)}}, {"annotations", json::array()}}),
              AllOf(HasSubstr("coco.json: images[1].id"), HasSubstr("repeats images[0].id")));
  EXPECT_THAT(error({{"images", {CocoImage(4, 0, 480)}}, {"annotations", json::array()}}),
              AllOf(HasSubstr("coco.json: images[0].width/height"),
                    HasSubstr("two positive integers")));
  EXPECT_THAT(error({{"images", {CocoImage(4)}}}),
              AllOf(HasSubstr("coco.json: annotations"), HasSubstr("missing")));
  EXPECT_THAT(error({{"images", {CocoImage(4)}}, {"annotations", {{{"keypoints", Coco17Keypoints(0)}}}}}),
              AllOf(HasSubstr("coco.json: annotations[0].image_id"), HasSubstr("missing")));
  EXPECT_THAT(error({{"images", {CocoImage(1, 320, 240)}},
                     {"annotations", {CocoAnnotation(1, Coco17Keypoints(0))}}}),
              AllOf(HasSubstr("coco.json: annotations[0]"), HasSubstr("frame index 1"),
                    HasSubstr("outside the 320x240 image")));
}

TEST_F(KeypointsIoTest, CocoResultsFormKeepsHighestScore) {
  std::vector<double> low = Coco17Keypoints(0, 0.8);
  low[3 * 9 + 2] = 0.01;  // left wrist below min_confidence
  json results = json::array({
      {{"image_id", 12}, {"category_id", 1}, {"keypoints", Coco17Keypoints(100, 0.3)}, {"score", 0.5}},
      {{"image_id", 12}, {"category_id", 1}, {"keypoints", low}, {"score", 0.9}},
      {{"image_id", 11}, {"category_id", 1}, {"keypoints", Coco17Keypoints(20, 0.7)}, {"score", 0.2}},
  });
  const fs::path path = File("results.json", results.dump());
  EXPECT_THAT(ErrorOf([&] { ReadKeypoints(path); }),
              AllOf(HasSubstr("results.json"), HasSubstr("--image-size WxH")));
  const KeypointSequence read = ReadKeypoints(path, WithSize());
  ASSERT_EQ(read.frames.size(), 2u);
  EXPECT_EQ(read.frames[0].index, 11);
  ExpectCocoPerson(read.frames[0].joints, 20, 0.7);
  EXPECT_EQ(read.frames[1].index, 12);
  const Keypoints2D& j = read.frames[1].joints;
  EXPECT_FALSE(j[kLeftWrist].has_value());
  ExpectPoint(j[kPelvis], 320, 240, 0.8, "pelvis of the 0.9-score result");
  ExpectPoint(j[kLeftElbow], 360, 180, 0.8, "left_elbow");
}

TEST_F(KeypointsIoTest, CocoResultsErrors) {
  const auto error = [&](const json& results) {
    const fs::path path = File("res.json", results.dump());
    return ErrorOf([&] { ReadKeypoints(path, WithSize()); });
  };
  EXPECT_THAT(error(json::array({{{"image_id", 1}, {"keypoints", Coco17Keypoints(0)}}})),
              AllOf(HasSubstr("res.json: [0].score"), HasSubstr("missing")));
  EXPECT_THAT(error(json::array({{{"image_id", 1}, {"keypoints", Coco17Keypoints(0)}, {"score", 1}},
                                 {{"image_id", 2}, {"keypoints", {1, 2, 3}}, {"score", 1}}})),
              AllOf(HasSubstr("res.json: [1].keypoints"), HasSubstr("51 numbers")));
  EXPECT_THAT(error(json::array({{{"image_id", true}, {"keypoints", Coco17Keypoints(0)}, {"score", 1}}})),
              AllOf(HasSubstr("res.json: [0].image_id"), HasSubstr("image id")));
  EXPECT_THAT(error(json::array({7})), HasSubstr("res.json: [0]: expected a result object"));
  std::vector<double> text_value = Coco17Keypoints(0);
  json bad = {{"image_id", 1}, {"keypoints", text_value}, {"score", 1}};
  bad["keypoints"][10] = nullptr;
  EXPECT_THAT(error(json::array({bad})),
              AllOf(HasSubstr("res.json: [0].keypoints[10]"), HasSubstr("finite number")));
  EXPECT_THAT(error(json::array({{{"image_id", -1}, {"keypoints", Coco17Keypoints(0)}, {"score", 1}}})),
              AllOf(HasSubstr("res.json: [0].image_id"), HasSubstr("non-negative")));
}

TEST(JsonParseTest, MessagesNameSourceBytePathAndLine) {
  EXPECT_EQ(ParseJsonText(R"({"a": [1, 2.5]})", "x.json")["a"][1], 2.5);
  EXPECT_THAT(ErrorOf([] { ParseJsonText("{\"a\": {\"b\": [1,\n 2, tru]}}", "x.json"); }),
              AllOf(HasSubstr("x.json: malformed JSON at byte"), HasSubstr("line 2"),
                    HasSubstr("near a.b[2]")));
  EXPECT_THAT(ErrorOf([] { ParseJsonText("", "empty.json"); }),
              AllOf(HasSubstr("empty.json: malformed JSON at byte"), HasSubstr("the top level")));
  EXPECT_THAT(ErrorOf([] { ParseJsonText("[1, 2] 3", "trail.json"); }),
              HasSubstr("trail.json: malformed JSON"));
  EXPECT_THAT(ErrorOf([] { ParseJsonText(R"({"k": [0, -2e400]})", "big.json"); }),
              AllOf(HasSubstr("big.json: k[1]"), HasSubstr("finite")));
}

// nlohmann reads a NUL byte as the end of the input: a binary file is named
// as not JSON text, with its first offending byte, wherever the NUL is.
TEST(JsonParseTest, BinaryIsNotJsonText) {
  auto error = [](const std::string& text) {
    return ErrorOf([&] { ParseJsonText(text, "b.json"); });
  };
  EXPECT_THAT(error(std::string("\0{}", 3)),
              HasSubstr("b.json: not a JSON text file (byte 1 is 0x00; line 1, column 1, near "
                        "the top level); expected UTF-8 JSON text"));
  EXPECT_THAT(error(std::string("{\"a\":\n [1, \0]}", 14)),
              HasSubstr("b.json: not a JSON text file (byte 12 is 0x00; line 2, column 6, near a"));
  EXPECT_THAT(error(std::string("{\"a\": \"x\0\"}", 11)), HasSubstr("(byte 9 is 0x00"));
  EXPECT_THAT(error(std::string("[1]\0garbage", 11)),
              HasSubstr("(byte 4 is 0x00; line 1, column 4, near the end of the document)"));
  EXPECT_THAT(error(std::string("[1]\0", 4)), HasSubstr("(byte 4 is 0x00"));
  EXPECT_THAT(error("\x89PNG\r\n"), HasSubstr("(byte 1 is 0x89"));
  EXPECT_THAT(error("[\x7f]"), HasSubstr("(byte 2 is 0x7f"));
  EXPECT_THAT(error("[\xe9]"), HasSubstr("(byte 2 is 0xe9"));  // Latin-1, not UTF-8
  EXPECT_THAT(error("[\xc3]"), HasSubstr("(byte 2 is 0xc3"));  // a UTF-8 character cut short
  // Text with a syntax error stays a syntax error: a UTF-8 character, a tab.
  EXPECT_THAT(error("[\xc3\xa9]"), HasSubstr("b.json: malformed JSON at byte 2"));
  EXPECT_THAT(error("[\xf0\x9f\x98\x80]"), HasSubstr("b.json: malformed JSON at byte 2"));
  EXPECT_THAT(error("{\"a\": \"\t\"}"), HasSubstr("b.json: malformed JSON at byte"));
  EXPECT_EQ(ParseJsonText("\xef\xbb\xbf[\"\xc3\xa9\"]", "bom.json")[0], "\xc3\xa9");
}

}  // namespace
}  // namespace monocap
