#include "monocap/baselines/point_trackers.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <time.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "monocap/eval/pose2sim.h"
#include "monocap/io/poses_io.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double CpuMs(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}
double ThreadCpuMs() { return CpuMs(CLOCK_THREAD_CPUTIME_ID); }
double ProcessCpuMs() { return CpuMs(CLOCK_PROCESS_CPUTIME_ID); }

bool Inside(const Eigen::Vector2d& p, const cv::Size& size) {
  return p.allFinite() && p.x() >= 0 && p.y() >= 0 && p.x() <= size.width - 1 &&
         p.y() <= size.height - 1;
}

void ToGrey(const cv::Mat& frame, cv::Mat* grey) {
  if (frame.channels() == 1) frame.copyTo(*grey);
  else cv::cvtColor(frame, *grey, cv::COLOR_BGR2GRAY);
}

// The marked joints as the trackers start from them: a joint on the image's
// far edge (x = width, which an initialisation file may hold) is moved onto
// its last pixel; one farther out, or not finite, is an InputError.
ImagePoints InsideFrame(const ImagePoints& joints, const cv::Size& size) {
  ImagePoints inside = joints;
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d& p = joints[j];
    // (1 px of slack: the edge itself, and the rounding of a resized frame.)
    if (!(p.allFinite() && p.x() >= 0 && p.y() >= 0 && p.x() <= size.width + 1 &&
          p.y() <= size.height + 1))
      ThrowInputError("baseline init: joint ", JointName(j), " at (", p.x(), ", ", p.y(),
                      ") is outside the ", size.width, "x", size.height, " frame");
    inside[j] = p.cwiseMin(Eigen::Vector2d(size.width - 1, size.height - 1));
  }
  return inside;
}

// ---------------------------------------------------------------------------
// CSRT / KCF: one box tracker per joint.

class BoxTrackers : public JointTracker {
 public:
  BoxTrackers(BaselineMethod method, const BaselineOptions& options)
      : method_(method), options_(options) {}

  void Init(const cv::Mat& frame, const ImagePoints& marked) override {
    const ImagePoints joints = InsideFrame(marked, frame.size());
    const double height = PersonHeightPx(joints);
    int side = std::max(options_.min_box_px,
                        static_cast<int>(std::lround(options_.box_fraction * height)));
    side = std::min({side, frame.cols, frame.rows});
    last_ = joints;
    for (int j = 0; j < kNumJoints; ++j) {
      int x = static_cast<int>(std::lround(joints[j].x() - 0.5 * side));
      int y = static_cast<int>(std::lround(joints[j].y() - 0.5 * side));
      x = std::clamp(x, 0, frame.cols - side);
      y = std::clamp(y, 0, frame.rows - side);
      const cv::Rect box(x, y, side, side);
      offset_[j] = joints[j] - Centre(box);
      trackers_[j] = Make();
      trackers_[j]->init(frame, box);
    }
  }

  ImagePoints Update(const cv::Mat& frame, JointFlags* lost) override {
    for (int j = 0; j < kNumJoints; ++j) {
      cv::Rect box;
      const bool ok = trackers_[j]->update(frame, box);
      const Eigen::Vector2d p = Centre(box) + offset_[j];
      const bool good = ok && box.area() > 0 && Inside(p, frame.size());
      if (good) last_[j] = p;
      if (lost) (*lost)[j] = !good;
    }
    return last_;
  }

 private:
  static Eigen::Vector2d Centre(const cv::Rect& box) {
    return {box.x + 0.5 * box.width - 0.5, box.y + 0.5 * box.height - 0.5};
  }

  cv::Ptr<cv::Tracker> Make() const {
    if (method_ == BaselineMethod::kCsrt) return cv::TrackerCSRT::create();
    cv::TrackerKCF::Params params;
    params.detect_thresh = 0.0f;
    return cv::TrackerKCF::create(params);
  }

  BaselineMethod method_;
  BaselineOptions options_;
  std::array<cv::Ptr<cv::Tracker>, kNumJoints> trackers_;
  std::array<Eigen::Vector2d, kNumJoints> offset_;
  ImagePoints last_;
};

// ---------------------------------------------------------------------------
// Pyramidal Lucas-Kanade.

