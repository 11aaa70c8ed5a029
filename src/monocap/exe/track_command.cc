// monocap track VIDEO --init INIT.json [--focal-px F | --fov-deg D] -o OUTDIR
//
// Markerless tracking (paper §5) from the joints marked on one frame:
// writes OUTDIR/poses.json, poses.csv, motion.bvh (WriteMotionOutputs; the
// per-joint match distance, search radius and poor flags per frame in
// metadata.tracking) and OUTDIR/overlay.mp4 (the morphed rectangles and the
// skeleton drawn on the video). A progress bar on stderr when it is a
// terminal; Ctrl-C stops cleanly: what is done is written with
// metadata.complete = false and the exit code is 130. docs/tracking.md.
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "monocap/io/frame_spill.h"
#include "monocap/io/init_io.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/marking/keypoint_init.h"
#include "monocap/render/overlay.h"
#include "monocap/tracking/ensemble_tracker.h"
#include "monocap/tracking/tracker.h"
#include "monocap/util/error.h"
#include "monocap/video/video_source.h"
#include "monocap/video/video_writer.h"
#include "options.h"

namespace monocap::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void OnSigint(int) { g_interrupted = 1; }

struct TrackFlags {
  std::string video;
  std::string init;
  std::optional<int> init_frame;  // keypoints as --init: the frame to start from
  std::optional<double> init_min_confidence;  // keypoints as --init
  std::optional<std::string> init_person;     // keypoints as --init
  bool estimate_widths = false;  // widths the init lacks measured on its frame
  CameraFlags camera;
  std::string out_dir;
  std::string model = "perspective";
  std::string matcher = "combined";
  std::string skeleton_file;
  std::optional<double> search_floor, search_ceiling;
  std::optional<double> hip_segment_weight, hip_child_weight;
  std::optional<double> foreshortening_weight;
  std::string pelvis;
  int max_frames = 0;
  std::string root;  // constant | per-frame | body (empty: constant)
  bool exhaustive = false;
  bool fast = false;
  bool background = false;
  bool no_overlay = false;
  std::vector<int> overlay_frames;  // frames also written as overlay_NNNNN.png
  std::string lift = "tracker";  // tracker | sequence
  bool lengths_from_video = false;  // --lift sequence only
  int ensemble = 1;  // trackers combined frame by frame (EnsembleTracker)
  std::optional<int> pixel_budget;  // the fast search's first stage, per segment
};

std::string Clock(double seconds) {
  if (!(seconds >= 0) || seconds > 359999) return "--:--";
  const int s = static_cast<int>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%d:%02d:%02d", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%02d:%02d", s / 60, s % 60);
  return buf;
}

class ProgressBar {
 public:
  explicit ProgressBar(int total) : total_(total), enabled_(isatty(STDERR_FILENO)) {
    start_ = std::chrono::steady_clock::now();
  }
  void Update(int done, bool force = false) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double fps = elapsed > 0 ? done / elapsed : 0.0;
    std::string bar;
    std::string count = std::to_string(done);
    std::string left = "--:--";
    if (total_ > 0) {
      const int width = 30;
      const int fill = std::min(width, static_cast<int>(static_cast<double>(done) / total_ * width));
      bar = "[" + std::string(fill, '=') + std::string(width - fill, ' ') + "] ";
      count += "/" + std::to_string(total_);
      if (fps > 0) left = Clock((total_ - done) / fps);
    }
    std::fprintf(stderr, "\r%sframe %s  %.1f fps  %s left   ", bar.c_str(), count.c_str(), fps,
                 left.c_str());
    std::fflush(stderr);
  }
  void Finish() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  int total_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_;
};

// The per-joint tracking figures of every frame, kept compactly (a few
// hundred bytes a frame) until the end; ToJson() is
// TrackingMetadataJson(frames) of the same frames (tracking/tracker.h).
struct TrackingArrays {
  std::vector<int> frame_index;
  std::vector<std::array<double, kNumJoints>> match_distance, search_radius, cost;
  std::vector<std::array<bool, kNumJoints>> poor;

