// Tracking throughput: frames per second at 640x480 on one core, decoding
// excluded (the frames are drawn in memory beforehand: a textured stick
// figure moving its arms and legs, tracking/stick_figure.h), for the fast
// two-stage search (the default) and the exhaustive search (every grid
// point, every model pixel), with both matchers. Each run also reports its
// accuracy: the mean and maximum image error of elbows, wrists, knees and
// ankles (px), so that speed and accuracy are read together.
// Run: build/bench/monocap_bench --benchmark_filter=Track --benchmark_min_time=2
// Reduce variance: an idle machine, `taskset -c 0`, the Release build.
#include <cmath>
#include <numbers>

#include <benchmark/benchmark.h>

#include "monocap/tracking/stick_figure.h"
#include "monocap/tracking/tracker.h"

namespace monocap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// 61 frames: arms swinging and bending, a knee lifting, the body drifting
// sideways; every limb moves 1-4 px per frame.
const StickFigureSequence& Sequence() {
  static const StickFigureSequence seq = [] {
    std::vector<Eigen::Vector3d> pelvis;
    std::vector<SegmentAngles> angles;
    for (int f = 0; f <= 60; ++f) {
      SegmentAngles a{};
      const double t = f / 60.0;
      a[kRightUpperArm].alpha = (-20 - 40 * t) * kDeg;
      a[kRightLowerArm].alpha = (-50 * t) * kDeg;
      a[kLeftUpperArm].alpha = (20 + 30 * std::sin(std::numbers::pi * t)) * kDeg;
      a[kLeftLowerArm].alpha = (60 * t) * kDeg;
      a[kLeftLowerArm].gamma = (35 * t) * kDeg;
      a[kRightThigh].alpha = -6 * kDeg;
      a[kLeftThigh].alpha = (6 + 10 * t) * kDeg;
      a[kLeftThigh].gamma = (-30 * t) * kDeg;
      a[kLeftLeg].gamma = (40 * t) * kDeg;
      pelvis.push_back(Eigen::Vector3d(0.25 * t, 0.04, 3.5));
      angles.push_back(a);
    }
    return MakeStickFigureSequence(pelvis, angles, Skeleton().WithHeightMetres(1.75),
                                   Camera::FromFocalPx(640, 480, 850));
  }();
  return seq;
}

void BM_Track(benchmark::State& state, TrackerOptions options) {
  const StickFigureSequence& seq = Sequence();
  const int frames = static_cast<int>(seq.frames.size()) - 1;
  double err_sum = 0, err_max = 0;
  int err_n = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Tracker tracker(seq.frames[0], seq.init, seq.camera, options);
    state.ResumeTiming();
    for (int f = 1; f <= frames; ++f) {
      const TrackedFrame t = tracker.Track(seq.frames[f], f);
      state.PauseTiming();
      for (int j : {kRightElbow, kRightWrist, kLeftElbow, kLeftWrist, kRightKnee, kRightAnkle,
                    kLeftKnee, kLeftAnkle}) {
        const double e = (t.lifted.joints[j].image - seq.truth[f][j]).norm();
        err_sum += e;
        err_max = std::max(err_max, e);
        ++err_n;
      }
      state.ResumeTiming();
    }
  }
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * frames, benchmark::Counter::kIsRate);
  state.counters["limb_err_px"] = err_n ? err_sum / err_n : 0.0;
  state.counters["limb_err_max_px"] = err_max;
}

TrackerOptions Fast() { return TrackerOptions(); }
// The root following the body in depth (`--root body`): what it costs.
TrackerOptions FastRootBody() {
  TrackerOptions o;
  o.root_scale_tracking = RootScaleTracking::kTemplateAndBody;
  return o;
}
TrackerOptions Exhaustive() {
  TrackerOptions o;
  o.coarse_step = 1;
  o.pixel_budget = 0;
  o.refine_candidates = 0;
  return o;
}
TrackerOptions PaperFast() {
  TrackerOptions o = TrackerOptions::Paper();
  const TrackerOptions d;
  o.coarse_step = d.coarse_step;
  o.pixel_budget = d.pixel_budget;
  o.refine_candidates = d.refine_candidates;
  o.refine_pixel_budget = d.refine_pixel_budget;
  return o;
}

BENCHMARK_CAPTURE(BM_Track, combined_fast, Fast())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Track, combined_fast_root_body, FastRootBody())
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Track, combined_exhaustive, Exhaustive())
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Track, paper_fast, PaperFast())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Track, paper_exhaustive, TrackerOptions::Paper())
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace monocap
