// End-to-end runs of the CLI on data the test makes itself.
#include <algorithm>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "monocap/appearance/appearance_model.h"
#include "monocap/camera/camera.h"
#include "monocap/eval/synthetic_motion.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/io/atomic_file.h"
#include "monocap/io/bvh.h"
#include "monocap/io/init_io.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/tracking/ensemble_tracker.h"
#include "monocap/tracking/stick_figure.h"
#include "monocap/tracking/tracker.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

// A stick figure waving its left forearm, as numbered PNG frames with its
// init.json in `dir` (frames/, init.json).
StickFigureSequence WriteTrackInput(const fs::path& dir, int n) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  std::vector<Eigen::Vector3d> pelvis;
  std::vector<SegmentAngles> angles;
  for (int f = 0; f < n; ++f) {
    pelvis.push_back(Eigen::Vector3d(0.004 * f, 0.04, 3.5));
    SegmentAngles a{};
    a[kRightUpperArm].alpha = -25 * kDeg;
    a[kLeftUpperArm].alpha = 25 * kDeg;
    a[kLeftLowerArm].alpha = 2.0 * f * kDeg;
    angles.push_back(a);
  }
  StickFigureSequence seq = MakeStickFigureSequence(
      pelvis, angles, Skeleton().WithHeightMetres(1.75), Camera::FromFocalPx(640, 480, 850));
  fs::create_directories(dir / "frames");
  for (int f = 0; f < n; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    EXPECT_TRUE(cv::imwrite((dir / "frames" / name).string(), seq.frames[f]));
  }
  WriteInitFile(dir / "init.json", seq.init);
  return seq;
}

// Runs `monocap track` on WriteTrackInput's frames (extra flags appended);
// checks that only the three outputs are left, and returns the tracker's
// results computed in memory.
TrackResult TrackBothWays(const fs::path& dir, const StickFigureSequence& seq, int n,
                          const std::string& flags, Tracker** tracker_out,
                          std::unique_ptr<Tracker>* holder,
                          const TrackerOptions& options = TrackerOptions()) {
  std::string log;
  EXPECT_EQ(testing::RunCli("track " + (dir / "frames").string() + " --init " +
                                (dir / "init.json").string() +
                                " --focal-px 850 --no-overlay -o " + (dir / "out").string() +
                                flags,
                            &log),
            0)
      << log;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir / "out"))
    names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"motion.bvh", "poses.csv", "poses.json"}))
      << "no spill or temporary file left";
  const Camera camera = Camera::FromFocalPx(640, 480, 850);
  *holder = std::make_unique<Tracker>(seq.frames[0], seq.init, camera, options);
  *tracker_out = holder->get();
  TrackResult expected;
  expected.frames.push_back((*holder)->InitialFrame());
  for (int f = 1; f < n; ++f) expected.frames.push_back((*holder)->Track(seq.frames[f], f));
  return expected;
}

// The outputs of a run against `lifted` (what they must hold) and the
// tracker's per-frame figures.
void ExpectOutputsOf(const fs::path& out, const LiftResult& lifted, const TrackResult& tracked,
                     const Tracker& tracker, int n) {
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(out / "poses.json"));
  PosesMetadata meta;
  meta.camera = tracker.camera();
  meta.skeleton = tracker.skeleton();
  EXPECT_EQ(written["frames"], PosesToJson(lifted, meta)["frames"]);
  EXPECT_EQ(written["metadata"]["num_frames"], n);
  EXPECT_EQ(written["metadata"]["summary"], PosesToJson(lifted, meta)["metadata"]["summary"]);
  const nlohmann::json tracking = TrackingMetadataJson(tracked.frames);
  for (const auto& [key, value] : tracking.items())
    EXPECT_EQ(written["metadata"]["tracking"][key], value) << key;
  EXPECT_EQ(ReadTextFile(out / "poses.csv"), PosesToCsv(lifted));
  const double fps = written["metadata"]["fps"].get<double>();
  EXPECT_EQ(ReadTextFile(out / "motion.bvh"),
            FormatBvh(BvhFromLifted(lifted.frames, tracker.skeleton(), fps)));
}

// The tracked image points of a run (640x480), as `--lift sequence` lifts them.
KeypointSequence TrackedKeypoints(const TrackResult& tracked, double fps) {
  KeypointSequence kp;
  kp.width = 640;
  kp.height = 480;
  kp.fps = fps;
  kp.source = "tracked";
  for (const TrackedFrame& t : tracked.frames) kp.frames.push_back(t.Keypoints());
  return kp;
}

// `monocap track` (`--lift tracker`, the default) keeps its frames in a spill file and
// streams its outputs; they must be what the tracker's results give when
// kept in memory and written whole: the frames of poses.json,
// metadata.tracking's per-frame arrays (TrackingMetadataJson), poses.csv
// and motion.bvh byte for byte.
TEST(Cli, TrackOutputsAreTheTrackersResultsWrittenWhole) {
  const int n = 10;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  Tracker* tracker = nullptr;
  std::unique_ptr<Tracker> holder;
  const TrackResult expected = TrackBothWays(dir, seq, n, "", &tracker, &holder);
  ExpectOutputsOf(dir / "out", expected.ToLiftResult(), expected, *tracker, n);
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  EXPECT_EQ(written["metadata"]["tracking"]["lift"], "tracker");
  fs::remove_all(dir);
}

// With `--lift sequence` the 3D is the sequence lifter's on the tracked
// image points, with the tracker's skeleton and camera; the tracking
// figures stay the tracker's.
TEST(Cli, TrackLiftsTheTrackedPointsWithTheSequenceLifter) {
  const int n = 10;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-seq");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  Tracker* tracker = nullptr;
  std::unique_ptr<Tracker> holder;
  const TrackResult expected = TrackBothWays(dir, seq, n, " --lift sequence", &tracker, &holder);
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  const KeypointSequence kp =
      TrackedKeypoints(expected, written["metadata"]["fps"].get<double>());
  LiftResult lifted;
  lifted.summary = LiftSequenceInChunks(kp, tracker->skeleton(), tracker->camera(),
                                        SequenceLiftOptions{},
                                        [&](LiftedFrame&& f) { lifted.frames.push_back(f); });
  ExpectOutputsOf(dir / "out", lifted, expected, *tracker, n);
  EXPECT_EQ(written["metadata"]["tracking"]["lift"], "sequence");
  EXPECT_EQ(written["metadata"]["root_scale_mode"], "per-frame");
  // Not the tracker's own 3D: the root's scale is estimated per frame.
  EXPECT_NE(written["frames"], PosesToJson(expected.ToLiftResult(), PosesMetadata{})["frames"]);
  fs::remove_all(dir);
}