class LucasKanade : public JointTracker {
 public:
  explicit LucasKanade(const BaselineOptions& options) : options_(options) {}

  void Init(const cv::Mat& frame, const ImagePoints& marked) override {
    const ImagePoints joints = InsideFrame(marked, frame.size());
    ToGrey(frame, &prev_);
    last_ = joints;
  }

  ImagePoints Update(const cv::Mat& frame, JointFlags* lost) override {
    ToGrey(frame, &grey_);
    std::vector<cv::Point2f> from, to;
    for (const auto& p : last_) from.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    std::vector<uchar> status;
    std::vector<float> error;
    cv::calcOpticalFlowPyrLK(
        prev_, grey_, from, to, status, error, cv::Size(options_.lk_window_px, options_.lk_window_px),
        options_.lk_levels - 1,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options_.lk_iterations,
                         options_.lk_epsilon));
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector2d p(to[j].x, to[j].y);
      const bool good = status[j] != 0 && Inside(p, frame.size());
      if (good) last_[j] = p;
      if (lost) (*lost)[j] = !good;
    }
    std::swap(prev_, grey_);
    return last_;
  }

 private:
  BaselineOptions options_;
  cv::Mat prev_, grey_;
  ImagePoints last_;
};

// ---------------------------------------------------------------------------
// DIS dense flow, sampled at the joints.

class DisFlow : public JointTracker {
 public:
  explicit DisFlow(const BaselineOptions& options) {
    int preset = cv::DISOpticalFlow::PRESET_MEDIUM;
    if (options.dis_preset == "fast") preset = cv::DISOpticalFlow::PRESET_FAST;
    else if (options.dis_preset == "ultrafast") preset = cv::DISOpticalFlow::PRESET_ULTRAFAST;
    dis_ = cv::DISOpticalFlow::create(preset);
  }

  void Init(const cv::Mat& frame, const ImagePoints& marked) override {
    const ImagePoints joints = InsideFrame(marked, frame.size());
    ToGrey(frame, &prev_);
    last_ = joints;
  }

  ImagePoints Update(const cv::Mat& frame, JointFlags* lost) override {
    ToGrey(frame, &grey_);
    dis_->calc(prev_, grey_, flow_);
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector2d p = last_[j] + Sample(last_[j]);
      const bool good = Inside(p, frame.size());
      if (good) last_[j] = p;
      if (lost) (*lost)[j] = !good;
    }
    std::swap(prev_, grey_);
    return last_;
  }

 private:
  // Bilinear sample of the flow at p (clamped to the image).
  Eigen::Vector2d Sample(const Eigen::Vector2d& p) const {
    const double x = std::clamp(p.x(), 0.0, flow_.cols - 1.0);
    const double y = std::clamp(p.y(), 0.0, flow_.rows - 1.0);
    const int x0 = std::min(static_cast<int>(x), flow_.cols - 2 < 0 ? 0 : flow_.cols - 2);
    const int y0 = std::min(static_cast<int>(y), flow_.rows - 2 < 0 ? 0 : flow_.rows - 2);
    const int x1 = std::min(x0 + 1, flow_.cols - 1), y1 = std::min(y0 + 1, flow_.rows - 1);
    const double ax = x - x0, ay = y - y0;
    auto at = [&](int yy, int xx) {
      const cv::Vec2f v = flow_.at<cv::Vec2f>(yy, xx);
      return Eigen::Vector2d(v[0], v[1]);
    };
    return (1 - ay) * ((1 - ax) * at(y0, x0) + ax * at(y0, x1)) +
           ay * ((1 - ax) * at(y1, x0) + ax * at(y1, x1));
  }

  cv::Ptr<cv::DISOpticalFlow> dis_;
  cv::Mat prev_, grey_, flow_;
  ImagePoints last_;
};

// ---------------------------------------------------------------------------

class StandStill : public JointTracker {
 public:
  void Init(const cv::Mat& frame, const ImagePoints& marked) override {
    const ImagePoints joints = InsideFrame(marked, frame.size());
    joints_ = joints;
  }
  ImagePoints Update(const cv::Mat&, JointFlags* lost) override {
    if (lost) lost->fill(false);
    return joints_;
  }

 private:
  ImagePoints joints_;
};

}  // namespace

