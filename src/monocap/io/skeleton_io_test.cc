#include "monocap/io/skeleton_io.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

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

// Lengths in metres for every segment (Table 2 / 100, made asymmetric).
json MetricLengths() {
  json lengths = json::object();
  for (int s = 0; s < kNumSegments; ++s)
    lengths[std::string(SegmentName(s))] = DefaultRelativeLengths()[s] / 100.0 + 0.001 * s;
  return lengths;
}

class SkeletonIoTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("monocap-skeleton-io"); }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path File(const json& contents, const std::string& name = "body.json") {
    return FileText(contents.dump(2), name);
  }
  fs::path FileText(const std::string& text, const std::string& name = "body.json") {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  std::string ReadError(const json& contents) {
    const fs::path path = File(contents);
    return ErrorOf([&] { ReadSkeletonFile(path); });
  }

  fs::path dir_;
};

TEST_F(SkeletonIoTest, MetricRoundTripIsExact) {
  std::array<double, kNumSegments> lengths{};
  for (int s = 0; s < kNumSegments; ++s) lengths[s] = 0.1 + s / 97.0;
  const Skeleton skeleton(lengths, /*metric=*/true);
  const fs::path path = dir_ / "skeleton.json";
  WriteSkeletonFile(path, skeleton);
  const Skeleton read = ReadSkeletonFile(path);
  EXPECT_TRUE(read.IsMetric());
  EXPECT_EQ(read.Lengths(), skeleton.Lengths());
  const json j = SkeletonToJson(skeleton);
  EXPECT_EQ(j["units"], "m");
  EXPECT_EQ(j["lengths"].size(), 15u);
  EXPECT_EQ(j["lengths"]["right_thigh"], lengths[kRightThigh]);
}

TEST_F(SkeletonIoTest, RelativeRoundTripStaysNonMetric) {
  Skeleton skeleton;
  skeleton.SetLength(kNeck, 17.25);
  const fs::path path = dir_ / "relative.json";
  WriteSkeletonFile(path, skeleton);
  EXPECT_EQ(SkeletonToJson(skeleton)["units"], "relative");
  const Skeleton read = ReadSkeletonFile(path);
  EXPECT_FALSE(read.IsMetric());
  EXPECT_EQ(read.Lengths(), skeleton.Lengths());
}

TEST_F(SkeletonIoTest, UnitsDefaultToMetres) {
  const Skeleton read = ReadSkeletonFile(File({{"lengths", MetricLengths()}}));
  EXPECT_TRUE(read.IsMetric());
  EXPECT_DOUBLE_EQ(read.Length(kLeftLeg), 0.36 + 0.013);
}

TEST_F(SkeletonIoTest, RelativeWithHeightBecomesMetric) {
  json lengths = json::object();
  for (int s = 0; s < kNumSegments; ++s)
    lengths[std::string(SegmentName(s))] = DefaultRelativeLengths()[s];
  const Skeleton read =
      ReadSkeletonFile(File({{"units", "relative"}, {"lengths", lengths}, {"height_m", 1.75}}));
  EXPECT_TRUE(read.IsMetric());
  EXPECT_NEAR(read.StandingHeight(), 1.75, 1e-12);
  EXPECT_NEAR(read.Length(kUpperTorso) / read.Length(kLowerTorso), 34.0 / 20.0, 1e-12);
}

TEST_F(SkeletonIoTest, RelativeWithSegmentScaleBecomesMetric) {
  const Skeleton read = ReadSkeletonFile(
      File({{"units", "relative"},
            {"lengths", {{"right_lower_arm", 24}, {"right_thigh", 40}}},
            {"scale", {{"segment", "right_lower_arm"}, {"length_m", 0.26}}}}));
  EXPECT_TRUE(read.IsMetric());
  EXPECT_NEAR(read.Length(kRightLowerArm), 0.26, 1e-12);
  EXPECT_NEAR(read.Length(kRightThigh), 40 * 0.26 / 24, 1e-12);
  // Segments not given take Table 2's relative lengths before scaling.
  EXPECT_NEAR(read.Length(kLeftThigh), 30 * 0.26 / 24, 1e-12);
}