// `--lift sequence --lengths-from-video`: the 3D with the proportions
// estimated from the tracked 2D (EstimateLengthsByLifting at the marked
// frame's standing height, then UseEstimatedLengths), recorded in
// metadata.skeleton and used by motion.bvh; without --lift sequence the
// flag is an input error naming it, and no output folder is made.
TEST(Cli, TrackLiftsWithLengthsFromTheTrackedVideo) {
  const int n = 10;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-lengths");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  Tracker* tracker = nullptr;
  std::unique_ptr<Tracker> holder;
  const TrackResult expected = TrackBothWays(dir, seq, n, " --lift sequence --lengths-from-video",
                                             &tracker, &holder);
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  const KeypointSequence kp =
      TrackedKeypoints(expected, written["metadata"]["fps"].get<double>());
  const Skeleton lengths =
      EstimateLengthsByLifting(kp, tracker->skeleton(), tracker->camera(), SequenceLiftOptions{});
  SequenceLiftOptions so;
  so.UseEstimatedLengths();
  LiftResult lifted;
  lifted.summary = LiftSequenceInChunks(kp, lengths, tracker->camera(), so,
                                        [&](LiftedFrame&& f) { lifted.frames.push_back(f); });
  PosesMetadata meta;
  meta.camera = tracker->camera();
  meta.skeleton = lengths;
  EXPECT_EQ(written["frames"], PosesToJson(lifted, meta)["frames"]);
  EXPECT_EQ(written["metadata"]["skeleton"], PosesToJson(lifted, meta)["metadata"]["skeleton"]);
  EXPECT_NE(written["metadata"]["skeleton"]["lengths"]["right_thigh"].get<double>(),
            tracker->skeleton().Length(kRightThigh))
      << "the lengths are the video's, not the marked frame's";
  EXPECT_EQ(written["metadata"]["method"]["anatomy_weight"], so.anatomy_weight);
  const double fps = written["metadata"]["fps"].get<double>();
  EXPECT_EQ(ReadTextFile(dir / "out" / "motion.bvh"),
            FormatBvh(BvhFromLifted(lifted.frames, lengths, fps)));
  std::string log;
  EXPECT_EQ(testing::RunCli("track " + (dir / "frames").string() + " --init " +
                                (dir / "init.json").string() + " --focal-px 850 --no-overlay" +
                                " --lengths-from-video -o " + (dir / "bad").string(),
                            &log),
            3)
      << log;
  EXPECT_NE(log.find("--lengths-from-video: expected --lift sequence"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}

// --hip-segment-weight and --hip-child-weight reach the tracker (the hips
// found through their thighs, docs/tracking.md §4.1) and are recorded;
// a negative weight is an input error naming the option.
TEST(Cli, TrackHipWeightsReachTheTracker) {
  const int n = 10;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-hips");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  TrackerOptions options;
  options.hip_segment_weight = 0;
  options.hip_child_weight = 1;
  Tracker* tracker = nullptr;
  std::unique_ptr<Tracker> holder;
  const TrackResult expected =
      TrackBothWays(dir, seq, n, " --hip-segment-weight 0 --hip-child-weight 1", &tracker,
                    &holder, options);
  ExpectOutputsOf(dir / "out", expected.ToLiftResult(), expected, *tracker, n);
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  EXPECT_EQ(written["metadata"]["tracking"]["hip_segment_weight"], 0.0);
  EXPECT_EQ(written["metadata"]["tracking"]["hip_child_weight"], 1.0);
  std::string log;
  EXPECT_EQ(testing::RunCli("track " + (dir / "frames").string() + " --init " +
                                (dir / "init.json").string() + " --focal-px 850 --no-overlay" +
                                " --hip-segment-weight -1 -o " + (dir / "bad").string(),
                            &log),
            3)
      << log;
  EXPECT_NE(log.find("hip_segment_weight must be non-negative"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "bad" / "poses.json"));
  fs::remove_all(dir);
}

// --ensemble K: the frames are the in-memory EnsembleTracker's (each one
// member's, the one nearest the members' median), and metadata.tracking.
// ensemble records the members, their budgets, the choice and the spread
// per frame; a bad count or an ensemble without the fast search is an
// input error before any output.
TEST(Cli, TrackWithAnEnsembleOfTrackers) {
  const int n = 10;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-ensemble");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  std::string log;
  const std::string common = "track " + (dir / "frames").string() + " --init " +
                             (dir / "init.json").string() + " --focal-px 850 --no-overlay";
  ASSERT_EQ(testing::RunCli(common + " --ensemble 3 -o " + (dir / "out").string(), &log), 0)
      << log;
  const Camera camera = Camera::FromFocalPx(640, 480, 850);
  EnsembleOptions eo;
  eo.members = 3;
  EnsembleTracker ensemble(seq.frames[0], seq.init, camera, TrackerOptions(), {}, eo);
  TrackResult expected;
  expected.frames.push_back(ensemble.InitialFrame());
  nlohmann::json chosen = nlohmann::json::array({0}), spread = nlohmann::json::array();
  spread.push_back(std::vector<double>(kNumJoints, 0.0));
  for (int f = 1; f < n; ++f) {
    EnsembleChoice c;
    expected.frames.push_back(ensemble.Track(seq.frames[f], f, &c));
    chosen.push_back(c.chosen);
    spread.push_back(std::vector<double>(c.spread_px.begin(), c.spread_px.end()));
  }
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  PosesMetadata meta;
  meta.camera = camera;
  meta.skeleton = ensemble.skeleton();
  EXPECT_EQ(written["frames"], PosesToJson(expected.ToLiftResult(), meta)["frames"]);
  const nlohmann::json& e = written["metadata"]["tracking"]["ensemble"];
  EXPECT_EQ(e["members"], 3);
  EXPECT_EQ(e["pixel_budgets"], nlohmann::json::array({64, 96, 128}));
  EXPECT_EQ(e["chosen"], chosen);
  EXPECT_EQ(e["spread_px"], spread);
  EXPECT_EQ(written["metadata"]["tracking"]["poor"].size(), static_cast<size_t>(n));
  // One member (the default) writes no ensemble record.
  ASSERT_EQ(testing::RunCli(common + " --max-frames 3 -o " + (dir / "one").string(), &log), 0)
      << log;
  EXPECT_FALSE(nlohmann::json::parse(ReadTextFile(dir / "one" / "poses.json"))["metadata"]
                   ["tracking"]
                       .contains("ensemble"));
  EXPECT_EQ(testing::RunCli(common + " --ensemble 0 -o " + (dir / "bad").string(), &log), 3)
      << log;
  EXPECT_NE(log.find("--ensemble: ensemble members: 0; expected 1 or more"), std::string::npos)
      << log;
  EXPECT_EQ(testing::RunCli(common + " --ensemble 3 --exhaustive -o " + (dir / "bad").string(),
                            &log),
            3)
      << log;
  EXPECT_NE(log.find("need the fast search"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}

// `track --pixel-budget N`: the fast search's first-stage budget, as the
// library's TrackerOptions::pixel_budget (the same frames), and recorded.
TEST(Cli, TrackWithAPixelBudget) {
  const int n = 6;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-budget");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  TrackerOptions o;
  o.pixel_budget = 96;
  Tracker* tracker = nullptr;
  std::unique_ptr<Tracker> holder;
  const TrackResult expected = TrackBothWays(dir, seq, n, " --pixel-budget 96", &tracker, &holder, o);
  ExpectOutputsOf(dir / "out", expected.ToLiftResult(), expected, *tracker, n);
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  // The budget reaches the matcher: the costs (whose child terms use the
  // first stage's samples) are the 96-pixel tracker's, not the default's.
  Tracker default_budget(seq.frames[0], seq.init, tracker->camera(), TrackerOptions());
  std::vector<TrackedFrame> with_64;
  with_64.push_back(default_budget.InitialFrame());
  for (int f = 1; f < n; ++f) with_64.push_back(default_budget.Track(seq.frames[f], f));
  EXPECT_EQ(written["metadata"]["tracking"]["cost"], TrackingMetadataJson(expected.frames)["cost"]);
  EXPECT_NE(TrackingMetadataJson(with_64)["cost"], TrackingMetadataJson(expected.frames)["cost"]);
  EXPECT_EQ(written["metadata"]["tracking"]["pixel_budget"], 96);
  EXPECT_EQ(written["metadata"]["tracking"]["temporal_weight"], o.temporal_weight);
  std::string log;
  const std::string common = "track " + (dir / "frames").string() + " --init " +
                             (dir / "init.json").string() + " --focal-px 850 --no-overlay";
  for (const std::string bad : {" --pixel-budget 0", " --pixel-budget 96 --exhaustive",
                                " --pixel-budget 96 --matcher paper"}) {
    EXPECT_EQ(testing::RunCli(common + bad + " -o " + (dir / "bad").string(), &log), 3)
        << bad << ": " << log;
    EXPECT_NE(log.find("--pixel-budget"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "bad"));
  }
  fs::remove_all(dir);
}

// `track --pelvis free`: each hip searched on its own, as the library's
// TrackerOptions::rigid_pelvis = false (the same frames); the default is the
// rigid pelvis; both recorded; anything else is an input error.
TEST(Cli, TrackWithAFreePelvis) {
  const int n = 6;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-pelvis");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  TrackerOptions o;
  o.rigid_pelvis = false;
  Tracker* tracker = nullptr;
  std::unique_ptr<Tracker> holder;
  const TrackResult expected = TrackBothWays(dir, seq, n, " --pelvis free", &tracker, &holder, o);
  ExpectOutputsOf(dir / "out", expected.ToLiftResult(), expected, *tracker, n);
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  EXPECT_EQ(written["metadata"]["tracking"]["pelvis"], "free");
  EXPECT_NE(written["frames"][1]["joints"]["left_hip"]["rule"], "rigid pelvis (the marked frame's girdle)");
  std::string log;
  const std::string common = "track " + (dir / "frames").string() + " --init " +
                             (dir / "init.json").string() + " --focal-px 850 --no-overlay";
  ASSERT_EQ(testing::RunCli(common + " --max-frames 3 -o " + (dir / "rigid").string(), &log), 0)
      << log;
  const nlohmann::json rigid = nlohmann::json::parse(ReadTextFile(dir / "rigid" / "poses.json"));
  EXPECT_EQ(rigid["metadata"]["tracking"]["pelvis"], "rigid");
  EXPECT_EQ(rigid["frames"][1]["joints"]["left_hip"]["rule"], "rigid pelvis (the marked frame's girdle)");
  EXPECT_EQ(testing::RunCli(common + " --pelvis loose -o " + (dir / "bad").string(), &log), 3)
      << log;
  EXPECT_NE(log.find("--pelvis: expected rigid or free, got 'loose'"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "bad" / "poses.json"));
  // The paper's matcher searches each hip: it reports "free" and refuses "rigid".
  ASSERT_EQ(testing::RunCli(common + " --matcher paper --fast --max-frames 2 -o " +
                                (dir / "paper").string(),
                            &log),
            0)
      << log;
  const nlohmann::json paper = nlohmann::json::parse(ReadTextFile(dir / "paper" / "poses.json"));
  EXPECT_EQ(paper["metadata"]["tracking"]["pelvis"], "free");
  EXPECT_EQ(paper["metadata"]["tracking"]["root_body_radius_px"], 0.0);
  EXPECT_EQ(testing::RunCli(common + " --matcher paper --pelvis rigid -o " + (dir / "bad").string(),
                            &log),
            3)
      << log;
  EXPECT_NE(log.find("--pelvis rigid: the rigid pelvis is the combined matcher's"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(dir / "bad" / "poses.json"));
  fs::remove_all(dir);
}

// `track --foreshortening-weight W`: the prior against segments pointing at
// the camera, as the library's TrackerOptions::foreshortening_weight (the
// same frames); the default and the paper matcher's 0 recorded; a negative
// weight, or one given to the paper matcher, is an input error.
TEST(Cli, TrackWithAForeshorteningWeight) {
  const int n = 6;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-foreshortening");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  TrackerOptions o;
  o.foreshortening_weight = 0;
  Tracker* tracker = nullptr;
  std::unique_ptr<Tracker> holder;
  const TrackResult expected =
      TrackBothWays(dir, seq, n, " --foreshortening-weight 0", &tracker, &holder, o);
  ExpectOutputsOf(dir / "out", expected.ToLiftResult(), expected, *tracker, n);
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  EXPECT_EQ(written["metadata"]["tracking"]["foreshortening_weight"], 0.0);
  EXPECT_EQ(written["metadata"]["tracking"]["foreshortening_free"], o.foreshortening_free);
  std::string log;
  const std::string common = "track " + (dir / "frames").string() + " --init " +
                             (dir / "init.json").string() + " --focal-px 850 --no-overlay";
  ASSERT_EQ(testing::RunCli(common + " --max-frames 2 -o " + (dir / "default").string(), &log), 0)
      << log;
  const nlohmann::json def = nlohmann::json::parse(ReadTextFile(dir / "default" / "poses.json"));
  EXPECT_EQ(def["metadata"]["tracking"]["foreshortening_weight"], TrackerOptions().foreshortening_weight);
  EXPECT_GT(TrackerOptions().foreshortening_weight, 0);
  ASSERT_EQ(testing::RunCli(common + " --matcher paper --fast --max-frames 2 -o " +
                                (dir / "paper").string(),
                            &log),
            0)
      << log;
  const nlohmann::json paper = nlohmann::json::parse(ReadTextFile(dir / "paper" / "poses.json"));
  EXPECT_EQ(paper["metadata"]["tracking"]["foreshortening_weight"], 0.0);
  for (const std::string bad : {" --foreshortening-weight -1", " --matcher paper --foreshortening-weight 4"}) {
    EXPECT_EQ(testing::RunCli(common + bad + " -o " + (dir / "bad").string(), &log), 3)
        << bad << ": " << log;
    EXPECT_NE(log.find("--foreshortening-weight"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "bad" / "poses.json"));
  }
  fs::remove_all(dir);
}

// `track --root constant|per-frame|body`: the library's frames for the
// root following the body, each mode in the metadata (constant, the paper's,
// the default with either matcher); body with the paper's matcher or an
// unknown mode exits 3 naming --root.
TEST(Cli, TrackRootScaleModes) {
  const int n = 6;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-root");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  TrackerOptions o;
  o.root_scale_tracking = RootScaleTracking::kTemplateAndBody;
  Tracker* tracker = nullptr;
  std::unique_ptr<Tracker> holder;
  const TrackResult expected = TrackBothWays(dir, seq, n, " --root body", &tracker, &holder, o);
  ExpectOutputsOf(dir / "out", expected.ToLiftResult(), expected, *tracker, n);
  const nlohmann::json body = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  EXPECT_EQ(body["metadata"]["tracking"]["root_scale"], "body");
  EXPECT_EQ(body["metadata"]["root_scale_mode"], "per-frame (template and torso agree)");
  EXPECT_EQ(body["metadata"]["tracking"]["root_body_scale_step"], o.root_body_scale_step);
  EXPECT_EQ(body["metadata"]["tracking"]["root_body_scale_dead_zone"],
            o.root_body_scale_dead_zone);
  std::string log;
  const std::string common = "track " + (dir / "frames").string() + " --init " +
                             (dir / "init.json").string() + " --focal-px 850 --no-overlay";
  const std::pair<const char*, const char*> modes[] = {
      {"", "constant"}, {" --root per-frame", "per-frame"}, {" --matcher paper --fast", "constant"}};
  for (const auto& [flags, mode] : modes) {
    const fs::path out = dir / (std::string("mode_") + mode);
    ASSERT_EQ(testing::RunCli(common + flags + " --max-frames 2 -o " + out.string(), &log), 0)
        << flags << ": " << log;
    const nlohmann::json j = nlohmann::json::parse(ReadTextFile(out / "poses.json"));
    EXPECT_EQ(j["metadata"]["tracking"]["root_scale"], mode) << flags;
    EXPECT_EQ(j["metadata"]["tracking"]["per_frame_root_scale"], std::string(mode) != "constant");
  }
  const nlohmann::json constant =
      nlohmann::json::parse(ReadTextFile(dir / "mode_constant" / "poses.json"));
  EXPECT_EQ(constant["metadata"]["root_scale_mode"], "first-frame-reference");
  EXPECT_FALSE(constant["metadata"]["tracking"].contains("root_body_scale_step"));
  for (const std::string bad : {" --root body --matcher paper", " --root sideways"}) {
    EXPECT_EQ(testing::RunCli(common + bad + " -o " + (dir / "bad").string(), &log), 3)
        << bad << ": " << log;
    EXPECT_NE(log.find("--root"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "bad" / "poses.json"));
  }
  fs::remove_all(dir);
}

// `track --init KEYPOINTS`: the tracker starts from another detector's
// joints on the first frame where all 16 are detected, exactly as from an
// initialisation file of those joints on that frame; the one used is written
// to the output folder and named in the metadata. `mark --from KEYPOINTS
// --preview` writes the same file without a window.
TEST(Cli, TrackStartsFromAnotherDetectorsKeypoints) {
  const int n = 6;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-keypoint-init");
  const StickFigureSequence seq = WriteTrackInput(dir, n);
  KeypointSequence kp;
  kp.width = 640;
  kp.height = 480;
  for (int f = 0; f < n; ++f) {
    KeypointFrame frame;
    frame.index = f;
    for (int j = 0; j < kNumJoints; ++j) frame.joints[j] = Keypoint{seq.truth[f][j], 0.9};
    kp.frames.push_back(frame);
  }
  // The detector missed the head on frame 0, put the left ankle past the
  // border on frame 1 and is unsure of the right wrist on frame 2.
  kp.frames[0].joints[kHead].reset();
  kp.frames[1].joints[kLeftAnkle]->px.x() = -3;
  kp.frames[2].joints[kRightWrist]->confidence = 0.2;
  WriteKeypointsJson(dir / "detector.json", kp);
  auto init_of_frame = [&](int f) {
    InitFile init;
    init.width = 640;
    init.height = 480;
    init.frame = f;
    for (int j = 0; j < kNumJoints; ++j) init.joints[j] = seq.truth[f][j];
    return init;
  };
  WriteInitFile(dir / "frame3.json", init_of_frame(3));

  std::string log;
  const std::string common = "track " + (dir / "frames").string() + " --focal-px 850 --no-overlay";
  ASSERT_EQ(testing::RunCli(common + " --init " + (dir / "detector.json").string() + " -o " +
                                (dir / "from_kp").string(),
                            &log),
            0)
      << log;
  ASSERT_EQ(testing::RunCli(common + " --init " + (dir / "frame3.json").string() + " -o " +
                                (dir / "from_file").string(),
                            &log),
            0)
      << log;
  EXPECT_EQ(ReadTextFile(dir / "from_kp" / "init.json"), ReadTextFile(dir / "frame3.json"));
  EXPECT_FALSE(fs::exists(dir / "from_file" / "init.json"));
  EXPECT_EQ(ReadTextFile(dir / "from_kp" / "poses.csv"), ReadTextFile(dir / "from_file" / "poses.csv"));
  EXPECT_EQ(ReadTextFile(dir / "from_kp" / "motion.bvh"),
            ReadTextFile(dir / "from_file" / "motion.bvh"));
  const nlohmann::json a = nlohmann::json::parse(ReadTextFile(dir / "from_kp" / "poses.json"));
  const nlohmann::json b = nlohmann::json::parse(ReadTextFile(dir / "from_file" / "poses.json"));
  ASSERT_EQ(a["frames"].size(), static_cast<size_t>(n - 3));
  EXPECT_EQ(a["frames"][0]["index"], 3);
  EXPECT_EQ(a["frames"], b["frames"]);
  const nlohmann::json& from = a["metadata"]["tracking"]["init_from_keypoints"];
  EXPECT_EQ(from["format"], "monocap");
  EXPECT_EQ(from["frame"], 3);
  EXPECT_EQ(from["rule"], "first complete frame");
  EXPECT_EQ(from["complete_frames"], n - 3);
  EXPECT_EQ(from["min_confidence"], 0.3);
  EXPECT_FALSE(b["metadata"]["tracking"].contains("init_from_keypoints"));

  // A lower threshold lets the unsure wrist's frame start it; a given frame.
  ASSERT_EQ(testing::RunCli(common + " --init " + (dir / "detector.json").string() +
                                " --init-min-confidence 0.1 --max-frames 1 -o " +
                                (dir / "low").string(),
                            &log),
            0)
      << log;
  EXPECT_EQ(ReadInitFile(dir / "low" / "init.json").frame, 2);
  ASSERT_EQ(testing::RunCli(common + " --init " + (dir / "detector.json").string() +
                                " --init-frame 4 --max-frames 1 -o " + (dir / "given").string(),
                            &log),
            0)
      << log;
  const nlohmann::json g = nlohmann::json::parse(ReadTextFile(dir / "given" / "poses.json"));
  EXPECT_EQ(g["metadata"]["tracking"]["init_from_keypoints"]["rule"], "given frame");
  EXPECT_EQ(g["frames"][0]["index"], 4);
  // The console says which frame the tracking started from, and why.
  EXPECT_NE(log.find("initialisation: frame 4 of the monocap keypoints (given frame, "),
            std::string::npos)
      << log;

  // --estimate-widths: the widths the keypoints lack measured on frame 3
  // (the figure's limbs are drawn 1.15 times the default proportions), so
  // the model and the tracking differ from the defaults'.
  ASSERT_EQ(testing::RunCli(common + " --init " + (dir / "detector.json").string() +
                                " --estimate-widths -o " + (dir / "widths").string(),
                            &log),
            0)
      << log;
  const nlohmann::json w = nlohmann::json::parse(ReadTextFile(dir / "widths" / "poses.json"));
  EXPECT_TRUE(w["metadata"]["tracking"]["estimate_widths"].get<bool>());
  EXPECT_FALSE(a["metadata"]["tracking"]["estimate_widths"].get<bool>());
  EXPECT_NE(w["metadata"]["tracking"]["match_distance"], a["metadata"]["tracking"]["match_distance"]);
  // The widths measured are the initialisation used: in OUTDIR/init.json and
  // the metadata, as EstimateSegmentWidths gives them on frame 3.
  const auto measured = EstimateSegmentWidths(seq.frames[3], seq.truth[3]);
  const InitFile used = ReadInitFile(dir / "widths" / "init.json");
  const nlohmann::json& listed = w["metadata"]["tracking"]["estimated_widths_px"];
  int count = 0;
  for (int s = 0; s < kNumSegments; ++s) {
    ASSERT_EQ(used.widths[s].has_value(), measured[s].has_value()) << SegmentName(s);
    if (!measured[s]) continue;
    ++count;
    EXPECT_DOUBLE_EQ(*used.widths[s], *measured[s]) << SegmentName(s);
    EXPECT_DOUBLE_EQ(listed[std::string(SegmentName(s))].get<double>(), *measured[s]);
  }
  EXPECT_GE(count, 6);
  EXPECT_EQ(listed.size(), static_cast<size_t>(count));

  // Frames that lack a joint, and keypoint options with an initialisation file.
  EXPECT_EQ(testing::RunCli(common + " --init " + (dir / "detector.json").string() +
                                " --init-frame 0 -o " + (dir / "bad").string(),
                            &log),
            3);
  EXPECT_NE(log.find("frame 0 cannot start the tracking: head missing"), std::string::npos) << log;
  EXPECT_EQ(testing::RunCli(common + " --init " + (dir / "detector.json").string() +
                                " --init-frame 1 -o " + (dir / "bad").string(),
                            &log),
            3);
  EXPECT_NE(log.find("left_ankle (-3, "), std::string::npos) << log;
  for (const std::string flag : {" --init-frame 2", " --init-min-confidence 0.5"}) {
    EXPECT_EQ(testing::RunCli(common + " --init " + (dir / "frame3.json").string() + flag +
                                  " -o " + (dir / "bad").string(),
                              &log),
              3)
        << flag;
    EXPECT_NE(log.find("applies to keypoints only"), std::string::npos) << log;
  }
  EXPECT_FALSE(fs::exists(dir / "bad" / "poses.json"));

  // Without a window: the marking from the keypoints, drawn and written; an
  // initialisation file keeps its own frame unless --frame moves it.
  const std::string mark = "mark " + (dir / "frames").string() + " --preview " +
                           (dir / "mark.png").string() + " -o " + (dir / "mark.json").string();
  ASSERT_EQ(testing::RunCli(mark + " --from " + (dir / "detector.json").string(), &log), 0) << log;
  EXPECT_TRUE(fs::exists(dir / "mark.png"));
  const InitFile marked = ReadInitFile(dir / "mark.json");
  EXPECT_EQ(marked.frame, 3);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(marked.joints[j], seq.truth[3][j]) << j;
  ASSERT_EQ(testing::RunCli(mark + " --from " + (dir / "frame3.json").string(), &log), 0) << log;
  EXPECT_EQ(ReadInitFile(dir / "mark.json").frame, 3);
  ASSERT_EQ(testing::RunCli(mark + " --from " + (dir / "frame3.json").string() + " --frame 5", &log),
            0)
      << log;
  EXPECT_EQ(ReadInitFile(dir / "mark.json").frame, 5);
  EXPECT_EQ(testing::RunCli(mark + " --from " + (dir / "frame3.json").string() +
                                " --min-confidence 0.5",
                            &log),
            3);
  EXPECT_NE(log.find("applies to keypoints only"), std::string::npos) << log;
  EXPECT_EQ(testing::RunCli(mark + " --from " + (dir / "detector.json").string() +
                                " --min-confidence 1.5",
                            &log),
            3);
  EXPECT_NE(log.find("--min-confidence: 1.5"), std::string::npos) << log;
  // An initialisation of another image size: the file and the video named
  // (until session 20 neither was).
  InitFile other = ReadInitFile(dir / "frame3.json");
  other.width = 1080;
  other.height = 1920;
  WriteInitFile(dir / "other_size.json", other);
  EXPECT_EQ(testing::RunCli(mark + " --from " + (dir / "other_size.json").string(), &log), 3);
  EXPECT_NE(log.find("other_size.json: image_size 1080x1920 differs from " +
                     (dir / "frames").string() + " (640x480)"),
            std::string::npos)
      << log;
  fs::remove_all(dir);
}

// Ctrl-C: the signal reaches a real run (the CLI's handler), which stops
// between frames, writes the frames done marked incomplete, closes the
// overlay and exits with 130; SIGTERM (kill, a scheduler's time limit) the
// same, exit 143.
void ExpectTrackStoppedBySignal(const std::string& signal, const std::string& rc,
                                const std::string& name) {
  SCOPED_TRACE("kill -" + signal);
  const int n = 120;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-sig" + signal);
  WriteTrackInput(dir, n);
  // The exhaustive search makes the run last seconds; the signal is sent
  // once the output folder exists (the model is built, tracking has begun).
  // Job control (set -m): a background job of a script would otherwise
  // start with SIGINT ignored, as a terminal's Ctrl-C never finds it.
  const std::string script =
      "set -m; cd '" + dir.string() + "' && { '" MONOCAP_CLI "' track frames --init init.json "
      "--focal-px 850 --exhaustive -o out > log 2>&1 & p=$!; "
      "for i in $(seq 1000); do [ -d out ] && break; sleep 0.01; done; "
      "sleep 0.2; kill -" + signal + " $p; wait $p; echo $? > rc; }";
  std::ofstream(dir / "run.sh") << script << "\n";
  ASSERT_EQ(std::system(("bash '" + (dir / "run.sh").string() + "'").c_str()), 0);
  const std::string log = ReadTextFile(dir / "log");
  ASSERT_EQ(ReadTextFile(dir / "rc"), rc + "\n") << log;
  EXPECT_NE(log.find("stopped by " + name + " after"), std::string::npos) << log;
  const nlohmann::json j = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  EXPECT_FALSE(j["metadata"]["complete"].get<bool>());
  const size_t done = j["frames"].size();
  EXPECT_GE(done, 1u);
  EXPECT_LT(done, static_cast<size_t>(n)) << "the run ended before the signal came";
  EXPECT_EQ(j["metadata"]["tracking"]["summary"]["frames"], done);
  cv::VideoCapture overlay((dir / "out" / "overlay.mp4").string());
  EXPECT_TRUE(overlay.isOpened()) << "the overlay is closed whole";
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir / "out"))
    names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"motion.bvh", "overlay.mp4", "poses.csv",
                                             "poses.json"}))
      << "no spill or temporary file left";
  fs::remove_all(dir);
}

