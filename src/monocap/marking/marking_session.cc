#include "monocap/marking/marking_session.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "monocap/appearance/appearance_model.h"
#include "monocap/render/overlay.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

std::string Readable(int joint) {
  std::string s(JointName(joint));
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

cv::Point2f ToDisplay(const Eigen::Vector2d& px, double scale) {
  return {static_cast<float>(px.x() * scale),
          static_cast<float>(px.y() * scale + MarkingSession::kBannerHeight)};
}

// "R elbow", "neck base": short labels beside the markers.
std::string ShortLabel(int joint) {
  std::string s = Readable(joint);
  if (s.rfind("right ", 0) == 0) s = "R " + s.substr(6);
  if (s.rfind("left ", 0) == 0) s = "L " + s.substr(5);
  return s;
}

}  // namespace

std::vector<cv::Rect> PlaceLabels(const std::vector<cv::Point2f>& points,
                                  const std::vector<cv::Size>& sizes, const std::vector<int>& side,
                                  const cv::Rect& canvas, int marker_radius) {
  MONOCAP_CHECK(points.size() == sizes.size() && points.size() == side.size(),
                "labels: one size and side per point");
  const int gap = marker_radius + 3;
  std::vector<cv::Rect> placed;
  const auto overlap = [&](const cv::Rect& box, size_t self) {
    long area = 0;
    for (const cv::Rect& other : placed) area += (box & other).area();
    for (size_t k = 0; k < points.size(); ++k) {
      if (k == self) continue;
      const cv::Rect disc(cvRound(points[k].x) - marker_radius, cvRound(points[k].y) - marker_radius,
                          2 * marker_radius + 1, 2 * marker_radius + 1);
      area += (box & disc).area();
    }
    area += box.area() - (box & canvas).area();  // off the canvas counts too
    return area;
  };
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::Point p(cvRound(points[i].x), cvRound(points[i].y));
    const cv::Size z = sizes[i];
    const cv::Rect right(p.x + gap, p.y - gap - z.height / 2, z.width, z.height);
    const cv::Rect left(p.x - gap - z.width, p.y - gap - z.height / 2, z.width, z.height);
    const cv::Rect right_low(p.x + gap, p.y + gap - z.height / 2, z.width, z.height);
    const cv::Rect left_low(p.x - gap - z.width, p.y + gap - z.height / 2, z.width, z.height);
    const cv::Rect above(p.x - z.width / 2, p.y - gap - z.height, z.width, z.height);
    const cv::Rect below(p.x - z.width / 2, p.y + gap, z.width, z.height);
    const std::vector<cv::Rect> candidates =
        side[i] < 0 ? std::vector<cv::Rect>{left, right, above, below, left_low, right_low}
                    : std::vector<cv::Rect>{right, left, above, below, right_low, left_low};
    cv::Rect best = candidates.front();
    long best_overlap = -1;
    for (const cv::Rect& c : candidates) {
      const long o = overlap(c, i);
      if (best_overlap < 0 || o < best_overlap) {
        best = c;
        best_overlap = o;
      }
      if (o == 0) break;
    }
    placed.push_back(best);
  }
  return placed;
}

std::string MarkingOptions::Check() const {
  if (!(grab_radius_px > 0)) return "grab radius must be positive";
  if (!(width_step > 1)) return "width step must be > 1";
  return {};
}

MarkingSession::MarkingSession(int width, int height, int frame, const MarkingOptions& options)
    : width_(width), height_(height), frame_(frame), options_(options) {
  if (width <= 0 || height <= 0)
    ThrowInputError("marking: image size ", width, "x", height, "; expected positive");
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("marking options: ", e);
  current_ = MarkingOrder()[0];
}

const std::array<int, kNumJoints>& MarkingSession::MarkingOrder() {
  static const std::array<int, kNumJoints> order = {
      kHead,     kNeckBase,   kChest,       kPelvis,       kRightShoulder, kRightElbow,
      kRightWrist, kLeftShoulder, kLeftElbow, kLeftWrist,  kRightHip,      kRightKnee,
      kRightAnkle, kLeftHip,   kLeftKnee,    kLeftAnkle};
  return order;
}

void MarkingSession::Load(const InitFile& init) {
  if (init.width != width_ || init.height != height_)
    ThrowInputError("marking: the initialisation is for a ", init.width, "x", init.height,
                    " image but the frame is ", width_, "x", height_);
  for (int j = 0; j < kNumJoints; ++j) joints_[j] = init.joints[j];
  widths_ = init.widths;
  history_.clear();
  current_.reset();
  status_ = "loaded 16 joints: drag any to correct it";
}

