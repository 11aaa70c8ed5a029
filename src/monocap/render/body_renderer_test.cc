#include "monocap/render/body_renderer.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "monocap/render/background.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

const Camera kCamera = Camera::FromFocalPx(640, 480, 850);

Skeleton Person() { return Skeleton().WithHeightMetres(1.75); }

// Standing, facing the camera, 3.5 m away, pelvis a little below the centre.
JointPositions Standing() { return RestPose(Person(), Eigen::Vector3d(0, 0.05, 3.5)); }

cv::Mat Grey() { return cv::Mat(kCamera.height, kCamera.width, CV_8UC3, cv::Scalar(128, 128, 128)); }

cv::Point PixelOf(const Eigen::Vector3d& p) {
  const Eigen::Vector2d px = kCamera.Project(p);
  return {static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y()))};
}

// Red-to-purple, saturated: the plaid shirt (red with navy checks).
bool ShirtFamily(const cv::Vec3b& bgr) {
  cv::Mat one(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), hsv;
  cv::cvtColor(one, hsv, cv::COLOR_BGR2HSV);
  const cv::Vec3b h = hsv.at<cv::Vec3b>(0, 0);
  return (h[0] <= 12 || h[0] >= 150) && h[1] >= 70 && h[2] >= 40;
}

// Skin: orange hue, moderately saturated, bright.
bool SkinFamily(const cv::Vec3b& bgr) {
  cv::Mat one(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), hsv;
  cv::cvtColor(one, hsv, cv::COLOR_BGR2HSV);
  const cv::Vec3b h = hsv.at<cv::Vec3b>(0, 0);
  return h[0] >= 5 && h[0] <= 25 && h[1] >= 50 && h[2] >= 90;
}

double FractionAround(const cv::Mat& image, cv::Point c, int half, bool (*family)(const cv::Vec3b&)) {
  int yes = 0, all = 0;
  for (int y = c.y - half; y <= c.y + half; ++y)
    for (int x = c.x - half; x <= c.x + half; ++x, ++all)
      yes += family(image.at<cv::Vec3b>(y, x)) ? 1 : 0;
  return static_cast<double>(yes) / all;
}