std::string BaselineName(BaselineMethod method) {
  switch (method) {
    case BaselineMethod::kCsrt: return "csrt";
    case BaselineMethod::kKcf: return "kcf";
    case BaselineMethod::kLucasKanade: return "lk";
    case BaselineMethod::kDis: return "dis";
    case BaselineMethod::kStill: return "still";
  }
  return "?";
}

const std::vector<BaselineMethod>& AllBaselines() {
  static const std::vector<BaselineMethod> all = {BaselineMethod::kCsrt, BaselineMethod::kKcf,
                                                  BaselineMethod::kLucasKanade,
                                                  BaselineMethod::kDis, BaselineMethod::kStill};
  return all;
}

BaselineMethod BaselineFromName(const std::string& name) {
  for (BaselineMethod m : AllBaselines())
    if (BaselineName(m) == name) return m;
  ThrowInputError("unknown baseline method \"", name, "\"; expected csrt, kcf, lk, dis or still");
}

std::vector<BaselineMethod> ParseBaselineList(const std::string& text) {
  std::vector<BaselineMethod> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) continue;
    const BaselineMethod m = BaselineFromName(item);
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  if (out.empty()) ThrowInputError("no baseline method in \"", text, "\"");
  return out;
}

std::string BaselineOptions::Check() const {
  if (!(box_fraction > 0 && box_fraction <= 1)) return "box_fraction must be in (0, 1]";
  if (min_box_px < 4) return "min_box_px must be at least 4";
  if (lk_window_px < 5 || lk_window_px > 255 || lk_window_px % 2 == 0)
    return "lk_window_px must be odd and within 5..255";
  if (lk_levels < 1 || lk_levels > 8) return "lk_levels must be in 1..8";
  if (lk_iterations < 1) return "lk_iterations must be positive";
  if (!(lk_epsilon > 0)) return "lk_epsilon must be positive";
  if (dis_preset != "medium" && dis_preset != "fast" && dis_preset != "ultrafast")
    return "dis_preset must be medium, fast or ultrafast, got \"" + dis_preset + "\"";
  return "";
}

std::unique_ptr<JointTracker> MakeJointTracker(BaselineMethod method,
                                               const BaselineOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("baselines: ", e);
  switch (method) {
    case BaselineMethod::kCsrt:
    case BaselineMethod::kKcf: return std::make_unique<BoxTrackers>(method, options);
    case BaselineMethod::kLucasKanade: return std::make_unique<LucasKanade>(options);
    case BaselineMethod::kDis: return std::make_unique<DisFlow>(options);
    case BaselineMethod::kStill: return std::make_unique<StandStill>();
  }
  MONOCAP_CHECK(false, "unknown method");
}

std::string BaselineRunOptions::Check() const {
  if (methods.empty()) return "no methods";
  if (!(scale > 0 && scale <= 4)) return "scale must be in (0, 4]";
  if (max_frames == 0 || max_frames < -1) return "max_frames must be positive or -1";
  return trackers.Check();
}

