// Decoding alone (the baseline tables' "decode-only" figure): frames per
// second of a 640x480 MPEG-4 (mp4v) video this benchmark writes itself, and
// of the pose2sim cam01 video (1080x1920 H.264) when ../shared/data is there.
// The reader is monocap::VideoSource (what the trackers use). OpenCV 4.6's
// FFmpeg backend picks its own decoder threads (CAP_PROP_N_THREADS arrived
// in 4.7), so the benchmark reports the process CPU time beside the wall
// time. Run: build/bench/monocap_bench --benchmark_filter=Decode
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "monocap/video/video_source.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 100;

// A 640x480 mp4v clip of a textured square moving over a textured
// background, written once per process into the temp folder.
const fs::path& SyntheticVideo() {
  static const fs::path path = [] {
    const fs::path p = fs::temp_directory_path() /
                       ("monocap_decode_bench_" + std::to_string(::getpid()) + ".mp4");
    cv::Mat background(480, 640, CV_8UC3), square(160, 160, CV_8UC3);
    cv::RNG rng(3);
    rng.fill(background, cv::RNG::UNIFORM, 0, 256);
    rng.fill(square, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(background, background, cv::Size(), 2.0);
    cv::GaussianBlur(square, square, cv::Size(), 1.0);
    cv::VideoWriter writer(p.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30.0,
                           cv::Size(640, 480));
    if (!writer.isOpened()) return fs::path();
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat frame = background.clone();
      square.copyTo(frame(cv::Rect(40 + 4 * i, 160, 160, 160)));
      writer.write(frame);
    }
    writer.release();
    std::atexit([] { std::error_code ec; fs::remove(SyntheticVideo(), ec); });
    return p;
  }();
  return path;
}

fs::path Cam01() {
  fs::path shared;
  if (const char* env = std::getenv("MONOCAP_SHARED_DATA")) shared = env;
  else shared = fs::path(__FILE__).parent_path().parent_path() / ".." / "shared" / "data";
  const fs::path p = shared / "video" / "pose2sim" / "videos" / "cam01.mp4";
  return fs::exists(p) ? p : fs::path();
}

void Report(benchmark::State& state, long frames, double wall_ms) {
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["wall_ms_per_frame"] = frames > 0 ? wall_ms / frames : 0.0;
}

void BM_DecodeVideoSource(benchmark::State& state, bool real) {
  const fs::path path = real ? Cam01() : SyntheticVideo();
  if (path.empty()) {
    state.SkipWithError(real ? "../shared/data/video/pose2sim absent" : "cannot write mp4v video");
    return;
  }
  long frames = 0;
  double wall_ms = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto video = VideoSource::Open(path);
    VideoFrame frame;
    while (video->Next(&frame)) ++frames;
    benchmark::DoNotOptimize(frame.image.data);
    wall_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                   .count();
  }
  Report(state, frames, wall_ms);
}

// Time = wall clock; CPU = the whole process's CPU time (FFmpeg's decoder
// threads included), so CPU / Time is the number of cores decoding used.
BENCHMARK_CAPTURE(BM_DecodeVideoSource, synthetic_640x480_mp4v, false)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_DecodeVideoSource, pose2sim_cam01_1080x1920_h264, true)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace monocap