TEST(BodyRenderTest, CoversTheBodyAndLeavesTheBackgroundAlone) {
  const BodyRenderer renderer(Person());
  const JointPositions joints = Standing();
  cv::Mat coverage;
  const cv::Mat image = renderer.Render(joints, kCamera, Grey(), &coverage);
  ASSERT_EQ(image.type(), CV_8UC3);
  ASSERT_EQ(image.size(), cv::Size(640, 480));
  for (int j = 0; j < kNumJoints; ++j) {
    const cv::Point p = PixelOf(joints[j]);
    if (p.y < 0 || p.y >= 480) continue;
    EXPECT_EQ(coverage.at<uint8_t>(p), 255) << JointName(j);
  }
  EXPECT_EQ(image.at<cv::Vec3b>(20, 20), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(coverage.at<uint8_t>(20, 20), 0);
  // The torso wears the shirt, the forearms are bare.
  const cv::Point chest = PixelOf(0.5 * (joints[kChest] + joints[kNeckBase]));
  EXPECT_GT(FractionAround(image, chest, 6, ShirtFamily), 0.5);
  const cv::Point forearm = PixelOf(0.5 * (joints[kLeftElbow] + joints[kLeftWrist]));
  EXPECT_GT(FractionAround(image, forearm, 1, SkinFamily), 0.8);
  // The shirt is textured, not flat.
  cv::Scalar mean, stddev;
  cv::meanStdDev(image(cv::Rect(chest.x - 15, chest.y - 15, 30, 30)), mean, stddev);
  EXPECT_GT(stddev[2], 15.0);
}

TEST(BodyRenderTest, IsDeterministic) {
  const BodyRenderer renderer(Person());
  const cv::Mat a = renderer.Render(Standing(), kCamera, Grey());
  const cv::Mat b = renderer.Render(Standing(), kCamera, Grey());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(BodyRenderTest, NearerSegmentsHideFartherOnes) {
  const BodyRenderer renderer(Person());
  JointPositions joints = Standing();
  const Eigen::Vector3d chest = joints[kChest] + Eigen::Vector3d(0, -0.1, 0);
  // The right forearm across the chest, 25 cm in front of it: skin is seen.
  joints[kRightElbow] = chest + Eigen::Vector3d(-0.12, 0, -0.25);
  joints[kRightWrist] = chest + Eigen::Vector3d(0.14, 0, -0.25);
  const cv::Mat front = renderer.Render(joints, kCamera, Grey());
  const cv::Point mid = PixelOf(0.5 * (joints[kRightElbow] + joints[kRightWrist]));
  EXPECT_GT(FractionAround(front, mid, 1, SkinFamily), 0.8);
  // The same forearm 25 cm behind the chest: the shirt hides it.
  joints[kRightElbow].z() += 0.5;
  joints[kRightWrist].z() += 0.5;
  const cv::Mat behind = renderer.Render(joints, kCamera, Grey());
  const cv::Point hidden = PixelOf(0.5 * (joints[kRightElbow] + joints[kRightWrist]));
  EXPECT_EQ(FractionAround(behind, hidden, 1, SkinFamily), 0.0);
}

TEST(BodyRenderTest, SegmentWidthsMatchTheRenderedSilhouette) {
  const BodyRenderer renderer(Person());
  const JointPositions joints = Standing();
  const auto widths = renderer.SegmentWidthsPx(joints, kCamera);
  for (int s = 0; s < kNumSegments; ++s) {
    EXPECT_GT(widths[s], 5.0) << SegmentName(s);
    EXPECT_LT(widths[s], 120.0) << SegmentName(s);
  }
  EXPECT_GT(widths[kUpperTorso], 2 * widths[kRightUpperArm]);
  EXPECT_DOUBLE_EQ(widths[kLeftThigh], widths[kRightThigh]);
  // Across the hanging left upper arm and thigh at their midpoints, the
  // silhouette is as wide as the reported width.
  cv::Mat coverage;
  renderer.Render(joints, kCamera, Grey(), &coverage);
  for (int s : {kLeftUpperArm, kLeftLowerArm, kLeftThigh, kLeftLeg}) {
    const cv::Point mid = PixelOf(0.5 * (joints[ParentJointOfSegment(s)] + joints[ChildJoint(s)]));
    double covered = 0;
    for (int x = mid.x - 60; x <= mid.x + 60; ++x) {
      // Only around the segment (its neighbours are farther away).
      if (std::abs(x - mid.x) > 0.75 * widths[s]) continue;
      covered += coverage.at<uint8_t>(mid.y, x) / 255.0;
    }
    EXPECT_NEAR(covered, widths[s], 2.5) << SegmentName(s);
  }
}

TEST(BodyRenderTest, ContactShadowDarkensTheFloorUnderTheFeet) {
  const BodyRenderer renderer(Person());
  const JointPositions joints = Standing();
  // Floor: the plane below the soles, normal up (camera -Y).
  const double floor_y = std::max(joints[kRightAnkle].y(), joints[kLeftAnkle].y()) + renderer.AnkleToSole();
  const Eigen::Vector3d up(0, -1, 0);
  cv::Mat image = Grey();
  renderer.DrawContactShadow(image, joints, kCamera, up, up.dot(Eigen::Vector3d(0, floor_y, 0)));
  const cv::Point under = PixelOf(Eigen::Vector3d(joints[kLeftAnkle].x(), floor_y,
                                                  joints[kLeftAnkle].z() - 0.03));
  ASSERT_TRUE(under.y < 480);
  EXPECT_LT(image.at<cv::Vec3b>(under)[1], 118);
  EXPECT_EQ(image.at<cv::Vec3b>(20, 20), cv::Vec3b(128, 128, 128));
}

TEST(BodyRenderTest, RejectsABackgroundOfTheWrongSize) {
  const BodyRenderer renderer(Person());
  const cv::Mat small(100, 100, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(renderer.Render(Standing(), kCamera, small), InputError);
  BodyAppearance bad;
  bad.supersampling = 0;
  EXPECT_THROW(BodyRenderer(Person(), bad), InputError);
}

TEST(BodyRenderTest, ConvenienceFunctionsMeasureTheSkeletonFromTheJoints) {
  const JointPositions joints = Standing();
  const cv::Mat a = RenderBody(joints, kCamera, Grey());
  const cv::Mat b = BodyRenderer(Person()).Render(joints, kCamera, Grey());
  EXPECT_LT(cv::norm(a, b, cv::NORM_L1) / (640.0 * 480 * 3), 0.5);
  const auto w = BodySegmentWidthsPx(joints, kCamera);
  EXPECT_NEAR(w[kNeck], BodyRenderer(Person()).SegmentWidthsPx(joints, kCamera)[kNeck], 1e-6);
}

TEST(RoomBackgroundRenderTest, IsTexturedAndDeterministicPerSeed) {
  const cv::Mat a = MakeRoomBackground(320, 240, 1);
  const cv::Mat b = MakeRoomBackground(320, 240, 1);
  const cv::Mat c = MakeRoomBackground(320, 240, 2);
  ASSERT_EQ(a.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_GT(stddev[1], 10.0);
  // Floor at the bottom, wall at the top: they differ.
  const cv::Scalar top = cv::mean(a(cv::Rect(0, 0, 320, 40)));
  const cv::Scalar bottom = cv::mean(a(cv::Rect(0, 200, 320, 40)));
  EXPECT_GT(std::abs(top[1] - bottom[1]) + std::abs(top[2] - bottom[2]), 20.0);
}

}  // namespace
}  // namespace monocap
