#include "monocap/io/calibration_io.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

std::string ReadError(const fs::path& path, int width, int height) {
  try {
    ReadCalibrationCamera(path, width, height);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationIo, WrittenFileGivesTheCameraBack) {
  const fs::path dir = testing::MakeTempDir("monocap-calibration-io");
  KCalibration c;
  c.k = 1.0 / 875.0;
  c.k_sigma = 1e-4;
  CalibrationSource from{"keys.json", "Table 2 default lengths", 640, 480, 1.0};
  const nlohmann::json j = CalibrationToJson(c, 3, LinkedSegments{}, from);
  EXPECT_EQ(j["frame"], 3);
  EXPECT_EQ(j["segments"], "right_clavicle,right_upper_arm,right_lower_arm");
  EXPECT_DOUBLE_EQ(j["focal_px"].get<double>(), 875.0);
  WriteCalibrationFile(dir / "c.json", j);
  const Camera cam = ReadCalibrationCamera(dir / "c.json", 640, 480);
  EXPECT_NEAR(cam.FocalPx(), 875.0, 1e-9);
  EXPECT_DOUBLE_EQ(cam.cx, 320.0);
  // k is in the calibrated image's pixels: another size is refused.
  EXPECT_NE(ReadError(dir / "c.json", 1280, 960).find("the calibration is of a 640x480 image"),
            std::string::npos);
  RobustKSummary s;
  s.k = 1.0 / 850.0;
  s.inliers = 7;
  const nlohmann::json r = CalibrationToJson(s, from);
  EXPECT_EQ(r["method"], "robust combination of frames and segment triples");
  EXPECT_EQ(r["inliers"], 7);
  std::ofstream(dir / "bad.json") << R"({"focal_px": 850})";
  EXPECT_NE(ReadError(dir / "bad.json", 640, 480).find("expected a number \"k\""),
            std::string::npos);
  std::ofstream(dir / "neg.json") << R"({"k": -1})";
  EXPECT_NE(ReadError(dir / "neg.json", 640, 480).find("neg.json: k:"), std::string::npos);
  std::ofstream(dir / "arr.json") << "[1, 2]";
  EXPECT_NE(ReadError(dir / "arr.json", 640, 480).find("expected a number \"k\""),
            std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace monocap
