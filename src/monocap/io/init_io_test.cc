#include "monocap/io/init_io.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

using json = nlohmann::json;

InitFile ExampleInit() {
  InitFile init;
  init.width = 640;
  init.height = 480;
  init.frame = 3;
  for (int j = 0; j < kNumJoints; ++j) init.joints[j] = Eigen::Vector2d(300 + 2.5 * j, 100 + 17.25 * j);
  init.widths[kUpperTorso] = 80.5;
  init.widths[kLeftLowerArm] = 21.0;
  return init;
}

json ExampleJson() { return InitToJson(ExampleInit()); }

// The InputError message of parsing `j`, or "" if it parsed.
std::string ErrorOf(const json& j) {
  try {
    InitFromJson(j, "INIT.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(InitIoTest, RoundTripsThroughAFile) {
  const auto dir = testing::MakeTempDir("monocap-init");
  const auto path = dir / "init.json";
  WriteInitFile(path, ExampleInit());
  const InitFile back = ReadInitFile(path);
  const InitFile want = ExampleInit();
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.height, 480);
  EXPECT_EQ(back.frame, 3);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(back.joints[j], want.joints[j]) << j;
  for (int s = 0; s < kNumSegments; ++s) EXPECT_EQ(back.widths[s], want.widths[s]) << s;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename(), "init.json");
  std::filesystem::remove_all(dir);
}

TEST(InitIoTest, WidthsAndFrameAreOptional) {
  json j = ExampleJson();
  j.erase("widths");
  j.erase("frame");
  j["metadata"] = {{"source", "hand marked"}};
  const InitFile init = InitFromJson(j, "INIT.json");
  EXPECT_EQ(init.frame, 0);
  for (int s = 0; s < kNumSegments; ++s) EXPECT_FALSE(init.widths[s].has_value());
  j["widths"] = {{"neck", nullptr}};
  EXPECT_FALSE(InitFromJson(j, "INIT.json").widths[kNeck].has_value());
}

TEST(InitIoTest, MissingJointIsNamed) {
  json j = ExampleJson();
  j["joints"].erase("left_knee");
  const std::string m = ErrorOf(j);
  EXPECT_NE(m.find("INIT.json: joints: missing left_knee"), std::string::npos) << m;
}

TEST(InitIoTest, UnknownNamesAreRejected) {
  json j = ExampleJson();
  j["joints"]["left_kneee"] = {1, 2};
  std::string m = ErrorOf(j);
  EXPECT_NE(m.find("joints.left_kneee: unknown joint name"), std::string::npos) << m;

  j = ExampleJson();
  j["widths"]["left_forearm_typo"] = 10;
  m = ErrorOf(j);
  EXPECT_NE(m.find("widths.left_forearm_typo: unknown segment name"), std::string::npos) << m;

  // Unknown fields (not names) are ignored, as in every monocap file.
  j = ExampleJson();
  j["comment"] = "marked by hand";
  EXPECT_EQ(ErrorOf(j), "");
}

TEST(InitIoTest, JointsMustBeFiniteAndInsideTheImage) {
  json j = ExampleJson();
  j["joints"]["head"] = {700.0, 10.0};
  std::string m = ErrorOf(j);
  EXPECT_NE(m.find("joints.head: (700, 10) is outside the 640x480 image"), std::string::npos) << m;

  j = ExampleJson();
  j["joints"]["pelvis"] = {nullptr, 10.0};
  m = ErrorOf(j);
  EXPECT_NE(m.find("joints.pelvis: expected [x, y] of finite numbers"), std::string::npos) << m;

  j = ExampleJson();
  j["joints"]["pelvis"] = {1.0, 2.0, 3.0};
  EXPECT_NE(ErrorOf(j).find("joints.pelvis"), std::string::npos);

  j = ExampleJson();
  j["joints"]["chest"] = {-0.5, 2.0};
  EXPECT_NE(ErrorOf(j).find("joints.chest"), std::string::npos);
}

TEST(InitIoTest, WidthsMustBePositive) {
  for (const json bad : {json(0.0), json(-3.0), json("wide"), json::array({1})}) {
    json j = ExampleJson();
    j["widths"]["right_thigh"] = bad;
    const std::string m = ErrorOf(j);
    EXPECT_NE(m.find("widths.right_thigh: expected a positive width"), std::string::npos) << m;
  }
}

TEST(InitIoTest, ImageSizeAndFrameAreChecked) {
  json j = ExampleJson();
  j.erase("image_size");
  EXPECT_NE(ErrorOf(j).find("image_size: missing"), std::string::npos);
  for (const json bad : {json::array({640}), json::array({0, 480}), json::array({640.5, 480}),
                         json("640x480")}) {
    j = ExampleJson();
    j["image_size"] = bad;
    EXPECT_NE(ErrorOf(j).find("INIT.json: image_size: expected [W, H]"), std::string::npos)
        << bad;
  }
  j = ExampleJson();
  j["frame"] = -1;
  EXPECT_NE(ErrorOf(j).find("frame: expected a non-negative integer"), std::string::npos);
  EXPECT_NE(ErrorOf(json::array()).find("INIT.json: expected an initialisation object"),
            std::string::npos);
}

TEST(InitIoTest, ReadingAFileNamesItInErrors) {
  const auto dir = testing::MakeTempDir("monocap-init");
  const auto path = dir / "broken.json";
  std::ofstream(path) << "{\"image_size\": [640, 480], \"joints\": {";
  try {
    ReadInitFile(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadInitFile(dir / "absent.json"), InputError);
  std::filesystem::remove_all(dir);
}

TEST(InitIoTest, WritingAnInvalidInitIsAnInputErrorAndLeavesNoFile) {
  const auto dir = testing::MakeTempDir("monocap-init");
  InitFile init = ExampleInit();
  init.joints[kLeftWrist] = Eigen::Vector2d(-10, 5);
  try {
    WriteInitFile(dir / "init.json", init);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("init.json"), std::string::npos) << m;
    EXPECT_NE(m.find("left_wrist"), std::string::npos) << m;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace monocap
