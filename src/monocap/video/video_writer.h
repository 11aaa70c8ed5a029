// Writing video (overlay.mp4, synth renders) and still images: MPEG-4
// through OpenCV's FFmpeg backend, written to a temporary file and renamed
// when closed, so a run that stops midway leaves no video that looks
// complete. Frames have the size given when opened (another size is an
// InputError), 8-bit BGR, grey or BGRA (converted to BGR). MPEG-4 stores
// even sizes: an odd width or height comes out one pixel smaller.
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

// Writes a BGR (CV_8UC3) or grey image as PNG, atomically
// (io/atomic_file.h); InputError naming the path.
void WritePngAtomically(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace monocap
