#include "monocap/tracking/track_video.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <set>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "monocap/io/atomic_file.h"
#include "monocap/io/frame_spill.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/render/overlay.h"
#include "monocap/util/error.h"
#include "monocap/video/video_writer.h"

namespace monocap {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The per-joint tracking figures of every frame, kept compactly (a few
// hundred bytes a frame) until the end; what AddTo() writes is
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

// metadata.tracking's settings of the run.
void AddTrackerSettings(const TrackerOptions& o, nlohmann::json* tracking) {
  nlohmann::json& t = *tracking;
  t["matcher"] = MatcherName(o.matcher);
  t["search_floor_px"] = o.search_floor_px;
  t["search_ceiling_px"] = o.search_ceiling_px;
  t["exhaustive"] = o.coarse_step == 1 && o.pixel_budget == 0 && o.refine_candidates == 0;
  t["hip_segment_weight"] = o.hip_segment_weight;
  t["hip_child_weight"] = o.hip_child_weight;
  t["foreshortening_weight"] = o.foreshortening_weight;
  t["foreshortening_free"] = o.foreshortening_free;
  t["pelvis"] = o.rigid_pelvis ? "rigid" : "free";
  t["root_body_radius_px"] = o.root_body_radius_px;
  t["root_template_weight"] = o.root_template_weight;
  t["pixel_weight"] = o.pixel_weight;
  t["temporal_weight"] = o.temporal_weight;
  t["temporal_static_threshold"] = o.temporal_static_threshold;
  t["pixel_budget"] = o.pixel_budget;
  t["background"] = o.online_background;
  t["per_frame_root_scale"] = o.root_scale_tracking != RootScaleTracking::kConstant;
  t["root_scale"] = RootScaleTrackingName(o.root_scale_tracking);
  if (o.root_scale_tracking == RootScaleTracking::kTemplateAndBody) {
    t["root_body_scale_step"] = o.root_body_scale_step;
    t["root_body_scale_dead_zone"] = o.root_body_scale_dead_zone;
  }
}

std::string RootScaleModeOf(RootScaleTracking r) {
  switch (r) {
    case RootScaleTracking::kConstant: return "first-frame-reference";
    case RootScaleTracking::kTemplate: return "per-frame (template scale)";
    case RootScaleTracking::kTemplateAndBody: return "per-frame (template and torso agree)";
  }
  return "";
}

}  // namespace

std::string TrackVideoOptions::Check() const {
  if (const std::string e = tracker.Check(); !e.empty()) return "tracker: " + e;
  if (const std::string e = ensemble.Check(); !e.empty()) return "ensemble: " + e;
  if (ensemble.members > 1 && tracker.pixel_budget == 0)
    return "an ensemble's members differ in the fast search's pixel budget, so they need the "
           "fast search (not the exhaustive one)";
  if (max_frames < 0) return "max_frames must be >= 0 (0: all)";
  for (int i : overlay_png_frames)
    if (i < 0) return "overlay_png_frames must be video frame numbers >= 0";
  if (lengths_from_video && lift != TrackLift::kSequence)
    return "lengths_from_video needs the sequence lifter (lift kSequence): the tracker itself "
           "hangs every segment at the marked frame's length";
  return "";
}

TrackVideoResult TrackVideo(VideoSource& source, const TrackVideoInput& input,
                            const TrackVideoOptions& options, const std::filesystem::path& dir,
                            const TrackVideoCallbacks& callbacks) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("track options: ", e);
  const InitFile& init = input.init;
  const Camera& camera = input.camera;
  if (init.width != source.width() || init.height != source.height())
    ThrowInputError(input.init_name, ": image_size ", init.width, "x", init.height,
                    " differs from ", input.video_name, " (", source.width(), "x",
                    source.height(), ")");
  if (input.camera.width != source.width() || input.camera.height != source.height())
    ThrowInputError("camera: image size ", input.camera.width, "x", input.camera.height,
                    " differs from ", input.video_name, " (", source.width(), "x",
                    source.height(), ")");
  const auto t0 = Clock::now();