TEST_F(SkeletonIoTest, RelativeWithoutScaleFillsTable2) {
  const Skeleton read =
      ReadSkeletonFile(File({{"units", "relative"}, {"lengths", {{"neck", 15}}}}));
  EXPECT_FALSE(read.IsMetric());
  EXPECT_EQ(read.Length(kNeck), 15);
  EXPECT_EQ(read.Length(kRightLeg), 36);
}

TEST_F(SkeletonIoTest, ErrorMetricMissingSegmentNamesIt) {
  json lengths = MetricLengths();
  lengths.erase("right_thigh");
  lengths.erase("neck");
  EXPECT_THAT(ReadError({{"units", "m"}, {"lengths", lengths}}),
              AllOf(HasSubstr("body.json: lengths"), HasSubstr("missing segment(s) right_thigh, neck"),
                    HasSubstr("all 15")));
}

TEST_F(SkeletonIoTest, ErrorBadLengthNamesSegmentAndValue) {
  json lengths = MetricLengths();
  lengths["left_leg"] = -0.4;
  EXPECT_THAT(ReadError({{"lengths", lengths}}),
              HasSubstr("body.json: lengths.left_leg: expected a positive number (metres), got -0.4"));
  lengths["left_leg"] = 0;
  EXPECT_THAT(ReadError({{"lengths", lengths}}),
              AllOf(HasSubstr("body.json: lengths.left_leg"), HasSubstr("got 0")));
  lengths["left_leg"] = "long";
  EXPECT_THAT(ReadError({{"lengths", lengths}}),
              AllOf(HasSubstr("body.json: lengths.left_leg"), HasSubstr("got \"long\"")));
  lengths["left_leg"] = -3;
  EXPECT_THAT(ReadError({{"units", "relative"}, {"lengths", lengths}}),
              AllOf(HasSubstr("body.json: lengths.left_leg"), HasSubstr("relative units"),
                    HasSubstr("got -3")));
}

TEST_F(SkeletonIoTest, ErrorNonFiniteLength) {
  std::string text = MetricLengths().dump();
  const std::string key = "\"neck\":";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  const size_t end = text.find_first_of(",}", at);
  text.replace(at + key.size(), end - at - key.size(), "1e999");
  const fs::path path = FileText("{\"lengths\": " + text + "}");
  EXPECT_THAT(ErrorOf([&] { ReadSkeletonFile(path); }),
              AllOf(HasSubstr("body.json: lengths.neck"), HasSubstr("finite")));
  // Non-finite in memory.
  json lengths = MetricLengths();
  lengths["neck"] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ErrorOf([&] { SkeletonFromJson({{"lengths", lengths}}, "mem"); }),
              AllOf(HasSubstr("mem: lengths.neck"), HasSubstr("inf")));
}

TEST_F(SkeletonIoTest, ErrorUnknownSegmentName) {
  json lengths = MetricLengths();
  lengths["left_shin"] = 0.3;
  EXPECT_THAT(ReadError({{"lengths", lengths}}),
              AllOf(HasSubstr("body.json: lengths.left_shin"), HasSubstr("unknown segment name"),
                    HasSubstr("valid names: lower_torso, upper_torso")));
}

TEST_F(SkeletonIoTest, ErrorUnits) {
  EXPECT_THAT(ReadError({{"units", "cm"}, {"lengths", MetricLengths()}}),
              HasSubstr("body.json: units: expected \"m\" or \"relative\", got \"cm\""));
}

