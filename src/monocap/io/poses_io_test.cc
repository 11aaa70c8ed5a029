#include "monocap/io/poses_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "monocap/io/atomic_file.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;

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

std::vector<std::string> Split(const std::string& line, char separator) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, separator)) cells.push_back(cell);
  if (!line.empty() && line.back() == separator) cells.push_back("");
  return cells;
}

Skeleton MetricSkeleton() { return Skeleton().WithHeightMetres(1.72); }

Camera TestCamera() { return Camera::FromFocalPx(640, 480, 850.0); }

// A synthetic lifted sequence: random poses 3.5 m away, each joint's fields
// filled as the lifter would; frame 2 has its left arm unplaced.
LiftResult SyntheticResult() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Skeleton skeleton = MetricSkeleton();
  const Camera camera = TestCamera();
  LiftResult result;
  for (int f = 0; f < 4; ++f) {
    LiftedFrame frame;
    frame.index = 10 + 3 * f;
    const SegmentAngles angles = testing::RandomAngles(rng, 60.0);
    const JointPositions positions =
        ForwardKinematics(Eigen::Vector3d(0.1 * f, 0.05, 3.5 + 0.1 * f), angles, skeleton);
    frame.root_scale = camera.ScaleAtDepth(positions[kPelvis].z());
    for (int j = 0; j < kNumJoints; ++j) {
      JointEstimate& e = frame.joints[j];
      e.valid = true;
      e.camera = positions[j];
      e.image = camera.Project(positions[j]);
      e.scale = camera.ScaleAtDepth(positions[j].z());
      e.confidence = 0.5 + 0.5 * u(rng);
      if (j == kPelvis) {
        e.rule = "root";
        continue;
      }
      e.dz = positions[j].z() - positions[ParentJoint(j)].z();
      e.sign = e.dz < 0 ? -1 : 1;
      e.rule = j % 3 == 0 ? "continuity" : "paper";
      e.margin = 0.01 + u(rng) / 3.0;
      e.clamped = (j + f) % 7 == 0;
    }
    frame.angles = InverseKinematics(frame.Positions());
    if (f == 2) {
      for (int j : {kLeftShoulder, kLeftElbow, kLeftWrist}) {
        frame.joints[j] = JointEstimate{};
        frame.angles[SegmentEndingAt(j)] = EulerZYX{};
      }
    }
    result.frames.push_back(frame);
  }
  result.summary.frames = 4;
  result.summary.missing_joints = 3;
  result.summary.clamped_joints = 2;
  result.summary.root_scale_first = result.frames[0].root_scale;
  return result;
}

PosesMetadata TestMetadata() {
  PosesMetadata metadata;
  metadata.source = "walk.json";
  metadata.camera = TestCamera();
  metadata.skeleton = MetricSkeleton();
  metadata.projection_model = "perspective";
  metadata.sign_policy = "continuity";
  metadata.root_scale_mode = "first-frame-reference";
  metadata.fps = 25.0;
  metadata.complete = false;
  metadata.extra = {{"run_id", "abc"}, {"camera", {{"k_uncertainty", 0.0001}}}};
  return metadata;
}

void ExpectSameFrames(const std::vector<LiftedFrame>& a, const std::vector<LiftedFrame>& b,
                      double tolerance) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t f = 0; f < a.size(); ++f) {
    EXPECT_EQ(a[f].index, b[f].index);
    EXPECT_NEAR(a[f].root_scale, b[f].root_scale, tolerance);
    for (int j = 0; j < kNumJoints; ++j) {
      const JointEstimate& x = a[f].joints[j];
      const JointEstimate& y = b[f].joints[j];
      SCOPED_TRACE(::testing::Message() << "frame " << f << " joint " << JointName(j));
      ASSERT_EQ(x.valid, y.valid);
      EXPECT_EQ(x.rule, y.rule);
      if (!x.valid) continue;
      EXPECT_LT((x.image - y.image).norm(), tolerance);
      EXPECT_LT((x.camera - y.camera).norm(), tolerance);
      EXPECT_NEAR(x.scale, y.scale, tolerance);
      EXPECT_NEAR(x.dz, y.dz, tolerance);
      EXPECT_EQ(x.sign, y.sign);
      EXPECT_NEAR(x.margin, y.margin, tolerance);
      EXPECT_EQ(x.clamped, y.clamped);
      EXPECT_NEAR(x.confidence, y.confidence, tolerance);
    }
    for (int s = 0; s < kNumSegments; ++s) {
      SCOPED_TRACE(::testing::Message() << "frame " << f << " segment " << SegmentName(s));
      EXPECT_NEAR(a[f].angles[s].alpha, b[f].angles[s].alpha, tolerance);
      EXPECT_NEAR(a[f].angles[s].beta, b[f].angles[s].beta, tolerance);
      EXPECT_NEAR(a[f].angles[s].gamma, b[f].angles[s].gamma, tolerance);
    }
  }
}

class PosesIoTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("monocap-poses-io"); }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path WriteJson(const json& contents, const std::string& name = "poses.json") {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << contents.dump();
    return path;
  }
  // The error of reading `contents` as poses.json.
  std::string ReadError(const json& contents) {
    const fs::path path = WriteJson(contents);
    return ErrorOf([&] { ReadPosesJson(path); });
  }
  // A valid poses.json document to break.
  json Valid() { return PosesToJson(SyntheticResult(), TestMetadata()); }

  fs::path dir_;
};

TEST_F(PosesIoTest, JsonRoundTrip) {
  const LiftResult result = SyntheticResult();
  const fs::path path = dir_ / "poses.json";
  WritePosesJson(path, result, TestMetadata());
  const PosesFile read = ReadPosesJson(path);
  EXPECT_TRUE(read.metric);
  ExpectSameFrames(result.frames, read.frames, 1e-9);
  // The angles are exact up to the degree conversion; everything else exactly.
  EXPECT_EQ(read.frames[1].joints[kRightKnee].camera, result.frames[1].joints[kRightKnee].camera);
  EXPECT_FALSE(read.frames[2].joints[kLeftElbow].valid);
  EXPECT_TRUE(read.frames[2].joints[kRightElbow].valid);
}

// poses.json as the writer made it before it streamed (the whole document
// built by PosesToJson, then formatted): metadata indented, one frame per
// line. The streamed file must be these bytes.
std::string FormattedAsBefore(const json& root) {
  const std::string meta = root["metadata"].dump(2, ' ', false, json::error_handler_t::replace);
  std::string indented;
  for (char c : meta) {
    indented += c;
    if (c == '\n') indented += "  ";
  }
  std::string text = "{\n  \"metadata\": " + indented + ",\n  \"frames\": [";
  const json& frames = root["frames"];
  for (size_t i = 0; i < frames.size(); ++i) {
    text += i == 0 ? "\n    " : ",\n    ";
    text += frames[i].dump(-1, ' ', false, json::error_handler_t::replace);
  }
  text += frames.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return text;
}

TEST_F(PosesIoTest, StreamedJsonIsTheWholeDocumentsBytes) {
  LiftResult result = SyntheticResult();
  // Non-finite values (written as null), invalid UTF-8 (replaced), nested
  // and empty containers in extra.
  result.frames[1].joints[kRightKnee].margin = std::numeric_limits<double>::infinity();
  result.frames[3].root_scale = std::nan("");
  result.frames[0].joints[kHead].rule = "bad \xff byte";
  PosesMetadata metadata = TestMetadata();
  metadata.source = "caf\xc3\xa9 \xfe.json";
  metadata.extra["tracking"] = {{"poor", {{true, false}, {false, false}}},
                                {"match_distance", {{0.25, 1e-7}, {3.0, -2.5}}},
                                {"empty_array", json::array()},
                                {"empty_object", json::object()},
                                {"frame_index", {0, 1}}};
  for (const LiftResult& r : {result, LiftResult{}, [&] {
                                LiftResult one;
                                one.frames = {result.frames[2]};
                                return one;
                              }()}) {
    SCOPED_TRACE(::testing::Message() << r.frames.size() << " frames");
    const fs::path path = dir_ / "poses.json";
    WritePosesJson(path, r, metadata);
    const std::string written = ReadTextFile(path);
    const json document = PosesToJson(r, metadata);
    EXPECT_EQ(written, FormattedAsBefore(document));
    EXPECT_EQ(json::parse(written), json::parse(document.dump(-1, ' ', false,
                                                              json::error_handler_t::replace)));
  }
}