bool MarkingSession::Inside(const Eigen::Vector2d& px) const {
  return px.x() >= 0 && px.y() >= 0 && px.x() < width_ && px.y() < height_;
}

void MarkingSession::Advance() {
  current_.reset();
  for (int j : MarkingOrder())
    if (!joints_[j]) {
      current_ = j;
      return;
    }
}

bool MarkingSession::Press(const Eigen::Vector2d& px) {
  if (!Inside(px)) {
    status_ = "that point is outside the image";
    return false;
  }
  // Grab the nearest marked joint within the radius (half of it while a
  // joint is waiting to be placed, so that joints close together can still
  // be placed).
  const bool placing = current_ && !joints_[*current_];
  double best = placing ? 0.5 * options_.grab_radius_px : options_.grab_radius_px;
  std::optional<int> nearest;
  for (int j = 0; j < kNumJoints; ++j)
    if (joints_[j] && (*joints_[j] - px).norm() <= best) {
      best = (*joints_[j] - px).norm();
      nearest = j;
    }
  if (nearest) {
    grabbed_ = nearest;
    history_.push_back({*nearest, joints_[*nearest]});
    status_ = "moving the " + Readable(*nearest);
    return true;
  }
  if (!current_) {
    status_ = "all joints are marked: drag one to move it";
    return false;
  }
  const int j = *current_;
  history_.push_back({j, joints_[j]});
  joints_[j] = px;
  status_ = "marked the " + Readable(j);
  Advance();
  return true;
}

void MarkingSession::Drag(const Eigen::Vector2d& px) {
  if (!grabbed_) return;
  joints_[*grabbed_] = Eigen::Vector2d(std::clamp(px.x(), 0.0, width_ - 1e-6),
                                       std::clamp(px.y(), 0.0, height_ - 1e-6));
}

void MarkingSession::Release() {
  if (grabbed_) status_ = "moved the " + Readable(*grabbed_);
  grabbed_.reset();
}

void MarkingSession::Undo() {
  grabbed_.reset();
  if (history_.empty()) {
    status_ = "nothing to undo";
    return;
  }
  const Change c = history_.back();
  history_.pop_back();
  joints_[c.joint] = c.before;
  status_ = "undid the " + Readable(c.joint);
  if (!c.before) current_ = c.joint;
}

void MarkingSession::Select(int step) {
  const auto& order = MarkingOrder();
  int i = 0;
  if (current_) i = static_cast<int>(std::find(order.begin(), order.end(), *current_) - order.begin());
  i = ((i + step) % kNumJoints + kNumJoints) % kNumJoints;
  current_ = order[i];
  status_ = "the next click places the " + Readable(order[i]);
}

std::optional<double> MarkingSession::Width(int segment) const {
  if (widths_[segment]) return widths_[segment];
  const auto& a = joints_[ParentJointOfSegment(segment)];
  const auto& b = joints_[ChildJoint(segment)];
  if (!a || !b) return std::nullopt;
  return DefaultWidthFractions()[segment] * (*a - *b).norm();
}

void MarkingSession::ScaleWidth(const Eigen::Vector2d& px, double factor) {
  double best = std::numeric_limits<double>::infinity();
  int seg = -1;
  for (int s = 0; s < kNumSegments; ++s) {
    const auto& a = joints_[ParentJointOfSegment(s)];
    const auto& b = joints_[ChildJoint(s)];
    if (!a || !b) continue;
    const double d = (0.5 * (*a + *b) - px).norm();
    if (d < best) {
      best = d;
      seg = s;
    }
  }
  if (seg < 0) {
    status_ = "mark a segment's two joints before changing its width";
    return;
  }
  const double w = std::max(1.0, *Width(seg) * factor);
  widths_[seg] = w;
  std::ostringstream o;
  o << SegmentName(seg) << " width " << std::lround(w) << " px";
  status_ = o.str();
}

bool MarkingSession::Complete() const { return Missing().empty(); }

std::vector<int> MarkingSession::Missing() const {
  std::vector<int> m;
  for (int j : MarkingOrder())
    if (!joints_[j]) m.push_back(j);
  return m;
}

std::string MarkingSession::Instruction() const {
  if (current_ && !joints_[*current_]) {
    std::string s = "Click the " + Readable(*current_);
    if (std::string(JointName(*current_)).find("right") == 0 ||
        std::string(JointName(*current_)).find("left") == 0)
      s += " (the performer's own side)";
    return s + "  (u undo, n/p other joint, Esc cancel)";
  }
  if (Complete()) return "All marked: drag to adjust, [ ] width, r boxes, Enter save, Esc cancel";
  return "Click to move the chosen joint, or drag a marked one   n/p choose  Enter save";
}

