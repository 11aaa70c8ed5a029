// Overlay drawing: yellow rectangles as in the paper's Fig. 9, a green stick
// skeleton with joint dots, red rings around poorly matched joints.
//
// Coordinates are pixels with OpenCV's convention (pixel centres at
// integers); shapes are drawn with 4 bits of sub-pixel precision and
// LINE_AA. Non-finite points are skipped (a lost joint draws nothing).
#include "monocap/render/overlay.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "monocap/util/error.h"

namespace monocap {
namespace {

constexpr int kShift = 4;  // sub-pixel bits
constexpr double kScale = 1 << kShift;

const cv::Scalar kRectangleColour(0, 230, 255);  // yellow (BGR)
const cv::Scalar kSkeletonColour(60, 220, 60);   // green
const cv::Scalar kJointColour(40, 255, 40);
const cv::Scalar kJointEdgeColour(0, 90, 0);
const cv::Scalar kPoorColour(30, 30, 255);       // red
const cv::Scalar kLabelColour(255, 255, 255);

bool Finite(const Eigen::Vector2d& p) { return p.allFinite() && std::abs(p.x()) < 1e6 && std::abs(p.y()) < 1e6; }

cv::Point Fixed(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * kScale)), static_cast<int>(std::lround(p.y() * kScale))};
}

}  // namespace

void DrawOverlay(cv::Mat& image, const std::array<Eigen::Vector2d, kNumJoints>& joints,
                 const std::vector<SegmentQuad>& rectangles, const std::vector<bool>& poor,
                 const OverlayStyle& style) {
  MONOCAP_CHECK(!image.empty() && image.type() == CV_8UC3, "overlay needs a BGR image");
  const int line = std::max(1, style.line_px);
  const int radius = std::max(1, style.joint_radius_px);

  if (style.draw_rectangles) {
    for (const SegmentQuad& quad : rectangles) {
      bool ok = true;
      std::vector<cv::Point> pts;
      for (const auto& c : quad) {
        ok = ok && Finite(c);
        pts.push_back(Fixed(c));
      }
      if (!ok) continue;
      const cv::Point* polygon = pts.data();
      const int n = static_cast<int>(pts.size());
      cv::polylines(image, &polygon, &n, 1, true, kRectangleColour, std::max(1, line - 1),
                    cv::LINE_AA, kShift);
    }
  }

  for (int s = 0; s < kNumSegments; ++s) {
    const Eigen::Vector2d& a = joints[ParentJointOfSegment(s)];
    const Eigen::Vector2d& b = joints[ChildJoint(s)];
    if (!Finite(a) || !Finite(b)) continue;
    cv::line(image, Fixed(a), Fixed(b), kSkeletonColour, line, cv::LINE_AA, kShift);
  }

  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d& p = joints[j];
    if (!Finite(p)) continue;
    cv::circle(image, Fixed(p), static_cast<int>((radius + 0.5) * kScale), kJointEdgeColour,
               cv::FILLED, cv::LINE_AA, kShift);
    cv::circle(image, Fixed(p), static_cast<int>(radius * kScale), kJointColour, cv::FILLED,
               cv::LINE_AA, kShift);
    if (j < static_cast<int>(poor.size()) && poor[j])
      cv::circle(image, Fixed(p), static_cast<int>((radius * 2.5 + 3) * kScale), kPoorColour,
                 std::max(2, line), cv::LINE_AA, kShift);
    if (style.draw_labels) {
      const cv::Point at(static_cast<int>(std::lround(p.x())) + radius + 3,
                         static_cast<int>(std::lround(p.y())) - radius - 2);
      const std::string label(JointName(j));
      cv::putText(image, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 3,
                  cv::LINE_AA);
      cv::putText(image, label, at, cv::FONT_HERSHEY_SIMPLEX, 0.35, kLabelColour, 1, cv::LINE_AA);
    }
  }
}

cv::Scalar SideColour(int joint) {
  switch (JointSide(joint)) {
    case 1: return {60, 60, 230};
    case 2: return {230, 140, 40};
    default: return {60, 200, 60};
  }
}

}  // namespace monocap