  // Frames before the marked one are skipped.
  VideoFrame frame;
  bool found = false;
  while (source.Next(&frame)) {
    if (callbacks.stop && callbacks.stop())
      throw Interrupted("stopped before the marked frame was reached; nothing written");
    if (frame.index == init.frame) {
      found = true;
      break;
    }
    if (frame.index > init.frame) break;
  }
  if (!found) {
    const auto& skipped = source.report().skipped_frames;
    if (std::find(skipped.begin(), skipped.end(), init.frame) != skipped.end())
      ThrowInputError(input.video_name, ": frame ", init.frame, " (the marked frame of ",
                      input.init_name, ") cannot be decoded; expected a readable image there");
    ThrowInputError(input.init_name, ": frame ", init.frame, " (the marked frame) is not in ",
                    input.video_name);
  }

  // The appearance model is built from the marked frame and the
  // initialisation's joints and widths: its faults are the initialisation's.
  std::optional<EnsembleTracker> made;
  try {
    made.emplace(frame.image, init, camera, options.tracker, options.body, options.ensemble);
  } catch (const InputError& e) {
    ThrowInputError(input.init_name, ": ", e.what());
  }
  EnsembleTracker& tracker = *made;
  const TrackerOptions& to = options.tracker;
  MakeOutputFolder(dir);
  // The widths the appearance model measured for those the init lacks.
  InitFile init_used = init;
  nlohmann::json measured = nlohmann::json::object();
  for (int s = 0; s < kNumSegments; ++s)
    if (const auto& w = tracker.member(0).model().segment(s).measured_width_px) {
      init_used.widths[s] = w;
      measured[std::string(SegmentName(s))] = *w;
    }
  // Made from keypoints: the initialisation used, to look at or correct
  // (monocap mark --from OUTDIR/init.json).
  if (input.init_from_keypoints) WriteInitFile(dir / "init.json", init_used);
  const double fps = source.fps() > 0 ? source.fps() : 30.0;
  TrackVideoResult result;
  std::unique_ptr<VideoWriter> overlay;
  if (options.write_overlay) {
    result.overlay_video = dir / "overlay.mp4";
    overlay = std::make_unique<VideoWriter>(*result.overlay_video, camera.width, camera.height,
                                            fps);
  }
  int total = source.frame_count() > 0 ? source.frame_count() - init.frame : -1;
  if (options.max_frames > 0)
    total = total > 0 ? std::min(total, options.max_frames) : options.max_frames;