// The other commands end by the signal, as before, but leave no temporary
// file: synth killed while it writes video.mp4 (through a .partial file).
TEST(Cli, SynthEndedBySigtermLeavesNoPartialFile) {
  const fs::path dir = testing::MakeTempDir("monocap-cli-synth-sigterm");
  const std::string script =
      "cd '" + dir.string() + "' && { '" MONOCAP_CLI "' synth --spiral -o out > log 2>&1 & p=$!; "
      "for i in $(seq 2000); do ls out/*.partial-* > /dev/null 2>&1 && break; sleep 0.01; done; "
      "ls out > seen; kill -TERM $p; wait $p; echo $? > rc; }";
  std::ofstream(dir / "run.sh") << script << "\n";
  ASSERT_EQ(std::system(("bash '" + (dir / "run.sh").string() + "'").c_str()), 0);
  const std::string seen = ReadTextFile(dir / "seen");
  ASSERT_NE(seen.find(".partial-"), std::string::npos) << "killed before writing: " << seen;
  EXPECT_EQ(ReadTextFile(dir / "rc"), "143\n") << ReadTextFile(dir / "log");
  // Nothing was finished: the folder it made goes too (it stayed, empty,
  // until session 22's audit).
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(Cli, TrackStoppedByCtrlCWritesWhatIsDoneMarkedIncomplete) {
  ExpectTrackStoppedBySignal("INT", "130", "Ctrl-C");
}

TEST(Cli, TrackStoppedBySigtermWritesWhatIsDoneMarkedIncomplete) {
  ExpectTrackStoppedBySignal("TERM", "143", "SIGTERM");
}

// The long-running commands draw a progress line on a terminal (script(1)
// gives them one) and nothing into a pipe or a log.
TEST(Cli, ProgressLineOnATerminalOnly) {
  if (std::system("SHELL=/bin/sh script -qec true /dev/null < /dev/null > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "script(1) (util-linux) cannot give a command a terminal here";
  const fs::path dir = testing::MakeTempDir("monocap-cli-progress");
  const std::string synth = std::string("'") + MONOCAP_CLI + "' synth --spiral --frames 40 -o '" +
                            (dir / "sp").string() + "'";
  const std::string track = std::string("'") + MONOCAP_CLI + "' track '" +
                            (dir / "sp" / "video.mp4").string() + "' --init '" +
                            (dir / "sp" / "init.json").string() + "' --focal-px 850 -o '" +
                            (dir / "out").string() + "' --no-overlay";
  for (const std::string& command : {synth, track}) {
    SCOPED_TRACE(command);
    const fs::path typescript = dir / "typescript";
    ASSERT_EQ(std::system(("SHELL=/bin/sh script -qefc \"" + command + "\" '" +
                           typescript.string() + "' < /dev/null > /dev/null 2>&1")
                              .c_str()),
              0);
    const std::string shown = ReadTextFile(typescript);
    EXPECT_NE(shown.find("frame 40/40"), std::string::npos) << shown;
    EXPECT_NE(shown.find(" fps "), std::string::npos) << shown;
    EXPECT_NE(shown.find("[==="), std::string::npos) << shown;
  }
  std::string log;
  ASSERT_EQ(testing::RunCli("synth --spiral --frames 40 -o " + (dir / "sp2").string(), &log), 0);
  EXPECT_EQ(log.find("frame 40/40"), std::string::npos) << "no progress into a pipe: " << log;
  fs::remove_all(dir);
}

// `track --overlay-frames 0,3`: those frames of the overlay as PNG images
// in the output folder, with --no-overlay too; a frame beyond the video is
// a warning, a negative one an input error.
TEST(Cli, TrackWritesOverlayFramesAsImages) {
  const int n = 5;
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-overlay-png");
  WriteTrackInput(dir, n);
  std::string log;
  const std::string common = "track " + (dir / "frames").string() + " --init " +
                             (dir / "init.json").string() + " --focal-px 850 --no-overlay";
  ASSERT_EQ(testing::RunCli(common + " --overlay-frames 0,3,99 -o " + (dir / "out").string(), &log),
            0)
      << log;
  for (const char* name : {"overlay_00000.png", "overlay_00003.png"}) {
    const cv::Mat img = cv::imread((dir / "out" / name).string());
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_EQ(img.cols, 640);
    EXPECT_EQ(img.rows, 480);
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "overlay_00001.png"));
  EXPECT_FALSE(fs::exists(dir / "out" / "overlay.mp4"));
  EXPECT_NE(log.find("--overlay-frames: frame 99 is not among the frames in poses.json (0 to 4: "
                     "the marked frame and the 4 tracked after it)"),
            std::string::npos)
      << log;
  // The image is the frame with the overlay drawn on it, not the frame alone.
  const cv::Mat drawn = cv::imread((dir / "out" / "overlay_00003.png").string());
  const cv::Mat plain = cv::imread((dir / "frames" / "frame_0003.png").string());
  ASSERT_FALSE(plain.empty());
  EXPECT_GT(cv::norm(drawn, plain, cv::NORM_L1), 1000.0);
  EXPECT_EQ(testing::RunCli(common + " --overlay-frames -1 -o " + (dir / "bad").string(), &log), 3)
      << log;
  EXPECT_NE(log.find("--overlay-frames: -1"), std::string::npos) << log;
  fs::remove_all(dir);
}

// `lift --lengths-from-video`: the lengths estimated from the 2D (not the
// defaults), the root refined by likelihood and the anatomy terms at the
// estimated-lengths weight (SequenceLiftOptions::UseEstimatedLengths), all
// in metadata.method / metadata.skeleton.
TEST(Cli, LiftWithLengthsFromTheVideo) {
  const fs::path dir = testing::MakeTempDir("monocap-cli-lengths");
  ArmSpiralOptions a;
  a.frames = 60;
  a.lead_in_frames = 10;
  const ProjectedMotion pm = ProjectMotion(MakeArmSpiralMotion(a), VirtualCameraOptions{});
  WriteKeypointsJson(dir / "keys.json", pm.keypoints);
  std::string log;
  ASSERT_EQ(testing::RunCli("lift " + (dir / "keys.json").string() +
                                " --lengths-from-video --height-m 1.75 --focal-px 850 -o " +
                                (dir / "out").string(),
                            &log),
            0)
      << log;
  const nlohmann::json written = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  const nlohmann::json& method = written["metadata"]["method"];
  SequenceLiftOptions expected;
  expected.UseEstimatedLengths();
  EXPECT_EQ(method["anatomy_weight"], expected.anatomy_weight);
  EXPECT_NE(expected.anatomy_weight, SequenceLiftOptions{}.anatomy_weight);
  EXPECT_EQ(method["root_noise_px"], expected.root_estimate.noise_px);
  EXPECT_EQ(method["root_length_sd"], expected.root_estimate.length_sd);
  EXPECT_NE(expected.root_estimate.length_sd, RootScaleOptions{}.length_sd);
  const Skeleton table2 = Skeleton().WithHeightMetres(1.75);
  const nlohmann::json lengths = written["metadata"]["skeleton"]["lengths"];
  EXPECT_NE(lengths["right_lower_arm"].get<double>(), table2.Length(kRightLowerArm))
      << "the lengths come from the video, not Table 2";
  fs::remove_all(dir);
}

TEST(Cli, DemoLiftEvalPipeline) {
  const fs::path dir = testing::MakeTempDir("monocap-cli");
  std::string out;
  ASSERT_EQ(testing::RunCli("demo -o " + (dir / "demo").string(), &out), 0) << out;
  for (const char* f : {"keypoints.json", "truth.json", "skeleton.json", "poses.json", "poses.csv",
                        "motion.bvh", "eval.md"})
    EXPECT_TRUE(fs::exists(dir / "demo" / f)) << f;
  ASSERT_EQ(testing::RunCli("lift " + (dir / "demo/keypoints.json").string() + " --skeleton " +
                                (dir / "demo/skeleton.json").string() +
                                " --focal-px 850 -o " + (dir / "lift").string(),
                            &out),
            0)
      << out;
  const PosesFile poses = ReadPosesJson(dir / "lift/poses.json");
  EXPECT_EQ(poses.frames.size(), 300u);
  EXPECT_TRUE(poses.metric);
  // truth.json's summary counts its frames (it said 0 until session 20).
  const PosesFile truth = ReadPosesJson(dir / "demo/truth.json");
  const nlohmann::json& summary = truth.metadata_json.at("summary");
  EXPECT_EQ(summary.at("frames").get<int>(), 300);
  EXPECT_DOUBLE_EQ(summary.at("root_scale_first").get<double>(), truth.frames.front().root_scale);
  EXPECT_EQ(poses.metadata_json.value("sign_policy", ""), "sequence");
  ASSERT_EQ(testing::RunCli("eval " + (dir / "lift/poses.json").string() + " --truth " +
                                (dir / "demo/truth.json").string() + " -o " +
                                (dir / "eval.json").string(),
                            &out),
            0)
      << out;
  nlohmann::json ev = nlohmann::json::parse(std::ifstream(dir / "eval.json"));
  // 1 px noise on a synthetic spiral: the pixel error is the noise after
  // smoothing, and the 3D error is bounded.
  EXPECT_LT(ev["limb_pixel_error"].get<double>(), 2.0);
  EXPECT_LT(ev["mpjpe"]["median"].get<double>(), 0.25);
  EXPECT_EQ(ev["estimate_fps"], 30.0);
  EXPECT_EQ(ev["truth_fps"], 30.0);
  EXPECT_EQ(out.find("Frame rates differ"), std::string::npos) << out;
  // A truth of another frame rate: scored by index still, with a warning
  // naming both rates.
  nlohmann::json truth60 = nlohmann::json::parse(std::ifstream(dir / "demo/truth.json"));
  truth60["metadata"]["fps"] = 60;
  std::ofstream(dir / "truth60.json") << truth60.dump();
  ASSERT_EQ(testing::RunCli("eval " + (dir / "lift/poses.json").string() + " --truth " +
                                (dir / "truth60.json").string(),
                            &out),
            0)
      << out;
  EXPECT_NE(out.find("lift/poses.json is at 30.000 frames/s, " +
                     (dir / "truth60.json").string() + " at 60.000"),
            std::string::npos)
      << out;
  // report with that truth: the same warning on stderr.
  ASSERT_EQ(testing::RunCli("report " + (dir / "lift/poses.json").string() + " --truth " +
                                (dir / "truth60.json").string() + " -o " +
                                (dir / "report").string(),
                            &out),
            0)
      << out;
  EXPECT_NE(out.find("monocap report: warning: " + (dir / "lift/poses.json").string() +
                     " is at 30.000 frames/s"),
            std::string::npos)
      << out;
  fs::remove_all(dir);
}

// A skeleton file whose proportions the video contradicts is named on
// stderr and in metadata.skeleton_fit: motion capture's hips and torso (its
// pelvis above the hips) against a detector's points, whose pelvis is the
// hips' midpoint.
TEST(Cli, LiftWarnsOfASkeletonFileThatDoesNotFitTheVideo) {
  const fs::path dir = testing::MakeTempDir("monocap-cli-skeleton-fit");
  std::string out;
  ASSERT_EQ(testing::RunCli("demo -o " + (dir / "demo").string(), &out), 0) << out;
  // The demo's keypoints as COCO results (the spiral's pelvis is its hips'
  // midpoint, as a detector's).
  const nlohmann::json keys = nlohmann::json::parse(std::ifstream(dir / "demo/keypoints.json"));
  const std::vector<std::pair<int, std::string>> coco = {
      {0, "head"},        {5, "left_shoulder"}, {6, "right_shoulder"}, {7, "left_elbow"},
      {8, "right_elbow"}, {9, "left_wrist"},    {10, "right_wrist"},   {11, "left_hip"},
      {12, "right_hip"},  {13, "left_knee"},    {14, "right_knee"},    {15, "left_ankle"},
      {16, "right_ankle"}};
  nlohmann::json results = nlohmann::json::array();
  for (const auto& frame : keys["frames"]) {
    std::vector<double> values(51, 0.0);
    for (const auto& [index, name] : coco) {
      if (!frame["joints"].contains(name)) continue;
      values[3 * index] = frame["joints"][name][0].get<double>();
      values[3 * index + 1] = frame["joints"][name][1].get<double>();
      values[3 * index + 2] = 1.0;
    }
    results.push_back({{"image_id", frame["index"]}, {"category_id", 1}, {"keypoints", values},
                       {"score", 1.0}});
  }
  std::ofstream(dir / "coco.json") << results.dump();
  // CMU-like proportions: hips 1.7 times, the torso 0.55 times the demo's.
  nlohmann::json mocap = nlohmann::json::parse(std::ifstream(dir / "demo/skeleton.json"));
  for (const char* s : {"right_hip", "left_hip"}) mocap["lengths"][s] = mocap["lengths"][s].get<double>() * 1.7;
  for (const char* s : {"lower_torso", "upper_torso"})
    mocap["lengths"][s] = mocap["lengths"][s].get<double>() * 0.55;
  std::ofstream(dir / "mocap.json") << mocap.dump();

  const auto lift = [&](const std::string& input, const std::string& skeleton,
                        const std::string& name) {
    const int code = testing::RunCli("lift " + (dir / input).string() + " --skeleton " +
                                         (dir / skeleton).string() +
                                         " --image-size 640x480 --focal-px 850 -o " +
                                         (dir / name).string(),
                                     &out);
    EXPECT_EQ(code, 0) << out;
    return nlohmann::json::parse(std::ifstream(dir / name / "poses.json"))["metadata"]
                                ["skeleton_fit"];
  };
  const nlohmann::json fits = lift("coco.json", "demo/skeleton.json", "fits");
  EXPECT_EQ(out.find("do not fit"), std::string::npos) << out;
  EXPECT_TRUE(fits["checked"].get<bool>());
  EXPECT_EQ(fits["misfits"], nlohmann::json::array());

  const nlohmann::json misfit = lift("coco.json", "mocap.json", "misfit");
  EXPECT_NE(out.find("mocap.json: its proportions do not fit " + (dir / "coco.json").string() +
                     "'s: lower_torso 0."),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("A detector's pelvis is the midpoint of its hips"), std::string::npos) << out;
  EXPECT_NE(out.find("Give --lengths-from-video"), std::string::npos) << out;
  EXPECT_EQ(misfit["misfits"],
            nlohmann::json({"lower_torso", "upper_torso", "right_hip", "left_hip"}));
  EXPECT_NEAR(misfit["ratios"]["right_hip"].get<double>(), 1.7, 0.2);

  // monocap's own keypoints: the same finding, without the detector's reason.
  lift("demo/keypoints.json", "mocap.json", "own");
  EXPECT_NE(out.find("its proportions do not fit"), std::string::npos) << out;
  EXPECT_EQ(out.find("A detector's pelvis"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(Cli, LiftTorsoLeanFlagsReachTheLifter) {
  // --torso-lean-weight / --torso-lean-window set the sequence lifter's lean
  // prior (metadata.method says so, and the look-ahead follows the window);
  // a negative weight is an input error naming the option's meaning.
  const fs::path dir = testing::MakeTempDir("monocap-cli-lean");
  std::string out;
  ASSERT_EQ(testing::RunCli("demo -o " + (dir / "demo").string(), &out), 0) << out;
  auto method = [&](const std::string& flags) {
    const fs::path o = dir / ("lift" + std::to_string(std::hash<std::string>{}(flags)));
    EXPECT_EQ(testing::RunCli("lift " + (dir / "demo/keypoints.json").string() +
                                  " --focal-px 850 --signs online " + flags + " -o " + o.string(),
                              &out),
              0)
        << out;
    return nlohmann::json::parse(std::ifstream(o / "poses.json"))["metadata"]["method"];
  };
  const nlohmann::json d = method("");
  const nlohmann::json w = method("--torso-lean-window 30");
  const nlohmann::json off = method("--torso-lean-weight 0");
  EXPECT_EQ(d["torso_lean_weight"], 7.5);
  EXPECT_EQ(w["torso_lean_half_window"], 30);
  EXPECT_EQ(off["torso_lean_weight"], 0.0);
  // Three refinements, each with the window's future half.
  EXPECT_EQ(d["lookahead_frames"].get<int>() - w["lookahead_frames"].get<int>(), 3 * (90 - 30));
  EXPECT_EQ(d["lookahead_frames"].get<int>() - off["lookahead_frames"].get<int>(), 3 * 90);
  EXPECT_EQ(testing::RunCli("lift " + (dir / "demo/keypoints.json").string() +
                                " --focal-px 850 --torso-lean-weight -1 -o " +
                                (dir / "bad").string(),
                            &out),
            3);
  EXPECT_NE(out.find("torso lean weight must be finite and >= 0, got -1"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "bad/poses.json"));
  fs::remove_all(dir);
}

TEST(Cli, CalibrateRecoversTheFocalLength) {
  // The paper's gesture: right clavicle and forearm parallel to the image,
  // upper arm toward the camera; exact marks.
  const Skeleton sk;
  const Camera cam = Camera::FromFocalPx(640, 480, 900);
  SegmentAngles a{};
  a[kRightUpperArm].gamma = -0.7;
  a[kRightUpperArm].alpha = -0.4;
  a[kRightLowerArm].gamma = 0.7;
  const JointPositions p = ForwardKinematics({0, 0, 330}, a, sk);
  KeypointSequence seq;
  seq.width = 640;
  seq.height = 480;
  KeypointFrame f;
  for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{cam.Project(p[j]), 1};
  seq.frames.push_back(f);
  const fs::path dir = testing::MakeTempDir("monocap-cal");
  WriteKeypointsJson(dir / "marks.json", seq);
  std::string out;
  ASSERT_EQ(testing::RunCli("calibrate " + (dir / "marks.json").string() + " -o " +
                                (dir / "calibration.json").string(),
                            &out),
            0)
      << out;
  nlohmann::json c = nlohmann::json::parse(std::ifstream(dir / "calibration.json"));
  EXPECT_NEAR(c["focal_px"].get<double>(), 900.0, 1e-6);
  // The calibration feeds lift.
  ASSERT_EQ(testing::RunCli("lift " + (dir / "marks.json").string() + " --calibration " +
                                (dir / "calibration.json").string() +
                                " --signs paper --root first-frame-all -o " + (dir / "out").string(),
                            &out),
            0)
      << out;
  // A frame with the arm parallel to the image cannot calibrate: exit 3, a reason.
  const JointPositions rest = RestPose(sk, {0, 0, 330});
  for (int j = 0; j < kNumJoints; ++j) seq.frames[0].joints[j] = Keypoint{cam.Project(rest[j]), 1};
  WriteKeypointsJson(dir / "rest.json", seq);
  EXPECT_EQ(testing::RunCli("calibrate " + (dir / "rest.json").string() + " -o " +
                                (dir / "bad.json").string(),
                            &out),
            3);
  EXPECT_NE(out.find("cannot calibrate"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "bad.json"));
  fs::remove_all(dir);
}


// The demo's keypoints as a stream: one frame object per line.
void WriteKeypointLines(const fs::path& keypoints_json, const fs::path& lines, int count,
                        const std::string& bad_line_at_end = "") {
  const nlohmann::json k = nlohmann::json::parse(ReadTextFile(keypoints_json));
  std::ofstream out(lines);
  for (int i = 0; i < count; ++i) out << k["frames"][i].dump() << "\n";
  if (!bad_line_at_end.empty()) out << bad_line_at_end << "\n";
}

TEST(Cli, LiftStreamWritesEachFrameOnceFinalAndTheUsualOutputsAtTheEnd) {
  const fs::path dir = testing::MakeTempDir("monocap-cli-stream");
  std::string log;
  ASSERT_EQ(testing::RunCli("demo -o " + (dir / "demo").string(), &log), 0) << log;
  WriteKeypointLines(dir / "demo" / "keypoints.json", dir / "in.jsonl", 300);
  const std::string common = " --stream --stream-chunk 20 --image-size 640x480 --skeleton " +
                             (dir / "demo" / "skeleton.json").string() + " --focal-px 850";
  // From the standard input ("-").
  ASSERT_EQ(testing::RunCli("lift -" + common + " -o " + (dir / "out").string() + " < " +
                                (dir / "in.jsonl").string(), &log), 0) << log;
  EXPECT_NE(log.find("at most 439 frames after it comes"), std::string::npos) << log;
  const nlohmann::json poses = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  ASSERT_EQ(poses["frames"].size(), 300u);
  EXPECT_TRUE(poses["metadata"]["complete"].get<bool>());
  EXPECT_EQ(poses["metadata"]["stream"]["latency_frames"], 439);
  EXPECT_EQ(poses["metadata"]["stream"]["format"], "monocap");
  std::ifstream lines(dir / "out" / "poses.jsonl");
  std::string line;
  size_t i = 0;
  for (; std::getline(lines, line); ++i) {
    ASSERT_LT(i, 300u);
    EXPECT_EQ(nlohmann::json::parse(line), poses["frames"][i]) << "line " << i + 1;
  }
  EXPECT_EQ(i, 300u);
  // A bad line: an input error naming it; the frames final before it kept
  // as poses.partial.jsonl, and no poses.json.
  WriteKeypointLines(dir / "demo" / "keypoints.json", dir / "bad.jsonl", 280,
                     R"({"index": 280, "joints": {"head": [1, "a"]}})");
  EXPECT_EQ(testing::RunCli("lift " + (dir / "bad.jsonl").string() + common + " -o " +
                                (dir / "bad").string(), &log), 3) << log;
  EXPECT_NE(log.find("line 281"), std::string::npos) << log;
  EXPECT_NE(log.find("frames were final before it"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(dir / "bad" / "poses.partial.jsonl"));
  EXPECT_FALSE(fs::exists(dir / "bad" / "poses.jsonl"));
  EXPECT_FALSE(fs::exists(dir / "bad" / "poses.json"));
  // The same into the folder of a finished run: its poses.json, which says
  // "complete", does not stay beside the failed stream's files (it did
  // until session 22).
  fs::copy_file(dir / "out" / "poses.json", dir / "bad" / "poses.json");
  EXPECT_EQ(testing::RunCli("lift " + (dir / "bad.jsonl").string() + common + " -o " +
                                (dir / "bad").string(), &log), 3) << log;
  EXPECT_FALSE(fs::exists(dir / "bad" / "poses.json"));
  // What a stream cannot do.
  EXPECT_EQ(testing::RunCli("lift " + (dir / "in.jsonl").string() + common +
                                " --lengths-from-video -o " + (dir / "x").string(), &log), 3);
  EXPECT_NE(log.find("--lengths-from-video needs the whole video"), std::string::npos) << log;
  EXPECT_EQ(testing::RunCli("lift " + (dir / "in.jsonl").string() + common +
                                " --format coco -o " + (dir / "x").string(), &log), 3);
  EXPECT_NE(log.find("has no line form"), std::string::npos) << log;
  // Its own poses.jsonl as the input would be truncated: refused.
  EXPECT_EQ(testing::RunCli("lift " + (dir / "out" / "poses.jsonl").string() + common + " -o " +
                                (dir / "out").string(), &log), 3);
  EXPECT_NE(log.find("is the keypoint stream"), std::string::npos) << log;
  EXPECT_GT(fs::file_size(dir / "out" / "poses.jsonl"), 0u);
  fs::remove_all(dir);
}

// A detector still writing (a FIFO held open): Ctrl-C ends the stream;
// every frame that came is lifted and written, exit 130; SIGTERM the same,
// exit 143.
void ExpectLiftStreamEndedBySignal(const std::string& signal, const std::string& rc,
                                   const std::string& name) {
  SCOPED_TRACE("kill -" + signal);
  const fs::path dir = testing::MakeTempDir("monocap-cli-stream-sig" + signal);
  std::string log;
  ASSERT_EQ(testing::RunCli("demo -o " + (dir / "demo").string(), &log), 0) << log;
  WriteKeypointLines(dir / "demo" / "keypoints.json", dir / "first.jsonl", 120);
  const std::string script =
      "set -m; cd '" + dir.string() + "' && mkfifo live && { '" MONOCAP_CLI "' lift live "
      "--stream --stream-chunk 20 --image-size 640x480 --skeleton demo/skeleton.json "
      "--focal-px 850 -o out > log 2>&1 & p=$!; exec 3> live; cat first.jsonl >&3; "
      "for i in $(seq 1000); do [ -d out ] && break; sleep 0.01; done; sleep 1.5; "
      "kill -" + signal + " $p; wait $p; echo $? > rc; exec 3>&-; }";
  std::ofstream(dir / "run.sh") << script << "\n";
  ASSERT_EQ(std::system(("bash '" + (dir / "run.sh").string() + "'").c_str()), 0);
  log = ReadTextFile(dir / "log");
  ASSERT_EQ(ReadTextFile(dir / "rc"), rc + "\n") << log;
  EXPECT_NE(log.find("stream ended by " + name + " after 120 frames"), std::string::npos) << log;
  const nlohmann::json poses = nlohmann::json::parse(ReadTextFile(dir / "out" / "poses.json"));
  EXPECT_EQ(poses["frames"].size(), 120u);
  EXPECT_FALSE(poses["metadata"]["complete"].get<bool>());
  EXPECT_EQ(poses["metadata"]["stream"]["ended"], "interrupted (" + name + ")");
  EXPECT_TRUE(fs::exists(dir / "out" / "motion.bvh"));
  fs::remove_all(dir);
}

TEST(Cli, LiftStreamEndedByCtrlCLiftsWhatCameAndMarksItIncomplete) {
  ExpectLiftStreamEndedBySignal("INT", "130", "Ctrl-C");
}

TEST(Cli, LiftStreamEndedBeforeAnyoneCameIsAnInterruptionWithNothingWritten) {
  // A detector that has sent nothing yet (a FIFO held open): SIGTERM is an
  // interruption (143), not the input error "nobody to lift" (3, until
  // session 22), and leaves no empty poses.partial.jsonl.
  const fs::path dir = testing::MakeTempDir("monocap-cli-stream-empty");
  const std::string script =
      "set -m; cd '" + dir.string() + "' && mkfifo live && { '" MONOCAP_CLI "' lift live "
      "--stream --image-size 640x480 -o out > log 2>&1 & p=$!; exec 3> live; "
      "for i in $(seq 1000); do [ -d out ] && break; sleep 0.01; done; sleep 0.5; "
      "kill -TERM $p; wait $p; echo $? > rc; exec 3>&-; }";
  std::ofstream(dir / "run.sh") << script << "\n";
  ASSERT_EQ(std::system(("bash '" + (dir / "run.sh").string() + "'").c_str()), 0);
  const std::string log = ReadTextFile(dir / "log");
  ASSERT_EQ(ReadTextFile(dir / "rc"), "143\n") << log;
  EXPECT_NE(log.find("stream ended by SIGTERM before anything could be lifted"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(dir / "out" / "poses.partial.jsonl"));
  EXPECT_FALSE(fs::exists(dir / "out" / "poses.jsonl"));
  fs::remove_all(dir);
}

TEST(Cli, LiftStreamEndedBySigtermLiftsWhatCameAndMarksItIncomplete) {
  ExpectLiftStreamEndedBySignal("TERM", "143", "SIGTERM");
}

TEST(Cli, TrackHeightGivesMetresAndTheSameImagePositions) {
  // --height-m scales the lengths from the marked frame and the root's scale
  // factor together: the 2D track is the same, the 3D in metres.
  const fs::path dir = testing::MakeTempDir("monocap-cli-track-height");
  WriteTrackInput(dir, 12);
  const std::string common = "track " + (dir / "frames").string() + " --init " +
                             (dir / "init.json").string() + " --focal-px 850 --no-overlay";
  std::string log;
  ASSERT_EQ(testing::RunCli(common + " -o " + (dir / "rel").string(), &log), 0) << log;
  ASSERT_EQ(testing::RunCli(common + " --height-m 1.8 -o " + (dir / "m").string(), &log), 0)
      << log;
  const PosesFile rel = ReadPosesJson(dir / "rel" / "poses.json");
  const PosesFile m = ReadPosesJson(dir / "m" / "poses.json");
  EXPECT_FALSE(rel.metric);
  EXPECT_TRUE(m.metric);
  EXPECT_NEAR(SkeletonFromJson(m.metadata_json["skeleton"], "poses.json").StandingHeight(), 1.8,
              1e-9);
  ASSERT_EQ(rel.frames.size(), m.frames.size());
  std::optional<double> ratio;
  for (size_t t = 0; t < rel.frames.size(); ++t)
    for (int j = 0; j < kNumJoints; ++j) {
      const JointEstimate& a = rel.frames[t].joints[j];
      const JointEstimate& b = m.frames[t].joints[j];
      ASSERT_EQ(a.valid, b.valid);
      if (!a.valid) continue;
      EXPECT_LT((a.image - b.image).norm(), 1e-3) << t << " " << JointName(j);
      if (!ratio) ratio = b.camera.z() / a.camera.z();
      EXPECT_NEAR(b.camera.z() / a.camera.z(), *ratio, 1e-6) << t << " " << JointName(j);
    }
  EXPECT_EQ(testing::RunCli(common + " --height-m 175 -o " + (dir / "cm").string(), &log), 3);
  EXPECT_NE(log.find("--height-m: 175"), std::string::npos) << log;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace monocap
