#include "monocap/marking/marking_session.h"

#include <gtest/gtest.h>

#include "monocap/util/error.h"

namespace monocap {
namespace {

// A standing figure: joint j at a distinct, well-separated position.
Eigen::Vector2d Spot(int j) { return Eigen::Vector2d(40.0 + 35.0 * (j % 4), 30.0 + 45.0 * (j / 4)); }

void MarkAll(MarkingSession* s) {
  for (int j : MarkingSession::MarkingOrder()) {
    ASSERT_EQ(s->Current(), j);
    ASSERT_TRUE(s->Press(Spot(j)));
    s->Release();
  }
}

TEST(MarkingSession, ClicksInOrderGiveTheInitFile) {
  MarkingSession s(200, 240, 7);
  EXPECT_FALSE(s.Complete());
  EXPECT_THROW(s.ToInit(), InputError);
  MarkAll(&s);
  EXPECT_TRUE(s.Complete());
  EXPECT_FALSE(s.Current().has_value());
  const InitFile init = s.ToInit();
  EXPECT_EQ(init.width, 200);
  EXPECT_EQ(init.height, 240);
  EXPECT_EQ(init.frame, 7);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(init.joints[j], Spot(j)) << JointName(j);
  for (int seg = 0; seg < kNumSegments; ++seg) EXPECT_FALSE(init.widths[seg].has_value());
}

TEST(MarkingSession, MissingJointsAreNamed) {
  MarkingSession s(200, 240, 0);
  s.Press(Spot(kHead));
  s.Release();
  try {
    s.ToInit();
    FAIL() << "an incomplete marking must not give a file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("15 joint(s) not marked"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("left_ankle"), std::string::npos) << e.what();
  }
}

TEST(MarkingSession, OutsideTheImageIsIgnored) {
  MarkingSession s(200, 240, 0);
  EXPECT_FALSE(s.Press({-1, 10}));
  EXPECT_FALSE(s.Press({200, 10}));
  EXPECT_EQ(s.Current(), kHead);
  EXPECT_NE(s.status().find("outside"), std::string::npos);
}

TEST(MarkingSession, DragMovesAJointAndUndoRestoresIt) {
  MarkingSession s(200, 240, 0);
  MarkAll(&s);
  const Eigen::Vector2d before = *s.joints()[kRightElbow];
  ASSERT_TRUE(s.Press(before + Eigen::Vector2d(3, -2)));  // within the grab radius
  s.Drag({120, 200});
  s.Release();
  EXPECT_EQ(*s.joints()[kRightElbow], Eigen::Vector2d(120, 200));
  s.Undo();
  EXPECT_EQ(*s.joints()[kRightElbow], before);
  // Undo of a placement un-marks the joint and makes it the next one.
  s.Undo();
  EXPECT_FALSE(s.joints()[kLeftAnkle].has_value());
  EXPECT_EQ(s.Current(), kLeftAnkle);
  EXPECT_FALSE(s.Complete());
}

TEST(MarkingSession, SelectChoosesTheJointToPlace) {
  MarkingSession s(200, 240, 0);
  s.Select(+2);  // head -> neck base -> chest
  EXPECT_EQ(s.Current(), kChest);
  s.Press(Spot(kChest));
  s.Release();
  EXPECT_EQ(*s.joints()[kChest], Spot(kChest));
  EXPECT_EQ(s.Current(), kHead);  // the first unmarked one in the order
  s.Select(-1);
  EXPECT_EQ(s.Current(), kLeftAnkle);
}

TEST(MarkingSession, WidthOfTheNearestSegmentChanges) {
  MarkingSession s(200, 240, 0);
  MarkAll(&s);
  const Eigen::Vector2d mid =
      0.5 * (*s.joints()[kRightShoulder] + *s.joints()[kRightElbow]);
  const double w0 = *s.Width(kRightUpperArm);
  s.ScaleWidth(mid, 1.5);
  EXPECT_NEAR(*s.Width(kRightUpperArm), 1.5 * w0, 1e-9);
  const InitFile init = s.ToInit();
  ASSERT_TRUE(init.widths[kRightUpperArm].has_value());
  EXPECT_NEAR(*init.widths[kRightUpperArm], 1.5 * w0, 1e-9);
}

TEST(MarkingSession, LoadStartsFromAFileOfTheSameSize) {
  MarkingSession s(200, 240, 0);
  MarkAll(&s);
  const InitFile init = s.ToInit();
  MarkingSession t(200, 240, 0);
  t.Load(init);
  EXPECT_TRUE(t.Complete());
  EXPECT_EQ(t.ToInit().joints, init.joints);
  MarkingSession other(320, 240, 0);
  EXPECT_THROW(other.Load(init), InputError);
}

TEST(MarkingSession, DrawShowsTheSkeletonScaled) {
  MarkingSession s(200, 240, 0);
  MarkAll(&s);
  const cv::Mat frame(240, 200, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat half = s.Draw(frame, 0.5, true);
  EXPECT_EQ(half.cols, 200);  // at least 200 wide for the banner's text
  EXPECT_EQ(half.rows, 120 + MarkingSession::kBannerHeight);
  // The left ankle marker (a white disc) is drawn at half its frame position.
  const Eigen::Vector2d p = 0.5 * *s.joints()[kLeftAnkle];
  const cv::Vec3b c = half.at<cv::Vec3b>(static_cast<int>(p.y()) + MarkingSession::kBannerHeight,
                                         static_cast<int>(p.x()));
  EXPECT_GT(c[0] + c[1] + c[2], 600);
  EXPECT_THROW(MarkingSession(0, 10, 0), InputError);
}

TEST(PlaceLabels, LabelsOfNearPointsNeitherOverlapNorCoverAMarker) {
  // The neck base 30 px from the left shoulder, the pelvis 30 px from the
  // left hip: a label 60 px wide to the right of each would run into the
  // next (as "neck baseL shoulder" did until session 22).
  const std::vector<cv::Point2f> points = {{100, 60}, {130, 60}, {70, 60}, {100, 200}, {130, 200}};
  const std::vector<cv::Size> sizes(points.size(), cv::Size(60, 14));
  const std::vector<int> sides = {0, 1, -1, 0, 1};
  const cv::Rect canvas(0, 0, 320, 240);
  const std::vector<cv::Rect> boxes = PlaceLabels(points, sizes, sides, canvas, 7);
  ASSERT_EQ(boxes.size(), points.size());
  for (size_t i = 0; i < boxes.size(); ++i) {
    EXPECT_EQ((boxes[i] & canvas), boxes[i]) << "label " << i << " on the canvas";
    for (size_t k = 0; k < boxes.size(); ++k) {
      if (k == i) continue;
      EXPECT_EQ((boxes[i] & boxes[k]).area(), 0) << "labels " << i << " and " << k;
      const cv::Rect disc(cvRound(points[k].x) - 7, cvRound(points[k].y) - 7, 15, 15);
      EXPECT_EQ((boxes[i] & disc).area(), 0) << "label " << i << " over marker " << k;
    }
  }
  // The preferred side when it is free: the left shoulder's label to its
  // right, the right shoulder's to its left.
  EXPECT_GT(boxes[1].x, 130);
  EXPECT_LT(boxes[2].x + boxes[2].width, 70);
}

TEST(PlaceLabels, CrowdedLabelsTakeThePlaceOfLeastOverlap) {
  // Nine points 4 px apart: no free place for every label; each still gets
  // a box of its size beside its point.
  std::vector<cv::Point2f> points;
  for (int i = 0; i < 9; ++i) points.push_back({100.0f + 4 * i, 100});
  const std::vector<cv::Rect> boxes =
      PlaceLabels(points, std::vector<cv::Size>(9, {50, 12}), std::vector<int>(9, 0),
                  cv::Rect(0, 0, 300, 200), 5);
  for (const cv::Rect& b : boxes) EXPECT_EQ(b.size(), cv::Size(50, 12));
}

}  // namespace
}  // namespace monocap