  void Add(const TrackedFrame& t) {
    frame_index.push_back(t.lifted.index);
    auto& d = match_distance.emplace_back();
    auto& r = search_radius.emplace_back();
    auto& c = cost.emplace_back();
    auto& p = poor.emplace_back();
    for (int k = 0; k < kNumJoints; ++k) {
      d[k] = t.tracks[k].match_distance;
      r[k] = t.tracks[k].search_radius;
      c[k] = t.tracks[k].cost;
      p[k] = t.tracks[k].poor;
    }
  }

  // metadata.tracking's "joints" (here) and per-frame arrays (streamed by
  // the writer from these vectors, which must outlive `meta`).
  void AddTo(PosesMetadata* meta) const {
    nlohmann::json names = nlohmann::json::array();
    for (int k = 0; k < kNumJoints; ++k) names.push_back(std::string(JointName(k)));
    meta->extra["tracking"]["joints"] = std::move(names);
    const size_t n = frame_index.size();
    auto add = [&](const char* name, std::function<nlohmann::json(size_t)> element) {
      meta->streamed_arrays.push_back({std::string("/tracking/") + name, n, std::move(element)});
    };
    add("frame_index", [this](size_t i) { return nlohmann::json(frame_index[i]); });
    add("match_distance", [this](size_t i) { return nlohmann::json(match_distance[i]); });
    add("search_radius", [this](size_t i) { return nlohmann::json(search_radius[i]); });
    add("poor", [this](size_t i) { return nlohmann::json(poor[i]); });
    add("cost", [this](size_t i) { return nlohmann::json(cost[i]); });
  }
};

TrackerOptions MakeOptions(const TrackFlags& f) {
  // --matcher paper is the paper's whole method (TrackerOptions::Paper());
  // the other flags then change it one at a time.
  TrackerOptions o = MatcherFromName(f.matcher) == MatcherKind::kPaper ? TrackerOptions::Paper()
                                                                        : TrackerOptions();
  if (f.model == "perspective") o.model = ProjectionModel::kPerspective;
  else if (f.model == "orthographic") o.model = ProjectionModel::kScaledOrthographic;
  else ThrowInputError("--model: expected perspective or orthographic, got '", f.model, "'");
  // Radii given in pixels are used as given.
  if (f.search_floor) o.search_floor_px = *f.search_floor;
  if (f.search_ceiling) o.search_ceiling_px = *f.search_ceiling;
  if (f.search_floor || f.search_ceiling) o.scale_search_to_body = false;
  if (f.hip_segment_weight) o.hip_segment_weight = *f.hip_segment_weight;
  if (f.hip_child_weight) o.hip_child_weight = *f.hip_child_weight;
  if (f.foreshortening_weight) {
    if (!(std::isfinite(*f.foreshortening_weight) && *f.foreshortening_weight >= 0))
      ThrowInputError("--foreshortening-weight: ", *f.foreshortening_weight,
                      "; expected a non-negative weight (0 turns the prior off)");
    if (o.matcher != MatcherKind::kCombined)
      ThrowInputError("--foreshortening-weight: a term of the combined matcher's cost; --matcher "
                      "paper scores the histogram distance alone");
    o.foreshortening_weight = *f.foreshortening_weight;
  }
  if (f.pelvis == "rigid" && o.matcher != MatcherKind::kCombined)
    ThrowInputError("--pelvis rigid: the rigid pelvis is the combined matcher's; --matcher paper "
                    "searches each hip on its own");
  if (f.pelvis == "rigid") o.rigid_pelvis = true;
  else if (f.pelvis == "free") o.rigid_pelvis = false;
  else if (!f.pelvis.empty())
    ThrowInputError("--pelvis: expected rigid or free, got '", f.pelvis, "'");
  if (!f.root.empty()) {
    o.root_scale_tracking = RootScaleTrackingFromName(f.root);
    if (o.root_scale_tracking == RootScaleTracking::kTemplateAndBody &&
        o.matcher != MatcherKind::kCombined)
      ThrowInputError("--root body: the torso's fit uses the combined matcher's terms; with "
                      "--matcher paper use --root constant or per-frame");
  }
  if (f.background) o.online_background = true;
  if (f.exhaustive) {
    o.coarse_step = 1;
    o.pixel_budget = 0;
    o.refine_candidates = 0;
  }
  if (f.fast) {
    const TrackerOptions d;
    o.coarse_step = d.coarse_step;
    o.pixel_budget = d.pixel_budget;
    o.refine_candidates = d.refine_candidates;
    o.refine_pixel_budget = d.refine_pixel_budget;
  }
  if (f.pixel_budget) {
    // The exhaustive search (--exhaustive, or the paper matcher without
    // --fast) scores every model pixel at every grid point.
    if (o.pixel_budget == 0)
      ThrowInputError("--pixel-budget: the exhaustive search scores every model pixel (",
                      f.exhaustive ? "--exhaustive" : "the paper matcher's default; add --fast",
                      ")");
    if (*f.pixel_budget < 1)
      ThrowInputError("--pixel-budget: ", *f.pixel_budget, "; expected a number of pixels >= 1");
    o.pixel_budget = *f.pixel_budget;
  }
  o.estimate_missing_widths = f.estimate_widths;
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("track options: ", e);
  return o;
}

