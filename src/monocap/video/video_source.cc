// Video files through OpenCV's FFmpeg backend and folders of numbered images.
//
// Decisions the header leaves open:
// - fps: the container's rate when it gives a positive finite one, else 30
//   (an image folder has no timing; 30 is the project's default rate).
// - Video files: a frame is "undecodable" when grabbing or retrieving it
//   fails while the container says more frames follow (or before any frame
//   was read); it keeps its number and is listed in skipped_frames. Reading
//   ends at the first failure past the container's frame count, or after
//   VideoSourceOptions::max_consecutive_failures failures in a row (those
//   trailing numbers stay listed: the container announced them).
// - Image folders: the frame number is the last run of digits in the file
//   stem ("cam2_frame_0007.png" is frame 7). Image files without a number and
//   files with other extensions are ignored and listed. Two files with the
//   same number are an InputError naming both. Gaps between the smallest and
//   the largest number are listed in missing_numbers (at most
//   kMaxListedGaps of them; the brief report gives the full count).
//   Undecodable images are skipped and listed; there is no limit on them, as
//   each file stands alone.
// - Frames that are not 8-bit BGR (grey, BGRA, 16-bit) are converted.
#include "monocap/video/video_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "monocap/util/error.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

constexpr double kDefaultFps = 30.0;
constexpr size_t kMaxListedGaps = 100000;

std::string SizeText(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

// Any decoded image as CV_8UC3 BGR; empty if it cannot be converted.
cv::Mat ToBgr8(const cv::Mat& image) {
  if (image.empty()) return {};
  cv::Mat eight;
  if (image.depth() == CV_8U) {
    eight = image;
  } else if (image.depth() == CV_16U) {
    image.convertTo(eight, CV_8U, 1.0 / 257.0);
  } else if (image.depth() == CV_32F || image.depth() == CV_64F) {
    image.convertTo(eight, CV_8U, 255.0);
  } else {
    image.convertTo(eight, CV_8U);
  }
  switch (eight.channels()) {
    case 3: return eight;
    case 1: {
      cv::Mat out;
      cv::cvtColor(eight, out, cv::COLOR_GRAY2BGR);
      return out;
    }
    case 4: {
      cv::Mat out;
      cv::cvtColor(eight, out, cv::COLOR_BGRA2BGR);
      return out;
    }
    default: return {};
  }
}

std::string ListInts(const std::vector<int>& values, size_t max_listed = 8) {
  std::ostringstream out;
  for (size_t i = 0; i < values.size() && i < max_listed; ++i) out << (i ? ", " : "") << values[i];
  if (values.size() > max_listed) out << ", ...";
  return out.str();
}

// ---------------------------------------------------------------------------
// Video file.

class VideoFileSource final : public VideoSource {
 public:
  VideoFileSource(const fs::path& path, const VideoSourceOptions& options)
      : path_(path), options_(options) {
    if (!capture_.open(path.string(), cv::CAP_FFMPEG) || !capture_.isOpened())
      ThrowInputError(path.string(),
                      ": cannot be opened as a video (FFmpeg does not recognise it: not a video "
                      "file, a truncated one, or a codec it lacks); expected a video file such "
                      "as .mp4 or .avi, or a folder of numbered images");
    const double fps = capture_.get(cv::CAP_PROP_FPS);
    fps_ = std::isfinite(fps) && fps > 0 && fps < 10000 ? fps : kDefaultFps;
    const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    frame_count_ = std::isfinite(count) && count > 0 && count < 1e9 ? static_cast<int>(count) : -1;
    // Decode the first frame now: its size is the video's.
    VideoFrame first;
    if (!ReadNext(&first))
      ThrowInputError(path.string(), ": no frame could be decoded",
                      report_.skipped_frames.empty()
                          ? std::string(" (the video is empty)")
                          : " (tried " + std::to_string(report_.skipped_frames.size()) +
                                " frames)",
                      "; expected a video with at least one readable frame");
    size_ = first.image.size();
    pending_ = std::move(first);
  }

  bool Next(VideoFrame* frame) override {
    MONOCAP_CHECK(frame != nullptr);
    if (pending_) {
      *frame = std::move(*pending_);
      pending_.reset();
      return true;
    }
    if (!ReadNext(frame)) return false;
    if (frame->image.size() != size_)
      ThrowInputError(path_.string(), ": frame ", frame->index, " is ",
                      SizeText(frame->image.size()), " pixels but the first frame is ",
                      SizeText(size_), "; expected every frame to have the same size");
    return true;
  }

  int width() const override { return size_.width; }
  int height() const override { return size_.height; }
  double fps() const override { return fps_; }
  int frame_count() const override { return frame_count_; }
  const VideoReadReport& report() const override { return report_; }
  std::string source() const override { return path_.string(); }

 private:
  // Reads the next decodable frame, recording the undecodable ones before it.
  bool ReadNext(VideoFrame* frame) {
    if (ended_) return false;
    int consecutive_failures = 0;
    for (;;) {
      const int index = next_index_++;
      cv::Mat raw;
      bool ok = false;
      try {
        ok = capture_.grab() && capture_.retrieve(raw);
      } catch (const cv::Exception&) {
        ok = false;
      }
      cv::Mat bgr = ok ? ToBgr8(raw) : cv::Mat();
      if (!bgr.empty()) {
        frame->index = index;
        frame->image = std::move(bgr);
        return true;
      }
      // A failure: the end of the stream, or a frame that cannot be decoded.
      const bool announced = frame_count_ > 0 && index < frame_count_;
      if (!announced) {
        ended_ = true;
        return false;
      }
      report_.skipped_frames.push_back(index);
      if (++consecutive_failures >= options_.max_consecutive_failures) {
        ended_ = true;
        return false;
      }
    }
  }

  fs::path path_;
  VideoSourceOptions options_;
  cv::VideoCapture capture_;
  cv::Size size_;
  double fps_ = kDefaultFps;
  int frame_count_ = -1;
  int next_index_ = 0;
  bool ended_ = false;
  std::optional<VideoFrame> pending_;
  VideoReadReport report_;
};

// ---------------------------------------------------------------------------
// Image folder.

bool IsImageExtension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const char* const kImageExtensions[] = {".png", ".jpg",  ".jpeg", ".bmp", ".tif",
                                                 ".tiff", ".webp", ".ppm",  ".pgm", ".pnm",
                                                 ".pbm", ".jp2",  ".exr",  ".hdr", ".pxm"};
  for (const char* e : kImageExtensions)
    if (ext == e) return true;
  return false;
}