TEST_F(PosesIoTest, StreamedCsvIsTheWholeTextsBytes) {
  for (const LiftResult& r : {SyntheticResult(), LiftResult{}}) {
    const fs::path path = dir_ / "poses.csv";
    WritePosesCsv(path, r);
    EXPECT_EQ(ReadTextFile(path), PosesToCsv(r));
  }
}

TEST_F(PosesIoTest, JsonShape) {
  const LiftResult result = SyntheticResult();
  const json j = PosesToJson(result, TestMetadata());
  ASSERT_EQ(j["frames"].size(), 4u);
  const json& frame = j["frames"][2];
  EXPECT_EQ(frame["index"], 16);
  EXPECT_EQ(frame["joints"].size(), 16u);
  EXPECT_EQ(frame["segments"].size(), 15u);
  const json& knee = frame["joints"]["right_knee"];
  for (const char* key : {"image", "camera", "scale", "dz", "sign", "rule", "margin", "clamped", "valid"})
    EXPECT_TRUE(knee.contains(key)) << key;
  EXPECT_EQ(knee["valid"], true);
  EXPECT_EQ(knee["camera"].size(), 3u);
  EXPECT_EQ(knee["camera"][2], result.frames[2].joints[kRightKnee].camera.z());
  const json& elbow = frame["joints"]["left_elbow"];
  EXPECT_EQ(elbow["valid"], false);
  EXPECT_TRUE(elbow["image"].is_null());
  EXPECT_TRUE(elbow["camera"].is_null());
  EXPECT_TRUE(frame["segments"]["left_upper_arm"]["euler_zyx_deg"].is_null());
  const EulerZYX& thigh = result.frames[2].angles[kRightThigh];
  const json& deg = frame["segments"]["right_thigh"]["euler_zyx_deg"];
  ASSERT_EQ(deg.size(), 3u);
  EXPECT_NEAR(deg[0].get<double>(), thigh.alpha * 180 / std::numbers::pi, 1e-12);
  EXPECT_NEAR(deg[1].get<double>(), thigh.beta * 180 / std::numbers::pi, 1e-12);
  EXPECT_NEAR(deg[2].get<double>(), thigh.gamma * 180 / std::numbers::pi, 1e-12);
  EXPECT_NE(deg[2].get<double>(), 0.0);
}

TEST_F(PosesIoTest, JsonMetadata) {
  const fs::path path = dir_ / "poses.json";
  WritePosesJson(path, SyntheticResult(), TestMetadata());
  const json meta = ReadPosesJson(path).metadata_json;
  EXPECT_EQ(meta["units"], "m");
  EXPECT_EQ(meta["source"], "walk.json");
  EXPECT_EQ(meta["fps"], 25.0);
  EXPECT_EQ(meta["complete"], false);
  EXPECT_EQ(meta["projection_model"], "perspective");
  EXPECT_EQ(meta["sign_policy"], "continuity");
  EXPECT_EQ(meta["root_scale_mode"], "first-frame-reference");
  EXPECT_EQ(meta["camera"]["image_size"], json::array({640, 480}));
  EXPECT_EQ(meta["camera"]["principal_point"], json::array({320.0, 240.0}));
  EXPECT_NEAR(meta["camera"]["focal_px"].get<double>(), 850.0, 1e-9);
  EXPECT_NEAR(meta["camera"]["k"].get<double>(), 1.0 / 850.0, 1e-15);
  EXPECT_EQ(meta["camera"]["k_uncertainty"], 0.0001);  // merged from extra
  EXPECT_EQ(meta["run_id"], "abc");
  EXPECT_EQ(meta["skeleton"]["lengths"]["right_thigh"], MetricSkeleton().Length(kRightThigh));
  EXPECT_EQ(meta["skeleton"]["lengths"].size(), 15u);
  EXPECT_EQ(meta["summary"]["missing_joints"], 3);
}

