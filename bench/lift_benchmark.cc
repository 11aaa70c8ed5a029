// Lifting throughput: poses (frames of 16 joints) per second, one core
// (the sequence lifter also on every core, wall time).
// Run: build/bench/monocap_bench --benchmark_min_time=1
// Reduce variance: an idle machine, `taskset -c 0` for the one-core rows
// (the *_all_cores rows need every core), the Release build.
#include <memory>
#include <random>

#include <benchmark/benchmark.h>

#include "monocap/eval/synthetic_motion.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/lifting/lifter.h"
#include "monocap/lifting/sequence_lifter.h"

namespace monocap {
namespace {

const ProjectedMotion& Spiral() {
  static const ProjectedMotion pm = [] {
    VirtualCameraOptions vc;
    vc.noise_px = 1.0;
    return ProjectMotion(MakeArmSpiralMotion(), vc);
  }();
  return pm;
}

void BM_LiftSequence(benchmark::State& state, ProjectionModel model, const char* policy) {
  const ProjectedMotion& pm = Spiral();
  LiftOptions lo;
  lo.model = model;
  lo.root_scale = RootScaleMode::kFirstFrameAllSegments;
  Lifter lifter(pm.skeleton, pm.camera, lo, MakeSignPolicy(policy));
  for (auto _ : state) {
    LiftResult r = lifter.LiftSequence(pm.keypoints);
    benchmark::DoNotOptimize(r);
  }
  state.counters["poses_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * pm.keypoints.frames.size()),
      benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_LiftSequence, perspective_continuity, ProjectionModel::kPerspective,
                  "continuity")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LiftSequence, perspective_paper, ProjectionModel::kPerspective, "paper")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LiftSequence, orthographic_continuity, ProjectionModel::kScaledOrthographic,
                  "continuity")->Unit(benchmark::kMillisecond);

// The sequence lifter (depth signs over the whole sequence, per-frame root).
void BM_LiftSequenceRobust(benchmark::State& state, SequenceSignMode signs, int threads) {
  const ProjectedMotion& pm = Spiral();
  SequenceLiftOptions o =
      signs == SequenceSignMode::kOnline ? SequenceLiftOptions::Online() : SequenceLiftOptions{};
  o.signs = signs;
  o.num_threads = threads;
  for (auto _ : state) {
    LiftResult r = LiftSequenceRobust(pm.keypoints, pm.skeleton, pm.camera, o);
    benchmark::DoNotOptimize(r);
  }
  state.counters["poses_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * pm.keypoints.frames.size()),
      benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_LiftSequenceRobust, offline_dp, SequenceSignMode::kSequence, 1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LiftSequenceRobust, online_dp, SequenceSignMode::kOnline, 1)
    ->Unit(benchmark::kMillisecond);
// Every core (SequenceLiftOptions::num_threads -1): the rate over wall time.
BENCHMARK_CAPTURE(BM_LiftSequenceRobust, offline_dp_all_cores, SequenceSignMode::kSequence, -1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_LiftSequenceRobust, online_dp_all_cores, SequenceSignMode::kOnline, -1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace monocap
