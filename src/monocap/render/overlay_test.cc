#include "monocap/render/overlay.h"

#include <cmath>

#include <gtest/gtest.h>

namespace monocap {
namespace {

std::array<Eigen::Vector2d, kNumJoints> Line() {
  std::array<Eigen::Vector2d, kNumJoints> joints;
  for (int j = 0; j < kNumJoints; ++j) joints[j] = Eigen::Vector2d(100, 20 + 10 * j);
  return joints;
}

bool Greenish(const cv::Vec3b& c) { return c[1] > 150 && c[1] > c[0] + 60 && c[1] > c[2] + 60; }
bool Yellowish(const cv::Vec3b& c) { return c[1] > 150 && c[2] > 150 && c[0] < 100; }
bool Reddish(const cv::Vec3b& c) { return c[2] > 150 && c[2] > c[1] + 80 && c[2] > c[0] + 80; }

TEST(OverlayTest, DrawsSkeletonRectanglesAndPoorJoints) {
  cv::Mat image(200, 200, CV_8UC3, cv::Scalar::all(0));
  const auto joints = Line();
  SegmentQuad quad{Eigen::Vector2d(20, 20), Eigen::Vector2d(60, 20), Eigen::Vector2d(60, 80),
                   Eigen::Vector2d(20, 80)};
  std::vector<bool> poor(kNumJoints, false);
  poor[kPelvis] = true;
  DrawOverlay(image, joints, {quad}, poor);
  // Pelvis to chest: a segment between (100, 20) and (100, 30); joints dots.
  EXPECT_TRUE(Greenish(image.at<cv::Vec3b>(25, 100)));
  EXPECT_TRUE(Greenish(image.at<cv::Vec3b>(70, 100)));
  // The rectangle's left edge.
  EXPECT_TRUE(Yellowish(image.at<cv::Vec3b>(50, 20))) << image.at<cv::Vec3b>(50, 20);
  EXPECT_EQ(image.at<cv::Vec3b>(50, 40), cv::Vec3b(0, 0, 0));
  // A red ring around the poor pelvis: radius 2.5 * 3 + 3 = 10.5 px, to its left.
  bool red = false;
  for (int x = 85; x <= 92; ++x) red = red || Reddish(image.at<cv::Vec3b>(20, x));
  EXPECT_TRUE(red);
  // No ring around the others.
  for (int x = 85; x <= 92; ++x) EXPECT_FALSE(Reddish(image.at<cv::Vec3b>(120, x)));
}

TEST(OverlayTest, SkipsNonFiniteJointsAndHonoursTheStyle) {
  cv::Mat image(200, 200, CV_8UC3, cv::Scalar::all(0));
  auto joints = Line();
  joints[kHead] = Eigen::Vector2d(std::nan(""), 5);
  OverlayStyle style;
  style.draw_rectangles = false;
  style.draw_labels = true;
  SegmentQuad quad{Eigen::Vector2d(20, 20), Eigen::Vector2d(60, 20), Eigen::Vector2d(60, 80),
                   Eigen::Vector2d(20, 80)};
  DrawOverlay(image, joints, {quad}, {}, style);
  EXPECT_EQ(image.at<cv::Vec3b>(50, 20), cv::Vec3b(0, 0, 0));
  EXPECT_TRUE(Greenish(image.at<cv::Vec3b>(25, 100)));
}

}  // namespace
}  // namespace monocap