TEST_F(PosesIoTest, RelativeUnitsAreNotMetric) {
  PosesMetadata metadata = TestMetadata();
  metadata.skeleton = Skeleton();
  const fs::path path = dir_ / "poses.json";
  WritePosesJson(path, SyntheticResult(), metadata);
  const PosesFile read = ReadPosesJson(path);
  EXPECT_FALSE(read.metric);
  EXPECT_EQ(read.metadata_json["units"], "relative");
}

TEST_F(PosesIoTest, ReadSortsFrames) {
  json j = Valid();
  std::swap(j["frames"][0], j["frames"][3]);
  const PosesFile read = ReadPosesJson(WriteJson(j));
  ASSERT_EQ(read.frames.size(), 4u);
  for (size_t i = 1; i < read.frames.size(); ++i)
    EXPECT_LT(read.frames[i - 1].index, read.frames[i].index);
  ExpectSameFrames(SyntheticResult().frames, read.frames, 1e-9);
}

TEST_F(PosesIoTest, CsvHeaderAndRoundTrip) {
  const LiftResult result = SyntheticResult();
  const fs::path path = dir_ / "poses.csv";
  WritePosesCsv(path, result);
  const std::string text = ReadTextFile(path);
  EXPECT_EQ(text, PosesToCsv(result));
  ASSERT_FALSE(text.empty());
  ASSERT_EQ(text.back(), '\n');
  const std::vector<std::string> lines = Split(text.substr(0, text.size() - 1), '\n');
  ASSERT_EQ(lines.size(), 5u);
  const std::vector<std::string> header = Split(lines[0], ',');
  ASSERT_EQ(header.size(), 1u + 16 * 9 + 15 * 3);
  EXPECT_EQ(header[0], "index");
  EXPECT_EQ(header[1], "pelvis.image_x");
  EXPECT_EQ(header[9], "pelvis.clamped");
  EXPECT_EQ(header[1 + 9 * kLeftKnee + 4], "left_knee.Z");
  EXPECT_EQ(header[1 + 16 * 9], "lower_torso.alpha_deg");
  EXPECT_EQ(header.back(), "neck.gamma_deg");
  for (size_t f = 0; f < result.frames.size(); ++f) {
    const LiftedFrame& frame = result.frames[f];
    const std::vector<std::string> row = Split(lines[f + 1], ',');
    ASSERT_EQ(row.size(), header.size()) << "row " << f;
    EXPECT_EQ(std::stoi(row[0]), frame.index);
    for (int j = 0; j < kNumJoints; ++j) {
      const JointEstimate& e = frame.joints[j];
      const size_t c = 1 + 9 * j;
      if (!e.valid) {
        for (int k = 0; k < 9; ++k) EXPECT_EQ(row[c + k], "") << JointName(j);
        continue;
      }
      // Values round-trip exactly.
      EXPECT_EQ(std::stod(row[c + 0]), e.image.x());
      EXPECT_EQ(std::stod(row[c + 1]), e.image.y());
      EXPECT_EQ(std::stod(row[c + 2]), e.camera.x());
      EXPECT_EQ(std::stod(row[c + 3]), e.camera.y());
      EXPECT_EQ(std::stod(row[c + 4]), e.camera.z());
      EXPECT_EQ(std::stod(row[c + 5]), e.scale);
      EXPECT_EQ(std::stod(row[c + 6]), e.dz);
      EXPECT_EQ(std::stoi(row[c + 7]), e.sign);
      EXPECT_EQ(row[c + 8], e.clamped ? "1" : "0");
    }
    for (int s = 0; s < kNumSegments; ++s) {
      const size_t c = 1 + 16 * 9 + 3 * s;
      if (!frame.joints[ChildJoint(s)].valid) {
        EXPECT_EQ(row[c], "");
        continue;
      }
      EXPECT_NEAR(std::stod(row[c + 0]), frame.angles[s].alpha * 180 / std::numbers::pi, 1e-12);
      EXPECT_NEAR(std::stod(row[c + 1]), frame.angles[s].beta * 180 / std::numbers::pi, 1e-12);
      EXPECT_NEAR(std::stod(row[c + 2]), frame.angles[s].gamma * 180 / std::numbers::pi, 1e-12);
    }
  }
}

