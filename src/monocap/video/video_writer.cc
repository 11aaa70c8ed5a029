// MPEG-4 part 2 ('mp4v') through OpenCV's FFmpeg backend.
//
// The frames go to "<stem>.partial-<pid><ext>" beside the target (for
// "video.mp4": "video.partial-<pid>.mp4"; the extension is kept because
// FFmpeg picks the container from it), renamed over the target by Close().
// The folder must exist. Frames must be the size given at construction;
// grey and BGRA frames are converted to BGR.
#include "monocap/video/video_writer.h"

#include <unistd.h>

#include <cmath>
#include <memory>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "monocap/io/atomic_file.h"
#include "monocap/util/error.h"
#include "monocap/util/live_files.h"

namespace monocap {

namespace fs = std::filesystem;

struct VideoWriter::Impl {
  fs::path target;
  fs::path temporary;
  std::unique_ptr<LiveFile> live;  // removed if a signal ends the run
  cv::Size size;
  cv::VideoWriter writer;
  bool closed = false;
};

VideoWriter::VideoWriter(const fs::path& path, int width, int height, double fps)
    : impl_(std::make_unique<Impl>()) {
  if (path.empty() || !path.has_filename())
    ThrowInputError("cannot write video \"", path.string(), "\": not a file name");
  if (path.extension().empty())
    ThrowInputError("cannot write video ", path.string(),
                    ": the name has no extension; expected e.g. video.mp4");
  if (width <= 0 || height <= 0)
    ThrowInputError("cannot write video ", path.string(), ": frame size ", width, "x", height,
                    " is not positive");
  if (!(std::isfinite(fps) && fps > 0))
    ThrowInputError("cannot write video ", path.string(), ": frame rate ", fps,
                    " is not positive");
  std::error_code ec;
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(folder, ec))
    ThrowInputError("cannot write video ", path.string(), ": folder ", folder.string(),
                    " does not exist");
  if (fs::is_directory(path, ec))
    ThrowInputError("cannot write video ", path.string(), ": it is a folder");

  // A symbolic link's file is written; a device or pipe is refused.
  const fs::path target = ResolveOutputFile(path);
  impl_->target = target;
  // The extension the user gave picks FFmpeg's container (a link
  // out.mp4 -> data has none of its own).
  impl_->temporary = target.parent_path() / (target.stem().string() + ".partial-" +
                                             std::to_string(::getpid()) +
                                             path.extension().string());
  impl_->live = std::make_unique<LiveFile>(impl_->temporary);
  impl_->size = cv::Size(width, height);
  bool opened = false;
  try {
    opened = impl_->writer.open(impl_->temporary.string(), cv::CAP_FFMPEG,
                                cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, impl_->size,
                                true);
  } catch (const cv::Exception&) {
    opened = false;
  }
  if (!opened || !impl_->writer.isOpened()) {
    fs::remove(impl_->temporary, ec);
    ThrowInputError("cannot write video ", path.string(),
                    ": OpenCV's FFmpeg backend could not open an MPEG-4 ('mp4v') writer for ",
                    width, "x", height, " at ", fps, " fps (is the folder writable?)");
  }
}

VideoWriter::~VideoWriter() {
  if (!impl_ || impl_->closed) return;
  try {
    impl_->writer.release();
  } catch (...) {
  }
  std::error_code ec;
  fs::remove(impl_->temporary, ec);
}

void VideoWriter::Write(const cv::Mat& image) {
  MONOCAP_CHECK(!impl_->closed, "Write after Close");
  if (image.size() != impl_->size)
    ThrowInputError("cannot write video ", impl_->target.string(), ": frame ", frames_, " is ",
                    image.cols, "x", image.rows, " pixels but the video is ", impl_->size.width,
                    "x", impl_->size.height);
  cv::Mat bgr = image;
  if (image.depth() != CV_8U) image.convertTo(bgr, CV_8U);
  if (bgr.channels() == 1) cv::cvtColor(bgr, bgr, cv::COLOR_GRAY2BGR);
  else if (bgr.channels() == 4) cv::cvtColor(bgr, bgr, cv::COLOR_BGRA2BGR);
  MONOCAP_CHECK(bgr.type() == CV_8UC3, "unsupported frame type ", image.type());
  impl_->writer.write(bgr);
  ++frames_;
}

void VideoWriter::Close() {
  if (impl_->closed) return;
  impl_->writer.release();
  impl_->closed = true;
  std::error_code ec;
  if (!fs::is_regular_file(impl_->temporary, ec))
    ThrowInputError("cannot write video ", impl_->target.string(), ": the encoder produced no file");
  fs::rename(impl_->temporary, impl_->target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(impl_->temporary, ignored);
    ThrowInputError("cannot write video ", impl_->target.string(), ": renaming ",
                    impl_->temporary.string(), " over it failed: ", ec.message());
  }
}

void WritePngAtomically(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> png;
  if (image.empty() || !cv::imencode(".png", image, png))
    ThrowInputError(path.string(), ": cannot encode the image");
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace monocap
