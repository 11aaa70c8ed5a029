// Writing video (overlay.mp4, synth renders): MPEG-4 through OpenCV's FFmpeg
// backend, written to a temporary file and renamed when closed, so a run
// that stops midway leaves no video that looks complete.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace monocap {

class VideoWriter {
 public:
  // InputError naming the path if it cannot be opened.
  VideoWriter(const std::filesystem::path& path, int width, int height, double fps);
  ~VideoWriter();  // without Close(): the temporary file is removed
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  void Write(const cv::Mat& bgr);
  // Finishes the file and renames it into place.
  void Close();
  int frames_written() const { return frames_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int frames_ = 0;
};

}  // namespace monocap