TEST_F(PosesIoTest, ErrorMalformedJson) {
  const fs::path path = dir_ / "poses.json";
  std::ofstream(path) << R"({"frames": [{"index": 0, "joints": {"pelvis": {"valid": tru}}}]})";
  EXPECT_THAT(ErrorOf([&] { ReadPosesJson(path); }),
              AllOf(HasSubstr("poses.json: malformed JSON at byte"),
                    HasSubstr("near frames[0].joints.pelvis.valid")));
  EXPECT_THAT(ErrorOf([&] { ReadPosesJson(dir_ / "none.json"); }),
              AllOf(HasSubstr("none.json"), HasSubstr("no such file")));
}

TEST_F(PosesIoTest, ErrorStructure) {
  EXPECT_THAT(ReadError(json::array()), HasSubstr("poses.json: expected a poses object"));
  EXPECT_THAT(ReadError({{"metadata", json::object()}}),
              AllOf(HasSubstr("poses.json: frames"), HasSubstr("missing")));
  EXPECT_THAT(ReadError({{"frames", 1}}), HasSubstr("poses.json: frames: expected an array"));
  EXPECT_THAT(ReadError({{"frames", json::array()}, {"metadata", 3}}),
              HasSubstr("poses.json: metadata: expected an object"));
  EXPECT_THAT(ReadError({{"frames", json::array()}, {"metadata", {{"units", "cm"}}}}),
              HasSubstr("poses.json: metadata.units: expected \"m\" or \"relative\""));
  EXPECT_THAT(ReadError({{"frames", {1}}}), HasSubstr("poses.json: frames[0]: expected a frame object"));
  EXPECT_THAT(ReadError({{"frames", {{{"joints", json::object()}}}}}),
              AllOf(HasSubstr("poses.json: frames[0].index"), HasSubstr("missing")));
  EXPECT_THAT(ReadError({{"frames", {{{"index", 0}}}}}),
              AllOf(HasSubstr("poses.json: frames[0].joints"), HasSubstr("missing")));
}

TEST_F(PosesIoTest, ReadsTheFrameRate) {
  EXPECT_EQ(ReadPosesJson(WriteJson(Valid())).fps, 25.0);
  json j = Valid();
  j["metadata"].erase("fps");
  EXPECT_FALSE(ReadPosesJson(WriteJson(j)).fps.has_value());
  j["metadata"]["fps"] = "fast";
  EXPECT_THAT(ReadError(j), HasSubstr("poses.json: metadata.fps"));
  for (double bad : {0.0, -30.0, 1e300}) {
    j["metadata"]["fps"] = bad;
    EXPECT_THAT(ReadError(j), HasSubstr("poses.json: metadata.fps: expected a frame rate above 0"))
        << bad;
  }
}

TEST_F(PosesIoTest, ErrorAnotherFormatOrVersion) {
  // A keypoints.json-like document, or a poses.json of a later version.
  json j = Valid();
  j["metadata"]["format"] = "monocap-keypoints";
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: metadata.format"),
                                  HasSubstr("expected \"monocap-poses\""),
                                  HasSubstr("monocap-keypoints")));
  j = Valid();
  j["metadata"]["format_version"] = 2;
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: metadata.format_version"),
                                  HasSubstr("expected 1"), HasSubstr("got 2")));
  j["metadata"]["format_version"] = "1";
  EXPECT_THAT(ReadError(j), HasSubstr("metadata.format_version"));
  j["metadata"]["format_version"] = 1.0;  // JSON's 1.0 is 1
  EXPECT_NO_THROW(ReadPosesJson(WriteJson(j)));
  j["metadata"].erase("format_version");
  j["metadata"].erase("format");
  EXPECT_NO_THROW(ReadPosesJson(WriteJson(j))) << "both are optional";
  // A keypoints.json (or init.json) given as poses.
  EXPECT_THAT(ReadError({{"image_size", {640, 480}}, {"frames", json::array()}}),
              AllOf(HasSubstr("poses.json: a keypoints or initialisation file"),
                    HasSubstr("monocap lift turns keypoints into one")));
  // ... also when someone has added a metadata object to it,
  EXPECT_THAT(ReadError({{"metadata", {{"fps", 30}}},
                         {"image_size", {640, 480}},
                         {"frames", json::array()}}),
              HasSubstr("poses.json: a keypoints or initialisation file"));
  // ... or when its joints are 2D keypoints without image_size at the top.
  j = Valid();
  j["frames"][1]["joints"]["left_knee"] = {320.5, 200.25, 0.9};
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: frames[1].joints.left_knee"),
                                  HasSubstr("a 2D keypoint [x, y(, confidence)]"),
                                  HasSubstr("this is a keypoints file")));
  // A poses file that declares itself as such may carry image_size.
  j = Valid();
  j["image_size"] = {640, 480};
  EXPECT_NO_THROW(ReadPosesJson(WriteJson(j)));
}