BaselineRunResult RunBaselines(VideoSource& video, const InitFile& init,
                               const BaselineRunOptions& options,
                               const std::function<void(int done, int total)>& progress) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("baselines: ", e);
  BaselineRunResult out;
  out.width = video.width();
  out.height = video.height();
  if (init.width != out.width || init.height != out.height)
    ThrowInputError(video.source(), ": init file is for ", init.width, "x", init.height,
                    " but the video is ", out.width, "x", out.height);
  std::vector<std::unique_ptr<JointTracker>> trackers;
  for (BaselineMethod m : options.methods) {
    trackers.push_back(MakeJointTracker(m, options.trackers));
    BaselineTrack t;
    t.name = BaselineName(m);
    out.tracks.push_back(std::move(t));
  }
  const bool resize = options.scale != 1.0;
  ImagePoints init_joints = init.joints;
  for (auto& p : init_joints) p = (p.array() + 0.5) * options.scale - 0.5;

  double decode_ms = 0, decode_cpu_ms = 0, resize_ms = 0;
  int decoded = 0;
  std::vector<double> update_ms(trackers.size(), 0.0), update_cpu_ms(trackers.size(), 0.0);
  VideoFrame frame;
  cv::Mat small;
  bool started = false;
  while (options.max_frames < 0 || out.frames < options.max_frames) {
    const auto t0 = Clock::now();
    const double c0 = ProcessCpuMs();
    const bool ok = video.Next(&frame);
    if (!ok) break;
    decode_ms += MsSince(t0);
    decode_cpu_ms += ProcessCpuMs() - c0;
    ++decoded;
    if (frame.index < init.frame) continue;
    if (!started && frame.index != init.frame)
      ThrowInputError(video.source(), ": init frame ", init.frame, " is missing (next frame is ",
                      frame.index, ")");
    const cv::Mat* image = &frame.image;
    if (resize) {
      const auto t1 = Clock::now();
      cv::resize(frame.image, small, cv::Size(), options.scale, options.scale, cv::INTER_AREA);
      resize_ms += MsSince(t1);
      image = &small;
    }
    out.tracked_width = image->cols;
    out.tracked_height = image->rows;
    for (size_t m = 0; m < trackers.size(); ++m) {
      BaselineTrack& track = out.tracks[m];
      ImagePoints points;
      JointFlags lost{};
      const auto t2 = Clock::now();
      const double c2 = ThreadCpuMs();
      if (!started) {
        trackers[m]->Init(*image, init_joints);
        track.init_ms = MsSince(t2);
        points = init_joints;
      } else {
        points = trackers[m]->Update(*image, &lost);
        update_ms[m] += MsSince(t2);
        update_cpu_ms[m] += ThreadCpuMs() - c2;
      }
      for (auto& p : points) p = (p.array() + 0.5) / options.scale - 0.5;
      track.frame_indices.push_back(frame.index);
      track.points.push_back(points);
      track.lost.push_back(lost);
    }
    started = true;
    ++out.frames;
    if (progress) {
      int total = video.frame_count() > 0 ? video.frame_count() - init.frame : -1;
      if (options.max_frames >= 0) total = total > 0 ? std::min(total, options.max_frames) : options.max_frames;
      progress(out.frames, total);
    }
  }
  if (!started)
    ThrowInputError(video.source(), ": the video ends before the init frame ", init.frame);
  for (size_t m = 0; m < trackers.size(); ++m) {
    out.tracks[m].ms_per_frame = out.frames > 1 ? update_ms[m] / (out.frames - 1) : 0.0;
    out.tracks[m].cpu_ms_per_frame = out.frames > 1 ? update_cpu_ms[m] / (out.frames - 1) : 0.0;
  }
  out.decode_ms_per_frame = decoded > 0 ? decode_ms / decoded : 0.0;
  out.decode_cpu_ms_per_frame = decoded > 0 ? decode_cpu_ms / decoded : 0.0;
  out.resize_ms_per_frame = out.frames > 0 ? resize_ms / out.frames : 0.0;
  return out;
}

void WriteImageOnlyPoses(const std::filesystem::path& path, const BaselineTrack& track, int width,
                         int height, double fps, const std::string& source,
                         const nlohmann::json& extra) {
  LiftResult result;
  for (size_t i = 0; i < track.points.size(); ++i) {
    LiftedFrame f;
    f.index = track.frame_indices[i];
    for (int j = 0; j < kNumJoints; ++j) {
      JointEstimate& e = f.joints[j];
      e.valid = true;
      e.image = track.points[i][j];
      e.rule = track.lost[i][j] ? "lost" : "tracked";
    }
    result.frames.push_back(f);
  }
  result.summary.frames = static_cast<int>(result.frames.size());
  PosesMetadata meta;
  meta.source = source;
  meta.camera.width = width;
  meta.camera.height = height;
  meta.camera.cx = 0.5 * width;
  meta.camera.cy = 0.5 * height;
  meta.camera.k = 0.0;
  meta.projection_model = "none";
  meta.sign_policy = "none";
  meta.root_scale_mode = "none";
  meta.fps = fps;
  meta.extra = {{"image_only", true},
                {"method", track.name},
                {"ms_per_frame", track.ms_per_frame},
                {"cpu_ms_per_frame", track.cpu_ms_per_frame},
                {"init_ms", track.init_ms}};
  if (extra.is_object()) meta.extra.update(extra, /*merge_objects=*/true);
  WritePosesJson(path, result, meta);
}

}  // namespace monocap