// The last run of digits in the stem; nullopt if there is none. InputError
// when the number does not fit a frame number.
std::optional<int> NumberInName(const fs::path& file) {
  const std::string stem = file.stem().string();
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  if (end == 0) return std::nullopt;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  const std::string digits = stem.substr(begin, end - begin);
  // Leading zeros are padding; anything beyond 9 significant digits is too large.
  const size_t first = digits.find_first_not_of('0');
  if (first == std::string::npos) return 0;
  if (digits.size() - first > 9)
    ThrowInputError(file.string(), ": the frame number ", digits,
                    " in the file name is too large; expected at most 999999999");
  return std::stoi(digits.substr(first));
}

class ImageFolderSource final : public VideoSource {
 public:
  ImageFolderSource(const fs::path& folder, const VideoSourceOptions& options)
      : folder_(folder) {
    (void)options;
    std::error_code ec;
    std::map<int, fs::path> by_number;
    std::vector<std::string> ignored;
    fs::directory_iterator it(folder, ec), end;
    if (ec) ThrowInputError(folder.string(), ": cannot list the folder: ", ec.message());
    for (; it != end; it.increment(ec)) {
      if (ec) ThrowInputError(folder.string(), ": cannot list the folder: ", ec.message());
      const fs::path p = it->path();
      std::error_code type_ec;
      if (!it->is_regular_file(type_ec)) {
        if (!it->is_directory(type_ec)) ignored.push_back(p.filename().string());
        continue;
      }
      const std::optional<int> number =
          IsImageExtension(p.extension().string()) ? NumberInName(p) : std::nullopt;
      if (!number) {
        ignored.push_back(p.filename().string());
        continue;
      }
      const auto [pos, inserted] = by_number.emplace(*number, p);
      if (!inserted) {
        // Name both in a stable order.
        fs::path a = pos->second, b = p;
        if (b.filename() < a.filename()) std::swap(a, b);
        ThrowInputError(folder.string(), ": ", a.filename().string(), " and ",
                        b.filename().string(), " both carry frame number ", *number,
                        "; expected one image per frame number");
      }
    }
    std::sort(ignored.begin(), ignored.end());
    report_.ignored_files = std::move(ignored);
    if (by_number.empty())
      ThrowInputError(folder.string(),
                      ": the folder holds no numbered images (e.g. frame_0001.png, 12.jpg)",
                      report_.ignored_files.empty()
                          ? std::string(", it is empty")
                          : ", only " + std::to_string(report_.ignored_files.size()) +
                                " other files",
                      "; expected a video file or a folder of numbered images");
    int previous = -1;
    for (const auto& [number, path] : by_number) {
      if (previous >= 0) {
        for (long long gap = static_cast<long long>(previous) + 1; gap < number; ++gap) {
          if (report_.missing_numbers.size() < kMaxListedGaps)
            report_.missing_numbers.push_back(static_cast<int>(gap));
        }
      }
      previous = number;
      files_.emplace_back(number, path);
    }
    // Decode the first readable image now: its size is the sequence's.
    VideoFrame first;
    if (!ReadNext(&first))
      ThrowInputError(folder.string(), ": none of its ", files_.size(),
                      " images could be decoded (first: ", files_.front().second.filename().string(),
                      "); expected readable images");
    size_ = first.image.size();
    pending_ = std::move(first);
    first_file_ = files_[first_decoded_].second.filename().string();
  }

