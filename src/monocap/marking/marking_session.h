// The graphical initialisation (paper §4): the user marks the 16 joints on
// one frame of the video; the result is the tracking initialisation file
// (io/init_io.h). This header is the window's state and drawing, free of
// any window system, so that it is tested without a display; the window
// itself is marking_window.h.
//
// Conventions: pixel coordinates of the frame (x right, y down, origin at
// the top-left pixel's corner as everywhere in monocap); "right" and "left"
// are the performer's own (a performer facing the camera has the right
// side on the viewer's left). Joints are marked in MarkingOrder(); widths
// are the appearance model's rectangle widths in pixels (optional; the
// defaults are DefaultWidthFractions() of each segment's image length).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "monocap/io/init_io.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

// Where to draw labels beside points: each label's box (top-left corner and
// size, display pixels), chosen among places around its point — beside it
// on the preferred side (`side` -1 left, +1 right, 0 either, right first),
// then on the other side, above, below — as the first that overlaps no box
// already placed, no other point's marker (a disc of `marker_radius`) and
// stays on `canvas`; when none does, the place of least overlap. Labels are
// placed in the order given.
std::vector<cv::Rect> PlaceLabels(const std::vector<cv::Point2f>& points,
                                  const std::vector<cv::Size>& sizes, const std::vector<int>& side,
                                  const cv::Rect& canvas, int marker_radius);

struct MarkingOptions {
  double grab_radius_px = 12.0;  // a press this near a marked joint moves it
  double width_step = 1.1;       // factor per '[' / ']' key
  std::string Check() const;
};

class MarkingSession {
 public:
  // Draw() puts a band of this many pixels with the instructions above the
  // frame.
  static constexpr int kBannerHeight = 44;

  // InputError for a non-positive image size or invalid options.
  MarkingSession(int width, int height, int frame, const MarkingOptions& options = {});

  // Head and trunk first, then the right arm, left arm, right leg, left leg.
  static const std::array<int, kNumJoints>& MarkingOrder();

  // Starts from an existing file (every joint placed, its widths kept), e.g.
  // an automatic initialisation to correct. InputError when its image size
  // differs from this frame's.
  void Load(const InitFile& init);

  // Mouse, in frame pixels. A press near a marked joint grabs it (a drag
  // moves it); elsewhere it places the current joint and moves on to the
  // next unmarked one. Presses outside the image are ignored (returns false).
  bool Press(const Eigen::Vector2d& px);
  void Drag(const Eigen::Vector2d& px);
  void Release();
  // Undoes the last placement or move.
  void Undo();
  // Chooses the joint the next press places (step +1 / -1 in MarkingOrder).
  void Select(int step);
  // Scales the width of the segment whose middle is nearest `px`.
  void ScaleWidth(const Eigen::Vector2d& px, double factor);
  void StepWidth(const Eigen::Vector2d& px, bool wider) {
    ScaleWidth(px, wider ? options_.width_step : 1.0 / options_.width_step);
  }

  bool Complete() const;
  std::vector<int> Missing() const;
  // The joint the next press places; none when complete.
  std::optional<int> Current() const { return current_; }
  const std::array<std::optional<Eigen::Vector2d>, kNumJoints>& joints() const { return joints_; }
  // The width in pixels a segment is drawn with (set, or the default).
  std::optional<double> Width(int segment) const;
  // One line telling the user what to do next.
  std::string Instruction() const;
  const std::string& status() const { return status_; }

  // The initialisation file; InputError naming the joints still missing.
  InitFile ToInit() const;

  // The frame scaled by `display_scale` (the window shows frames larger
  // than the screen smaller), below a band of kBannerHeight pixels with the
  // instruction and the status, with the marked joints, the skeleton and
  // the rectangles (`rectangles`) drawn on it. BGR, CV_8UC3.
  cv::Mat Draw(const cv::Mat& frame, double display_scale, bool rectangles) const;

 private:
  struct Change {
    int joint;
    std::optional<Eigen::Vector2d> before;
  };
  void Advance();
  bool Inside(const Eigen::Vector2d& px) const;

  int width_, height_, frame_;
  MarkingOptions options_;
  std::array<std::optional<Eigen::Vector2d>, kNumJoints> joints_;
  std::array<std::optional<double>, kNumSegments> widths_;
  std::optional<int> current_;
  std::optional<int> grabbed_;
  std::vector<Change> history_;
  std::string status_;
};

}  // namespace monocap
