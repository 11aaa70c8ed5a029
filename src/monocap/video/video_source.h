// Reading video: any file OpenCV's FFmpeg backend reads, or a folder of
// numbered images (frame_0001.png, 12.jpg, ...), frame by frame, so memory
// does not grow with the video's length.
//
// Conventions: frames are 8-bit BGR (cv::Mat CV_8UC3), numbered from 0 in
// the order read (for an image folder: the number in the file name, so gaps
// in numbering stay visible). Faults are reported, never crashed on:
// - a file that cannot be opened, or is not a video: InputError naming it;
// - a frame that cannot be decoded mid-stream: skipped, its number recorded
//   in VideoReadReport::skipped_frames (reading goes on);
// - a frame whose size differs from the first: InputError naming the frame
//   and both sizes;
// - an image folder: files that are not images are ignored (listed in the
//   report), gaps in numbering are recorded.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace monocap {

struct VideoFrame {
  int index = 0;      // frame number (see above)
  cv::Mat image;      // CV_8UC3, BGR
};

struct VideoReadReport {
  std::vector<int> skipped_frames;          // could not be decoded
  std::vector<int> missing_numbers;         // image folder: gaps in numbering
  std::vector<std::string> ignored_files;   // image folder: not images
  std::string BriefReport() const;
};

struct VideoSourceOptions {
  // Stop after this many consecutive undecodable frames (a truncated file).
  int max_consecutive_failures = 30;
  std::string Check() const;
};

class VideoSource {
 public:
  virtual ~VideoSource() = default;
  // Opens a video file or an image folder; InputError if it cannot.
  static std::unique_ptr<VideoSource> Open(const std::filesystem::path& path,
                                           const VideoSourceOptions& options = {});
  // The next frame; false at the end.
  virtual bool Next(VideoFrame* frame) = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual double fps() const = 0;
  // Number of frames if known (container metadata or folder size), else -1.
  virtual int frame_count() const = 0;
  virtual const VideoReadReport& report() const = 0;
  virtual std::string source() const = 0;
};

}  // namespace monocap