  bool Next(VideoFrame* frame) override {
    MONOCAP_CHECK(frame != nullptr);
    if (pending_) {
      *frame = std::move(*pending_);
      pending_.reset();
      return true;
    }
    if (!ReadNext(frame)) return false;
    if (frame->image.size() != size_)
      ThrowInputError(files_[next_ - 1].second.string(), ": frame ", frame->index, " is ",
                      SizeText(frame->image.size()), " pixels but the first frame (",
                      first_file_, ") is ", SizeText(size_),
                      "; expected every image to have the same size");
    return true;
  }

  int width() const override { return size_.width; }
  int height() const override { return size_.height; }
  double fps() const override { return kDefaultFps; }
  int frame_count() const override { return static_cast<int>(files_.size()); }
  const VideoReadReport& report() const override { return report_; }
  std::string source() const override { return folder_.string(); }

 private:
  bool ReadNext(VideoFrame* frame) {
    while (next_ < files_.size()) {
      const auto& [number, path] = files_[next_];
      ++next_;
      cv::Mat image;
      try {
        image = ToBgr8(cv::imread(path.string(), cv::IMREAD_COLOR));
      } catch (const cv::Exception&) {
        image.release();
      }
      if (image.empty()) {
        report_.skipped_frames.push_back(number);
        continue;
      }
      if (first_decoded_ == kNone) first_decoded_ = next_ - 1;
      frame->index = number;
      frame->image = std::move(image);
      return true;
    }
    return false;
  }

  static constexpr size_t kNone = static_cast<size_t>(-1);
  fs::path folder_;
  std::vector<std::pair<int, fs::path>> files_;  // sorted by number
  size_t next_ = 0;
  size_t first_decoded_ = kNone;
  std::string first_file_;
  cv::Size size_;
  std::optional<VideoFrame> pending_;
  VideoReadReport report_;
};

}  // namespace

std::string VideoSourceOptions::Check() const {
  if (max_consecutive_failures < 1) return "max_consecutive_failures must be at least 1";
  return {};
}

std::string VideoReadReport::BriefReport() const {
  std::vector<std::string> parts;
  if (!skipped_frames.empty())
    parts.push_back(std::to_string(skipped_frames.size()) + " undecodable frame" +
                    (skipped_frames.size() == 1 ? "" : "s") + " skipped (" +
                    ListInts(skipped_frames) + ")");
  if (!missing_numbers.empty())
    parts.push_back(std::to_string(missing_numbers.size()) +
                    (missing_numbers.size() >= kMaxListedGaps ? "+" : "") + " frame number" +
                    (missing_numbers.size() == 1 ? "" : "s") + " missing (" +
                    ListInts(missing_numbers) + ")");
  if (!ignored_files.empty()) {
    std::string names;
    for (size_t i = 0; i < ignored_files.size() && i < 5; ++i)
      names += (i ? ", " : "") + ignored_files[i];
    if (ignored_files.size() > 5) names += ", ...";
    parts.push_back(std::to_string(ignored_files.size()) + " non-image file" +
                    (ignored_files.size() == 1 ? "" : "s") + " ignored (" + names + ")");
  }
  if (parts.empty()) return "every frame read";
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? "; " : "") + parts[i];
  return out;
}

std::unique_ptr<VideoSource> VideoSource::Open(const fs::path& path,
                                               const VideoSourceOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("video options: ", e);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    ThrowInputError(path.string(), ": ", ec.message(),
                    "; expected a video file or a folder of numbered images");
  if (ec || !fs::exists(status))
    ThrowInputError(path.string(),
                    ": no such file or folder; expected a video file or a folder of numbered "
                    "images");
  if (fs::is_directory(status)) return std::make_unique<ImageFolderSource>(path, options);
  if (!fs::is_regular_file(status))
    ThrowInputError(path.string(), ": not a regular file; expected a video file or a folder of "
                                   "numbered images");
  const auto size = fs::file_size(path, ec);
  if (ec) ThrowInputError(path.string(), ": cannot be read: ", ec.message());
  if (size == 0)
    ThrowInputError(path.string(), ": the file is empty (0 bytes); expected a video file");
  return std::make_unique<VideoFileSource>(path, options);
}

}  // namespace monocap