void RunTrack(const TrackFlags& f) {
  if (f.max_frames < 0)
    ThrowInputError("--max-frames: ", f.max_frames, "; expected a number of frames (0: all)");
  for (int i : f.overlay_frames)
    if (i < 0) ThrowInputError("--overlay-frames: ", i, "; expected video frame numbers >= 0");
  if (f.lift != "sequence" && f.lift != "tracker")
    ThrowInputError("--lift: expected sequence or tracker, got '", f.lift, "'");
  if (f.lengths_from_video && f.lift != "sequence")
    ThrowInputError("--lengths-from-video: expected --lift sequence with it (the tracker "
                    "itself hangs every segment at the marked frame's length)");
  const TrackerOptions options = MakeOptions(f);
  EnsembleOptions ensemble;
  ensemble.members = f.ensemble;
  if (const std::string e = ensemble.Check(); !e.empty()) ThrowInputError("--ensemble: ", e);
  if (f.ensemble > 1 && options.pixel_budget == 0)
    ThrowInputError("--ensemble ", f.ensemble, ": the members differ in the fast search's pixel "
                    "budget, so they need the fast search (not --exhaustive or the paper "
                    "matcher's exhaustive default; add --fast)");
  if (f.init_frame && *f.init_frame < 0)
    ThrowInputError("--init-frame: ", *f.init_frame, "; expected a frame number >= 0");
  CheckDetectorConfidence("--init-min-confidence", f.init_min_confidence);
  std::unique_ptr<VideoSource> source = VideoSource::Open(f.video);
  // --init: an initialisation file, or another detector's keypoints (the
  // video's size and rate for formats that lack them).
  KeypointReadOptions init_read;
  init_read.image_width = source->width();
  init_read.image_height = source->height();
  if (source->fps() > 0) init_read.fps = source->fps();
  KeypointInitOptions init_options;
  init_options.frame = f.init_frame;
  if (f.init_min_confidence) init_options.min_confidence = *f.init_min_confidence;
  if (f.init_person) init_read.people.rule = PersonRuleFlag("--init-person", *f.init_person);
  const InitSource init_source = ReadInitSource(f.init, init_read, init_options);
  if (!init_source.from_keypoints && f.init_min_confidence)
    ThrowInputError(f.init, ": an initialisation file; --init-min-confidence applies to "
                    "keypoints only");
  if (!init_source.from_keypoints && f.init_person)
    ThrowInputError(f.init, ": an initialisation file; --init-person applies to keypoints "
                    "only");
  const InitFile& init = init_source.init;
  std::string camera_how;
  const Camera camera = f.camera.Make(source->width(), source->height(), &camera_how);
  if (init.width != source->width() || init.height != source->height())
    ThrowInputError(f.init, ": image_size ", init.width, "x", init.height, " differs from ",
                    f.video, " (", source->width(), "x", source->height(), ")");
  InitialBodyOptions body_options;
  if (!f.skeleton_file.empty()) body_options.skeleton = ReadSkeletonFile(f.skeleton_file);

  // Frames before the marked one are skipped.
  VideoFrame frame;
  bool found = false;
  while (source->Next(&frame)) {
    if (frame.index == init.frame) {
      found = true;
      break;
    }
    if (frame.index > init.frame) break;
  }
  if (!found)
    ThrowInputError(f.init, ": frame ", init.frame, " (the marked frame) is not in ", f.video);

  // The appearance model is built from the marked frame and the init
  // file's joints and widths: its faults are the init file's.
  std::optional<EnsembleTracker> made;
  try {
    made.emplace(frame.image, init, camera, options, body_options, ensemble);
  } catch (const InputError& e) {
    ThrowInputError(f.init, ": ", e.what());
  }
  EnsembleTracker& tracker = *made;
  MakeOutputDir(f.out_dir);
  const std::filesystem::path dir(f.out_dir);
  // --estimate-widths: the widths the appearance model measured for those
  // the init lacks.
  InitFile init_used = init;
  for (int s = 0; s < kNumSegments; ++s)
    if (const auto& w = tracker.member(0).model().segment(s).measured_width_px)
      init_used.widths[s] = w;
  // Made from keypoints: the initialisation used, to look at or correct
  // (monocap mark --from OUTDIR/init.json).
  if (init_source.from_keypoints) WriteInitFile(dir / "init.json", init_used);
  const double fps = source->fps() > 0 ? source->fps() : 30.0;
  std::unique_ptr<VideoWriter> overlay;
  if (!f.no_overlay)
    overlay = std::make_unique<VideoWriter>(dir / "overlay.mp4", camera.width, camera.height, fps);

  int total = source->frame_count() > 0 ? source->frame_count() - init.frame : -1;
  if (f.max_frames > 0) total = total > 0 ? std::min(total, f.max_frames) : f.max_frames;

  // What is kept of each tracked frame: its lifted pose, in a temporary
  // file in the output folder (LiftedFrameSpill, read back frame by frame
  // by the writers), and its per-joint tracking figures (TrackingArrays, a
  // few hundred bytes); the rectangles are drawn and dropped. Memory does
  // not grow with the video beyond those figures.
  LiftedFrameSpill spill(dir);
  LiftSummary lift_summary;  // as TrackResult::ToLiftResult() makes it
  TrackingArrays tracking;
  // --lift sequence: the tracked 2D, lifted again once tracking ends (a few
  // hundred bytes per frame).
  const bool relift = f.lift == "sequence";  // f.lift checked above
  KeypointSequence tracked_2d;
  tracked_2d.width = camera.width;
  tracked_2d.height = camera.height;
  tracked_2d.fps = fps;
  tracked_2d.source = f.video + " (tracked)";
  const std::set<int> overlay_pngs(f.overlay_frames.begin(), f.overlay_frames.end());
  std::set<int> pngs_written;
  auto keep = [&](const cv::Mat& image, const TrackedFrame& t) {
    if (relift) tracked_2d.frames.push_back(t.Keypoints());
    const bool png = overlay_pngs.count(t.lifted.index) > 0;
    if (overlay || png) {
      cv::Mat canvas = image.clone();
      DrawOverlay(canvas, t.ImagePoints(), t.rectangles, t.PoorFlags());
      if (overlay) overlay->Write(canvas);
      if (png) {
        char name[32];
        std::snprintf(name, sizeof(name), "overlay_%05d.png", t.lifted.index);
        const std::filesystem::path file = dir / name;
        if (!cv::imwrite(file.string(), canvas))
          ThrowInputError(file.string(), ": cannot write the image");
        pngs_written.insert(t.lifted.index);
      }
    }
    tracking.Add(t);
    lift_summary.clamped_joints += t.lifted.NumClamped();
    if (spill.size() == 0) lift_summary.root_scale_first = t.lifted.root_scale;
    spill.Add(t.lifted);
  };
  auto count = [&] { return static_cast<int>(spill.size()); };
  // --ensemble: which member gave each frame and how far apart they were.
  nlohmann::json chosen = nlohmann::json::array(), spread = nlohmann::json::array();
  auto note_choice = [&](const EnsembleChoice& c) {
    if (tracker.size() == 1) return;
    chosen.push_back(c.chosen);
    nlohmann::json row = nlohmann::json::array();
    for (double d : c.spread_px) row.push_back(d);
    spread.push_back(std::move(row));
  };
  keep(frame.image, tracker.InitialFrame());
  note_choice(EnsembleChoice{});  // the marks

  g_interrupted = 0;
  auto previous = std::signal(SIGINT, OnSigint);
  ProgressBar bar(total);
  const auto t0 = std::chrono::steady_clock::now();
  double tracking_seconds = 0;
  bool interrupted = false;
  try {
    while (f.max_frames <= 0 || count() < f.max_frames) {
      if (g_interrupted) {
        interrupted = true;
        break;
      }
      if (!source->Next(&frame)) break;
      const auto a = std::chrono::steady_clock::now();
      EnsembleChoice choice;
      TrackedFrame tracked = tracker.Track(frame.image, frame.index, &choice);
      tracking_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
      keep(frame.image, tracked);
      note_choice(choice);
      bar.Update(count());
    }
  } catch (...) {
    std::signal(SIGINT, previous);
    bar.Finish();
    throw;
  }
  if (g_interrupted) interrupted = true;
  std::signal(SIGINT, previous);
  bar.Update(count(), true);
  bar.Finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  lift_summary.frames = count();
  const TrackSummary summary = tracker.summary();
  const size_t num_frames = spill.size();
  PosesMetadata meta;
  meta.source = f.video;
  meta.camera = camera;
  meta.skeleton = tracker.skeleton();
  meta.projection_model = ProjectionModelName(options.model);
  meta.sign_policy = "tracking: " + MatcherName(options.matcher);
  switch (options.root_scale_tracking) {
    case RootScaleTracking::kConstant: meta.root_scale_mode = "first-frame-reference"; break;
    case RootScaleTracking::kTemplate: meta.root_scale_mode = "per-frame (template scale)"; break;
    case RootScaleTracking::kTemplateAndBody:
      meta.root_scale_mode = "per-frame (template and torso agree)";
      break;
  }
  meta.fps = fps;
  meta.complete = !interrupted;
  meta.extra["camera_source"] = camera_how;
  meta.extra["skeleton_source"] =
      f.skeleton_file.empty() ? "estimated from the marked frame (paper 4.1)" : f.skeleton_file;
  tracking.AddTo(&meta);
  meta.extra["tracking"]["init"] = f.init;
  meta.extra["tracking"]["estimate_widths"] = options.estimate_missing_widths;
  if (options.estimate_missing_widths) {
    nlohmann::json measured = nlohmann::json::object();
    for (int s = 0; s < kNumSegments; ++s)
      if (const auto& w = tracker.member(0).model().segment(s).measured_width_px)
        measured[std::string(SegmentName(s))] = *w;
    meta.extra["tracking"]["estimated_widths_px"] = measured;
  }
  if (const auto& k = init_source.from_keypoints) {
    meta.extra["tracking"]["init_from_keypoints"] = {
        {"format", init_source.keypoint_format}, {"frame", init.frame}, {"rule", k->rule},
        {"complete_frames", k->complete_frames}, {"min_confidence", init_options.min_confidence},
        {"init_file", "init.json"}};
    if (init_source.people.frames > 0)
      meta.extra["tracking"]["init_from_keypoints"]["people"] = init_source.people.ToJson();
  }
  meta.extra["tracking"]["matcher"] = MatcherName(options.matcher);
  meta.extra["tracking"]["search_floor_px"] = options.search_floor_px;
  meta.extra["tracking"]["search_ceiling_px"] = options.search_ceiling_px;
  meta.extra["tracking"]["exhaustive"] = f.exhaustive;
  meta.extra["tracking"]["hip_segment_weight"] = options.hip_segment_weight;
  meta.extra["tracking"]["hip_child_weight"] = options.hip_child_weight;
  meta.extra["tracking"]["foreshortening_weight"] = options.foreshortening_weight;
  meta.extra["tracking"]["foreshortening_free"] = options.foreshortening_free;
  meta.extra["tracking"]["pelvis"] = options.rigid_pelvis ? "rigid" : "free";
  meta.extra["tracking"]["root_body_radius_px"] = options.root_body_radius_px;
  meta.extra["tracking"]["root_template_weight"] = options.root_template_weight;
  meta.extra["tracking"]["pixel_weight"] = options.pixel_weight;
  meta.extra["tracking"]["temporal_weight"] = options.temporal_weight;
  meta.extra["tracking"]["temporal_static_threshold"] = options.temporal_static_threshold;
  meta.extra["tracking"]["pixel_budget"] = options.pixel_budget;
  meta.extra["tracking"]["background"] = options.online_background;
  meta.extra["tracking"]["per_frame_root_scale"] =
      options.root_scale_tracking != RootScaleTracking::kConstant;
  meta.extra["tracking"]["root_scale"] = RootScaleTrackingName(options.root_scale_tracking);
  if (options.root_scale_tracking == RootScaleTracking::kTemplateAndBody) {
    meta.extra["tracking"]["root_body_scale_step"] = options.root_body_scale_step;
    meta.extra["tracking"]["root_body_scale_dead_zone"] = options.root_body_scale_dead_zone;
  }
  if (tracker.size() > 1)
    meta.extra["tracking"]["ensemble"] = {{"members", tracker.size()},
                                          {"pixel_budgets", tracker.PixelBudgets()},
                                          {"chosen", std::move(chosen)},
                                          {"spread_px", std::move(spread)}};
  meta.extra["tracking"]["summary"] = {
      {"frames", static_cast<int>(num_frames)},
      {"poor_joints", summary.poor_joints},
      {"mean_match_distance", summary.mean_match_distance},
      {"tracking_seconds", tracking_seconds},
      {"tracking_fps", tracking_seconds > 0 ? (num_frames - 1) / tracking_seconds : 0.0}};
  if (!source->report().skipped_frames.empty())
    meta.extra["video"] = {{"skipped_frames", source->report().skipped_frames}};
  meta.extra["tracking"]["lift"] = f.lift;
  // --lift sequence: the 3D from the tracked 2D by the sequence lifter
  // (depth signs over the whole video, the root's depth per frame), with the
  // tracker's skeleton, camera and projection model; the tracking figures
  // above stay the tracker's.
  std::optional<LiftedFrameSpill> lifted;
  if (relift) {
    SequenceLiftOptions so;
    so.model = options.model;
    Skeleton lengths = tracker.skeleton();
    if (f.lengths_from_video) {
      // From the tracked 2D, at the marked frame's standing height.
      lengths = EstimateLengthsByLifting(tracked_2d, tracker.skeleton(), camera, so);
      so.UseEstimatedLengths();
      meta.skeleton = lengths;
      meta.extra["skeleton_source"] =
          meta.extra["skeleton_source"].get<std::string>() +
          "; for the 3D, proportions estimated from the tracked video and refined by a lifting";
    }
    SequenceLiftReport report;
    lifted.emplace(dir);
    lift_summary = LiftSequenceInChunks(tracked_2d, lengths, camera, so,
                                        [&](LiftedFrame&& fr) { lifted->Add(fr); }, &report);
    std::vector<KeypointFrame>().swap(tracked_2d.frames);
    meta.sign_policy = SequenceSignModeName(so.signs) + " (sequence lifter, on the tracked 2D)";
    meta.root_scale_mode = RootDepthModeName(so.root);
    nlohmann::json method = so.ToJson();
    method["decided_by_anatomy"] = report.decided_by_anatomy;
    method["decisions"] = report.decisions;
    meta.extra["method"] = method;
  }
  const MotionOutputFiles files =
      WriteMotionOutputs(dir, relift ? lifted->Source() : spill.Source(), lift_summary, meta);
  if (overlay) overlay->Close();

  std::cout << summary.BriefReport() << "\n"
            << "camera: f = " << camera.FocalPx() << " px (" << camera_how << ")\n"
            << "tracking: " << (num_frames - 1) << " frames in " << tracking_seconds << " s ("
            << (tracking_seconds > 0 ? (num_frames - 1) / tracking_seconds : 0.0)
            << " frames/s, excluding decoding; " << wall << " s in all)\n"
            << "wrote " << files.poses_json.string() << ", " << files.poses_csv.string() << ", "
            << files.motion_bvh.string() << (overlay ? ", " + (dir / "overlay.mp4").string() : "")
            << (pngs_written.empty() ? "" : " and " + std::to_string(pngs_written.size()) +
                                                " overlay_NNNNN.png")
            << "\n";
  for (int i : overlay_pngs)
    if (!pngs_written.count(i))
      std::cerr << "monocap: warning: --overlay-frames: frame " << i << " is not among the "
                << num_frames << " tracked frames (from the marked frame " << init.frame
                << " on); no image written for it\n";
  if (interrupted)
    throw Interrupted("stopped after " + std::to_string(num_frames) +
                      " frames; partial results written (complete = false)");
}

}  // namespace