TEST_F(PosesIoTest, ErrorFrameIndex) {
  json j = Valid();
  j["frames"][1]["index"] = -1;
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: frames[1].index"),
                                  HasSubstr("non-negative integer"), HasSubstr("got -1")));
  j = Valid();
  j["frames"][3]["index"] = j["frames"][1]["index"];
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: frames[3].index"),
                                  HasSubstr("repeats frames[1].index")));
}

TEST_F(PosesIoTest, ErrorJointFields) {
  json j = Valid();
  j["frames"][2]["joints"]["left_knee"]["camera"] = nullptr;
  EXPECT_THAT(ReadError(j), HasSubstr("poses.json: frames[2].joints.left_knee.camera: expected "
                                      "[X, Y, Z] of finite numbers, got null"));
  j = Valid();
  j["frames"][0]["joints"]["head"]["image"] = {1, "x"};
  EXPECT_THAT(ReadError(j), HasSubstr("poses.json: frames[0].joints.head.image: expected [x, y]"));
  j = Valid();
  j["frames"][0]["joints"]["head"]["sign"] = 2;
  EXPECT_THAT(ReadError(j), HasSubstr("poses.json: frames[0].joints.head.sign: expected -1, 0 or 1"));
  j = Valid();
  j["frames"][0]["joints"]["head"].erase("valid");
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: frames[0].joints.head.valid"),
                                  HasSubstr("missing")));
  j = Valid();
  j["frames"][0]["joints"]["head"]["clamped"] = "no";
  EXPECT_THAT(ReadError(j), HasSubstr("poses.json: frames[0].joints.head.clamped: expected true or false"));
  j = Valid();
  j["frames"][0]["joints"]["head"].erase("dz");
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: frames[0].joints.head.dz"), HasSubstr("missing")));
  j = Valid();
  j["frames"][0]["joints"]["head"]["scale"] = std::numeric_limits<double>::infinity();  // -> null
  EXPECT_THAT(ReadError(j), HasSubstr("poses.json: frames[0].joints.head.scale: expected a finite number"));
  j = Valid();
  j["frames"][0]["joints"]["elbow"] = j["frames"][0]["joints"]["head"];
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: frames[0].joints.elbow"),
                                  HasSubstr("unknown joint name")));
}

TEST_F(PosesIoTest, ErrorNonFiniteNumberInFile) {
  const fs::path path = dir_ / "poses.json";
  std::string text = Valid().dump();
  const std::string key = "\"dz\":";
  const size_t at = text.find(key, text.find("\"right_elbow\""));
  ASSERT_NE(at, std::string::npos);
  const size_t value = at + key.size();
  text.replace(value, text.find_first_of(",}", value) - value, "1e999");
  std::ofstream(path) << text;
  EXPECT_THAT(ErrorOf([&] { ReadPosesJson(path); }),
              AllOf(HasSubstr("poses.json: frames[0].joints.right_elbow.dz"), HasSubstr("finite")));
}

TEST_F(PosesIoTest, ErrorSegments) {
  json j = Valid();
  j["frames"][1]["segments"]["tail"] = {{"euler_zyx_deg", {0, 0, 0}}};
  EXPECT_THAT(ReadError(j), AllOf(HasSubstr("poses.json: frames[1].segments.tail"),
                                  HasSubstr("unknown segment name")));
  j = Valid();
  j["frames"][1]["segments"]["neck"]["euler_zyx_deg"] = {1, 2};
  EXPECT_THAT(ReadError(j), HasSubstr("poses.json: frames[1].segments.neck.euler_zyx_deg: expected "
                                      "[alpha, beta, gamma] in degrees"));
}

}  // namespace
}  // namespace monocap
