// The marking window (paper §4's graphical initialisation): shows one frame,
// the user clicks the 16 joints (MarkingSession), drags them to adjust,
// and saves. OpenCV highgui (Qt in Debian's build), so it needs a display
// (X11; Xvfb in the tests).
//
// Keys: Enter or s save (when all 16 are marked), Esc or q cancel, u or
// Backspace undo, n / p choose the joint the next click places, [ / ]
// narrower / wider rectangle of the segment under the mouse, r rectangles
// on/off. Closing the window cancels.
//
// Conventions: as marking_session.h; frames larger than
// `max_display_width` x `max_display_height` are shown scaled down, and
// mouse positions are mapped back to frame pixels.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "monocap/marking/marking_session.h"

namespace monocap {

struct MarkingWindowOptions {
  std::string title = "monocap mark";
  int max_display_width = 1600;
  int max_display_height = 1000;
  bool rectangles = true;  // show the appearance model's rectangles
  std::string Check() const;
};

enum class MarkingOutcome { kSaved, kCancelled };

// Runs until the user saves (the session is then complete) or cancels.
// InputError when no display can be opened.
MarkingOutcome RunMarkingWindow(const cv::Mat& frame, MarkingSession* session,
                                const MarkingWindowOptions& options = {});

// The scale at which a frame is shown: 1, or less to fit the limits.
double DisplayScale(int width, int height, const MarkingWindowOptions& options);

}  // namespace monocap