InitFile MarkingSession::ToInit() const {
  const std::vector<int> missing = Missing();
  if (!missing.empty()) {
    std::string names;
    for (int j : missing) names += (names.empty() ? "" : ", ") + std::string(JointName(j));
    ThrowInputError("marking: ", missing.size(), " joint(s) not marked yet: ", names);
  }
  InitFile init;
  init.width = width_;
  init.height = height_;
  init.frame = frame_;
  for (int j = 0; j < kNumJoints; ++j) init.joints[j] = *joints_[j];
  init.widths = widths_;
  return init;
}

cv::Mat MarkingSession::Draw(const cv::Mat& frame, double scale, bool rectangles) const {
  MONOCAP_CHECK(frame.type() == CV_8UC3, "marking: frame must be BGR");
  MONOCAP_CHECK(scale > 0, "marking: display scale must be positive");
  cv::Mat scaled;
  if (scale == 1.0) scaled = frame;
  else cv::resize(frame, scaled, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  // The instruction band above the frame, then the frame.
  cv::Mat out(scaled.rows + kBannerHeight, std::max(scaled.cols, 200), CV_8UC3, cv::Scalar(40, 40, 40));
  scaled.copyTo(out(cv::Rect(0, kBannerHeight, scaled.cols, scaled.rows)));
  const int thick = std::max(1, static_cast<int>(std::lround(2 * std::max(1.0, scale))));
  for (int s = 0; s < kNumSegments; ++s) {
    const auto& a = joints_[ParentJointOfSegment(s)];
    const auto& b = joints_[ChildJoint(s)];
    if (!a || !b) continue;
    const cv::Scalar colour = SideColour(ChildJoint(s));
    cv::line(out, ToDisplay(*a, scale), ToDisplay(*b, scale), colour, thick, cv::LINE_AA);
    if (rectangles) {
      const Eigen::Vector2d d = *b - *a;
      const double len = d.norm();
      if (len > 0) {
        const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()) / len * (0.5 * *Width(s));
        const Eigen::Vector2d c[4] = {*a + n, *b + n, *b - n, *a - n};
        std::vector<cv::Point> poly;
        for (const auto& p : c) poly.push_back(ToDisplay(p, scale));
        cv::polylines(out, poly, true, colour, 1, cv::LINE_AA);
      }
    }
  }
  std::vector<int> shown;
  std::vector<cv::Point2f> at;
  std::vector<cv::Size> sizes;
  std::vector<int> sides;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!joints_[j]) continue;
    const cv::Point2f p = ToDisplay(*joints_[j], scale);
    const bool grabbed = grabbed_ && *grabbed_ == j;
    cv::circle(out, p, grabbed ? 7 : 5, cv::Scalar(255, 255, 255), -1, cv::LINE_AA);
    cv::circle(out, p, grabbed ? 7 : 5, SideColour(j), 2, cv::LINE_AA);
    int base = 0;
    const cv::Size ts = cv::getTextSize(ShortLabel(j), cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &base);
    shown.push_back(j);
    at.push_back(p);
    sizes.push_back({ts.width + 2, ts.height + base + 2});
    // Right-side labels to the left of the marker (the performer's right is
    // the viewer's left when facing the camera), left-side ones to the right.
    sides.push_back(JointSide(j) == 1 ? -1 : JointSide(j) == 2 ? 1 : 0);
  }
  // Labels that overlap neither each other nor the markers (the neck base
  // beside the left shoulder, the pelvis beside the left hip).
  const std::vector<cv::Rect> boxes =
      PlaceLabels(at, sizes, sides, cv::Rect(0, kBannerHeight, out.cols, out.rows - kBannerHeight), 7);
  for (size_t k = 0; k < shown.size(); ++k) {
    const cv::Point origin(boxes[k].x + 1, boxes[k].y + boxes[k].height - 1 - 3);
    cv::putText(out, ShortLabel(shown[k]), origin, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(out, ShortLabel(shown[k]), origin, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  // Banner: the instruction and the status.
  cv::putText(out, Instruction(), {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  std::ostringstream st;
  st << (kNumJoints - static_cast<int>(Missing().size())) << "/" << kNumJoints << " marked";
  if (!status_.empty()) st << "  -  " << status_;
  cv::putText(out, st.str(), {8, 37}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(200, 230, 255), 1,
              cv::LINE_AA);
  return out;
}

}  // namespace monocap
