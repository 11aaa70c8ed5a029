#include "monocap/render/report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "monocap/render/overlay.h"

#include "monocap/util/error.h"

namespace monocap {
namespace {

// Frame t: joint j at a known place relative to the pelvis (0, 0, 3).
PosesFile MakePoses(int frames, double scale, bool metric) {
  PosesFile p;
  p.metric = metric;
  p.metadata_json = {{"fps", 25.0}, {"source", "a </script> in a name"}};
  for (int t = 0; t < frames; ++t) {
    LiftedFrame f;
    f.index = 10 + t;
    for (int j = 0; j < kNumJoints; ++j) {
      f.joints[j].valid = true;
      f.joints[j].camera = scale * Eigen::Vector3d(0.1 * (j % 3) - 0.1, 0.1 * j - 0.8, 0.05 * t * (j == kLeftWrist));
      f.joints[j].camera.z() += 3.0 * scale;
      f.joints[j].image = Eigen::Vector2d(300 + 10 * (j % 3), 100 + 20 * j);
      f.joints[j].rule = j == kPelvis ? "root" : "dp:velocity";
    }
    p.frames.push_back(f);
  }
  return p;
}

nlohmann::json EmbeddedData(const std::string& html) {
  const std::string open = "<script id=\"data\" type=\"application/json\">";
  const size_t a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const size_t b = html.find("</script>", a);
  EXPECT_NE(b, std::string::npos);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

TEST(Report, PageEmbedsEveryFrameRootRelative) {
  const PosesFile p = MakePoses(5, 1.0, true);
  const std::string html = MakeHtmlReport(p, nullptr);
  const nlohmann::json d = EmbeddedData(html);
  ASSERT_EQ(d["frames"].size(), 5u);
  EXPECT_EQ(d["frames"][0], 10);
  EXPECT_EQ(d["fps"], 25.0);
  EXPECT_EQ(d["edges"].size(), static_cast<size_t>(kNumSegments));
  // The pelvis is the origin; the left wrist moves in depth 0.05 per frame.
  EXPECT_EQ(d["est"][4][kPelvis], nlohmann::json({0.0, 0.0, 0.0}));
  EXPECT_NEAR(d["est"][4][kLeftWrist][2].get<double>(), 0.2, 1e-9);
  EXPECT_FALSE(d.contains("errors"));
  // "</script>" inside the data cannot end the script element early.
  EXPECT_EQ(d["metadata"]["source"], "a </script> in a name");
  EXPECT_NE(html.find("dataset.ready"), std::string::npos);
}

TEST(Report, TruthInMetresGivesErrorsAndScalesTheEstimate) {
  const PosesFile truth = MakePoses(4, 1.0, true);
  const PosesFile est = MakePoses(4, 50.0, false);  // the same poses in skeleton units
  const nlohmann::json d = EmbeddedData(MakeHtmlReport(est, &truth));
  ASSERT_TRUE(d.contains("errors"));
  EXPECT_NEAR(d["errors"]["mpjpe"]["median"].get<double>(), 0.0, 1e-9);
  // Drawn in the truth's units: the estimate's wrist depth equals the truth's.
  EXPECT_NEAR(d["est"][3][kLeftWrist][2].get<double>(), d["truth"][3][kLeftWrist][2].get<double>(),
              1e-4);
  EXPECT_EQ(d["units"], "m");
  EXPECT_NE(d["summary"].get<std::string>().find("scaled by 0.02"), std::string::npos);
}

TEST(Report, ViewsPutTheFrontAboveTheSide) {
  const PosesFile p = MakePoses(3, 1.0, true);
  const int panel = 200;
  const cv::Mat v = DrawFrontSideViews(p, {0, 2}, nullptr, panel);
  EXPECT_EQ(v.cols, 2 * panel);
  EXPECT_GT(v.rows, 2 * panel);
  // The pelvis (a dark dot) is at the centre of each panel.
  const int label = v.rows - 2 * panel;
  for (int row = 0; row < 2; ++row) {
    const cv::Vec3b c = v.at<cv::Vec3b>(label + panel * row + panel / 2, panel / 2);
    EXPECT_LT(c[0] + c[1] + c[2], 300) << "row " << row;
  }
  // The key in the strip above: the performer's right in its colour, and
  // "truth" (grey) only with a truth.
  auto has_colour = [](const cv::Mat& strip, const cv::Scalar& colour) {
    cv::Mat mask;
    cv::inRange(strip, colour - cv::Scalar(10, 10, 10), colour + cv::Scalar(10, 10, 10), mask);
    return cv::countNonZero(mask) > 5;
  };
  const cv::Rect strip(0, 0, v.cols, label);
  EXPECT_TRUE(has_colour(v(strip), SideColour(kRightWrist)));
  EXPECT_TRUE(has_colour(v(strip), SideColour(kLeftWrist)));
  auto inked = [](const cv::Mat& strip) {
    cv::Mat grey, mask;
    cv::extractChannel(strip, grey, 0);
    return cv::countNonZero(grey < 250);
  };
  const cv::Mat vt = DrawFrontSideViews(p, {0, 2}, &p, panel);
  EXPECT_GT(inked(vt(strip)), inked(v(strip)) + 20) << "the truth's key";
  EXPECT_THROW(DrawFrontSideViews(p, {5}), InputError);
  EXPECT_THROW(DrawFrontSideViews(p, {}), InputError);
  const cv::Mat t = DrawTrajectory(p, kLeftWrist, nullptr, 400, 200);
  EXPECT_EQ(t.size(), cv::Size(400, 200));
  EXPECT_THROW(MakeHtmlReport(PosesFile{}, nullptr), InputError);
}

}  // namespace
}  // namespace monocap
