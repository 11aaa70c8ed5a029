// The progress line of the long-running commands (track, synth, baselines):
// "[=====     ] frame 120/300  95.2 fps  00:02 left" on stderr, redrawn at
// most every 100 ms, and only when stderr is a terminal (logs and pipes get
// nothing).
#pragma once

#include <chrono>

namespace monocap::cli {

class ProgressBar {
 public:
  // `total` frames expected; <= 0 when unknown (no bar, no time left).
  explicit ProgressBar(int total);
  // Draws `done` frames of the total; `force` draws even within 100 ms of
  // the last line (the last update).
  void Update(int done, bool force = false);
  // Ends the line (a newline if anything was drawn); also on destruction,
  // so that an error message starts on a line of its own.
  void Finish();
  ~ProgressBar() { Finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

 private:
  int total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace monocap::cli
