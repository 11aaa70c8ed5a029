// A sequence of 2D joint positions, the input to lifting.
//
// Conventions: pixels, origin top-left, x right, y down; joints indexed as in
// skeleton.h. A joint may be absent in a frame (std::nullopt). `index` is the
// frame number in the source video (frames may be sparse).
#pragma once

#include <string>
#include <vector>

#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct KeypointFrame {
  int index = 0;
  Keypoints2D joints;
};

struct KeypointSequence {
  int width = 0;    // image size in pixels
  int height = 0;
  double fps = 30.0;
  std::string source;  // file or folder it was read from (for messages)
  std::vector<KeypointFrame> frames;
};

}  // namespace monocap