  // What is kept of each tracked frame: its lifted pose, in a temporary
  // file in the output folder (LiftedFrameSpill, read back frame by frame
  // by the writers), and its per-joint tracking figures (TrackingArrays, a
  // few hundred bytes); the rectangles are drawn and dropped. Memory does
  // not grow with the video beyond those figures.
  LiftedFrameSpill spill(dir);
  LiftSummary lift_summary;  // as TrackResult::ToLiftResult() makes it
  TrackingArrays tracking;
  // kSequence: the tracked 2D, lifted again once tracking ends (a few
  // hundred bytes per frame).
  const bool relift = options.lift == TrackLift::kSequence;
  KeypointSequence tracked_2d;
  tracked_2d.width = camera.width;
  tracked_2d.height = camera.height;
  tracked_2d.fps = fps;
  tracked_2d.source = input.video_name + " (tracked)";
  const std::set<int> overlay_pngs(options.overlay_png_frames.begin(),
                                   options.overlay_png_frames.end());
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
        WritePngAtomically(file, canvas);
        pngs_written.insert(t.lifted.index);
      }
    }
    tracking.Add(t);
    lift_summary.clamped_joints += t.lifted.NumClamped();
    if (spill.size() == 0) {
      lift_summary.root_scale_first = t.lifted.root_scale;
      result.first_index = t.lifted.index;
    }
    result.last_index = t.lifted.index;
    spill.Add(t.lifted);
  };
  auto count = [&] { return static_cast<int>(spill.size()); };
  // An ensemble: which member gave each frame and how far apart they were.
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
  if (callbacks.progress) callbacks.progress(count(), total);

  while (options.max_frames <= 0 || count() < options.max_frames) {
    if (callbacks.stop && callbacks.stop()) {
      result.stopped = true;
      break;
    }
    if (!source.Next(&frame)) break;
    const auto a = Clock::now();
    EnsembleChoice choice;
    TrackedFrame tracked = tracker.Track(frame.image, frame.index, &choice);
    result.tracking_seconds += SecondsSince(a);
    keep(frame.image, tracked);
    note_choice(choice);
    if (callbacks.progress) callbacks.progress(count(), total);
  }
  // A stop asked for while the last frame was tracked counts too.
  if (!result.stopped && callbacks.stop && callbacks.stop()) result.stopped = true;
  if (callbacks.tracking_ended) callbacks.tracking_ended();

  lift_summary.frames = count();
  result.tracking = tracker.summary();
  result.frames = count();
  PosesMetadata meta;
  meta.source = input.video_name;
  meta.camera = camera;
  meta.skeleton = tracker.skeleton();
  meta.projection_model = ProjectionModelName(to.model);
  meta.sign_policy = "tracking: " + MatcherName(to.matcher);
  meta.root_scale_mode = RootScaleModeOf(to.root_scale_tracking);
  meta.fps = fps;
  meta.complete = !result.stopped;
  meta.extra["camera_source"] = input.camera_source;
  meta.extra["skeleton_source"] = input.skeleton_source;
  tracking.AddTo(&meta);
  nlohmann::json& t = meta.extra["tracking"];
  t["init"] = input.init_name;
  t["estimate_widths"] = to.estimate_missing_widths;
  if (to.estimate_missing_widths) t["estimated_widths_px"] = std::move(measured);
  if (input.init_from_keypoints) {
    t["init_from_keypoints"] = *input.init_from_keypoints;
    t["init_from_keypoints"]["init_file"] = "init.json";
  }
  AddTrackerSettings(to, &t);
  if (tracker.size() > 1)
    t["ensemble"] = {{"members", tracker.size()},
                     {"pixel_budgets", tracker.PixelBudgets()},
                     {"chosen", std::move(chosen)},
                     {"spread_px", std::move(spread)}};
  t["summary"] = {{"frames", result.frames},
                  {"poor_joints", result.tracking.poor_joints},
                  {"mean_match_distance", result.tracking.mean_match_distance},
                  {"tracking_seconds", result.tracking_seconds},
                  {"tracking_fps", result.TrackingFps()}};
  if (!source.report().skipped_frames.empty())
    meta.extra["video"] = {{"skipped_frames", source.report().skipped_frames}};
  t["lift"] = relift ? "sequence" : "tracker";
  // kSequence: the 3D from the tracked 2D by the sequence lifter (depth
  // signs over the whole video, the root's depth per frame), with the
  // tracker's skeleton, camera and projection model; the tracking figures
  // above stay the tracker's.
  std::optional<LiftedFrameSpill> lifted;
  if (relift) {
    SequenceLiftOptions so;
    so.model = to.model;
    Skeleton lengths = tracker.skeleton();
    if (options.lengths_from_video) {
      // From the tracked 2D, at the marked frame's standing height.
      lengths = EstimateLengthsByLifting(tracked_2d, tracker.skeleton(), camera, so);
      so.UseEstimatedLengths();
      meta.skeleton = lengths;
      meta.extra["skeleton_source"] =
          input.skeleton_source +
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
  result.files =
      WriteMotionOutputs(dir, relift ? lifted->Source() : spill.Source(), lift_summary, meta);
  if (overlay) overlay->Close();
  result.overlay_pngs_written.assign(pngs_written.begin(), pngs_written.end());
  for (int i : overlay_pngs)
    if (!pngs_written.count(i)) result.overlay_pngs_missing.push_back(i);
  result.wall_seconds = SecondsSince(t0);
  return result;
}

}  // namespace monocap