void RegisterTrackCommand(CLI::App& app) {
  auto f = std::make_shared<TrackFlags>();
  CLI::App* cmd = app.add_subcommand(
      "track", "Track the body through a video from joints marked on one frame (paper 5)");
  cmd->add_option("video", f->video, "Video file or folder of numbered images")->required();
  cmd->add_option("--init", f->init,
                  "init.json: the joints marked on the first frame; or another detector's "
                  "keypoints (OpenPose folder or file, COCO JSON, monocap keypoints JSON) to "
                  "start from automatically")
      ->required();
  cmd->add_option("--init-frame", f->init_frame,
                  "Keypoints as --init: the frame to start from (default: the first in which all "
                  "16 joints are detected)");
  cmd->add_flag("--estimate-widths", f->estimate_widths,
               "Widths the initialisation lacks (all of them for keypoints) measured on its frame "
               "(limbs and neck) instead of the default proportions");
  cmd->add_option("--init-min-confidence", f->init_min_confidence,
                  "Keypoints as --init: the detector confidence each joint needs (default 0.3)");
  cmd->add_option("--init-person", f->init_person,
                  "Keypoints of several people as --init: follow (the performer followed from "
                  "the first frame's largest person; default) or largest (each frame's largest)");
  f->camera.Add(*cmd);
  cmd->add_option("-o,--out", f->out_dir, "Output folder")->required();
  cmd->add_option("--model", f->model, "Projection model: perspective, orthographic (6.4)")
      ->capture_default_str();
  cmd->add_option("--matcher", f->matcher,
                  "paper (Eq. 16-17 histogram only) or combined (histogram + pixels + children "
                  "+ priors)")
      ->capture_default_str();
  cmd->add_option("--search-floor", f->search_floor,
                  "Smallest search radius h, pixels (default 4 for a person 400 px tall, "
                  "scaled with the person)");
  cmd->add_option("--search-ceiling", f->search_ceiling,
                  "Largest search radius h, pixels (default 24 for a person 400 px tall, "
                  "scaled with the person)");
  cmd->add_option("--hip-segment-weight", f->hip_segment_weight,
                  "Weight of the hip segments' own match terms (combined matcher; default 1; "
                  "0 with --hip-child-weight 1 finds each hip through its thigh)");
  cmd->add_option("--hip-child-weight", f->hip_child_weight,
                  "Weight of the thigh's term when a hip joint is searched (combined matcher; "
                  "default 0.5, the other segments' child weight)");
  cmd->add_option("--foreshortening-weight", f->foreshortening_weight,
                  "Weight of the prior against segments pointing at the camera (combined "
                  "matcher; default 4, 0 turns it off): a candidate more than 30 degrees out of "
                  "the image plane pays it times the square of |dz| / L - 0.5");
  cmd->add_option("--pelvis", f->pelvis,
                  "The hips: rigid (one girdle with the marked frame's shape, turned as one) or "
                  "free (each hip searched on its own); default: the matcher's");
  cmd->add_option("--max-frames", f->max_frames, "Stop after this many frames (0: all)")
      ->capture_default_str();
  cmd->add_option("--skeleton", f->skeleton_file,
                  "Skeleton file with the performer's lengths (default: from the marked frame, "
                  "paper 4.1)");
  cmd->add_option("--root", f->root,
                  "Root scale factor: constant (the first frame's, paper 5), per-frame "
                  "(template scale search) or body (per frame where the template's scale and "
                  "the torso's fit agree: a person walking toward or away from the camera); "
                  "default: constant");
  auto* ex = cmd->add_flag("--exhaustive", f->exhaustive,
                           "Exhaustive search: every grid point, every model pixel (the paper's "
                           "search; slow)");
  cmd->add_flag("--fast", f->fast,
                "Fast two-stage search (the default's) also for --matcher paper")
      ->excludes(ex);
  cmd->add_flag("--background", f->background,
                "Static camera: learn the background from the first frame and penalise "
                "segments placed on it (combined matcher)");
  cmd->add_flag("--no-overlay", f->no_overlay, "Do not write overlay.mp4");
  cmd->add_option("--overlay-frames", f->overlay_frames,
                  "Also write these frames of the overlay as OUTDIR/overlay_NNNNN.png (video "
                  "frame numbers, comma-separated; with or without --no-overlay)")
      ->delimiter(',');
  cmd->add_option("--lift", f->lift,
                  "3D from: tracker (the tracker's own per-frame 3D, the paper's) or sequence "
                  "(the tracked 2D lifted again by the sequence lifter: depth signs over the "
                  "whole video, the root's depth per frame; docs/tracking.md 4.2)")
      ->capture_default_str();
  cmd->add_flag("--lengths-from-video", f->lengths_from_video,
                "With --lift sequence: the 3D with the performer's proportions estimated from "
                "the tracked 2D of the whole video (as lift --lengths-from-video), not the "
                "marked frame's");
  cmd->add_option("--pixel-budget", f->pixel_budget,
                  "Model pixels per segment scored at each grid point of the fast search's "
                  "first stage (default 64)");
  cmd->add_option("--ensemble", f->ensemble,
                  "Track with this many trackers, differing only in the fast search's pixel "
                  "budget, and keep per frame the one nearest their per-joint median (slower by "
                  "about that factor over the cores; docs/tracking.md 3.3)")
      ->capture_default_str();
  cmd->callback([f] { RunTrack(*f); });
}

}  // namespace monocap::cli