TEST_F(SkeletonIoTest, ErrorScaleOptions) {
  EXPECT_THAT(ReadError({{"lengths", MetricLengths()}, {"height_m", 1.8}}),
              AllOf(HasSubstr("body.json: height_m"), HasSubstr("only applies")));
  EXPECT_THAT(ReadError({{"units", "relative"}, {"lengths", json::object()}, {"height_m", -1}}),
              AllOf(HasSubstr("body.json: height_m"), HasSubstr("got -1")));
  EXPECT_THAT(ReadError({{"units", "relative"},
                         {"lengths", json::object()},
                         {"height_m", 1.7},
                         {"scale", {{"segment", "neck"}, {"length_m", 0.1}}}}),
              AllOf(HasSubstr("body.json: scale"), HasSubstr("not both")));
  EXPECT_THAT(ReadError({{"units", "relative"},
                         {"lengths", json::object()},
                         {"scale", {{"segment", "nek"}, {"length_m", 0.1}}}}),
              AllOf(HasSubstr("body.json: scale.segment"), HasSubstr("unknown segment")));
  EXPECT_THAT(ReadError({{"units", "relative"},
                         {"lengths", json::object()},
                         {"scale", {{"segment", "neck"}}}}),
              AllOf(HasSubstr("body.json: scale.length_m"), HasSubstr("missing")));
  EXPECT_THAT(ReadError({{"units", "relative"},
                         {"lengths", json::object()},
                         {"scale", {{"segment", "neck"}, {"length_m", 0}}}}),
              AllOf(HasSubstr("body.json: scale.length_m"), HasSubstr("got 0")));
  EXPECT_THAT(ReadError({{"units", "relative"}, {"lengths", json::object()}, {"scale", 3}}),
              HasSubstr("body.json: scale: expected {\"segment\""));
}

TEST_F(SkeletonIoTest, ErrorStructure) {
  EXPECT_THAT(ReadError({{"units", "m"}}),
              AllOf(HasSubstr("body.json: lengths"), HasSubstr("missing")));
  EXPECT_THAT(ReadError({{"lengths", {1, 2}}}),
              HasSubstr("body.json: lengths: expected an object"));
  EXPECT_THAT(ReadError(json::array({1})), HasSubstr("body.json: expected a skeleton object"));
  const fs::path broken = FileText(R"({"lengths": {"neck": 0.2,}})", "broken.json");
  EXPECT_THAT(ErrorOf([&] { ReadSkeletonFile(broken); }),
              AllOf(HasSubstr("broken.json: malformed JSON at byte"), HasSubstr("near lengths")));
  EXPECT_THAT(ErrorOf([&] { ReadSkeletonFile(dir_ / "absent.json"); }),
              AllOf(HasSubstr("absent.json"), HasSubstr("no such file")));
}

TEST_F(SkeletonIoTest, OtherFieldsAreIgnored) {
  const Skeleton read = ReadSkeletonFile(
      File({{"lengths", MetricLengths()}, {"comment", "measured by hand"}, {"performer", "A"}}));
  EXPECT_TRUE(read.IsMetric());
  EXPECT_EQ(read.Validate(), "");
}

}  // namespace
}  // namespace monocap

namespace monocap {
namespace {

// Found by fuzz_skeleton_json (fuzz/regressions/fuzz_skeleton_json/
// roundtrip-height-underflow): lengths 1e-319 and 1e100 scaled to a height
// underflowed to 0, so the file written back could not be read.
// Lengths hundreds of orders of magnitude apart (which scaling to height_m
// would underflow) and, since session 9, any two segments more than a factor
// of 1000 apart (a neck of 1e300 m lifted to non-finite depths) are not one
// body: rejected, naming both segments.
TEST(SkeletonIo, LengthsThatAreNotOneBodyAreRejected) {
  for (const char* text :
       {R"({"units": "relative", "height_m": 2.5,
            "lengths": {"right_thigh": 1e-300, "upper_torso": 3e100}})",
        R"({"units": "relative", "lengths": {"right_thigh": 0.01, "upper_torso": 300}})"}) {
    try {
      SkeletonFromJson(nlohmann::json::parse(text), "s.json");
      FAIL() << "accepted " << text;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("s.json"), std::string::npos) << m;
      EXPECT_NE(m.find("lengths.upper_torso"), std::string::npos) << m;
      EXPECT_NE(m.find("right_thigh"), std::string::npos) << m;
      EXPECT_NE(m.find("within a factor of 1000"), std::string::npos) << m;
    }
  }
  // 1000 times apart is still one body (a long upper torso, a short hip).
  EXPECT_NO_THROW(SkeletonFromJson(
      nlohmann::json::parse(R"({"units": "relative", "lengths": {"right_hip": 0.04}})"),
      "s.json"));
  // A subnormal length is not a length either (the fuzzer's own input).
  EXPECT_THROW(SkeletonFromJson(nlohmann::json::parse(
                                    R"({"units": "relative", "lengths": {"right_thigh": 3e-319}})"),
                                "s.json"),
               InputError);
}

}  // namespace
}  // namespace monocap
