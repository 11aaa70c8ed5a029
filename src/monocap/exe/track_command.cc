// monocap track VIDEO --init INIT.json [--focal-px F | --fov-deg D] -o OUTDIR
//
// Markerless tracking (paper §5) from the joints marked on one frame:
// writes OUTDIR/poses.json, poses.csv, motion.bvh (WriteMotionOutputs; the
// per-joint match distance, search radius and poor flags per frame in
// metadata.tracking) and OUTDIR/overlay.mp4 (the morphed rectangles and the
// skeleton drawn on the video). A progress bar on stderr when it is a
// terminal; Ctrl-C stops cleanly: what is done is written with
// metadata.complete = false and the exit code is 130. docs/tracking.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "monocap/io/init_io.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/marking/keypoint_init.h"
#include "monocap/tracking/ensemble_tracker.h"
#include "monocap/tracking/track_video.h"
#include "monocap/tracking/tracker.h"
#include "monocap/util/error.h"
#include "monocap/util/format.h"
#include "monocap/util/stop_signals.h"
#include "monocap/video/video_source.h"
#include "options.h"
#include "progress.h"

namespace monocap::cli {
namespace {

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
  std::optional<double> height_m;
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

TrackerOptions MakeOptions(const TrackFlags& f) {
  // --matcher paper is the paper's whole method (TrackerOptions::Paper());
  // the other flags then change it one at a time.
  TrackerOptions o = MatcherFromName(f.matcher) == MatcherKind::kPaper ? TrackerOptions::Paper()
                                                                        : TrackerOptions();
  try {
    o.model = ProjectionModelFromName(f.model);
  } catch (const InputError& e) {
    ThrowInputError("--model: ", e.what());
  }
  // Radii given in pixels are used as given.
  if (f.search_floor) o.search_floor_px = *f.search_floor;
  if (f.search_ceiling) o.search_ceiling_px = *f.search_ceiling;
  if (f.search_floor || f.search_ceiling) o.scale_search_to_body = false;
  // Terms of the combined matcher's cost only: the paper's matcher scores the
  // histogram distance alone, so they changed nothing there (and were
  // recorded as applied until session 21).
  const auto combined_only = [&](const char* flag) {
    if (o.matcher != MatcherKind::kCombined)
      ThrowInputError(flag, ": a term of the combined matcher's cost; --matcher paper scores the "
                      "histogram distance alone");
  };
  if (f.hip_segment_weight) combined_only("--hip-segment-weight");
  if (f.hip_child_weight) combined_only("--hip-child-weight");
  if (f.background) combined_only("--background");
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
  TrackVideoOptions to;
  to.max_frames = f.max_frames;
  to.overlay_png_frames = f.overlay_frames;
  to.write_overlay = !f.no_overlay;
  if (f.max_frames < 0)
    ThrowInputError("--max-frames: ", f.max_frames, "; expected a number of frames (0: all)");
  for (int i : f.overlay_frames)
    if (i < 0) ThrowInputError("--overlay-frames: ", i, "; expected video frame numbers >= 0");
  if (f.lift == "sequence") to.lift = TrackLift::kSequence;
  else if (f.lift != "tracker")
    ThrowInputError("--lift: expected sequence or tracker, got '", f.lift, "'");
  if (f.lengths_from_video && f.lift != "sequence")
    ThrowInputError("--lengths-from-video: expected --lift sequence with it (the tracker "
                    "itself hangs every segment at the marked frame's length)");
  to.lengths_from_video = f.lengths_from_video;
  to.tracker = MakeOptions(f);
  to.ensemble.members = f.ensemble;
  if (const std::string e = to.ensemble.Check(); !e.empty()) ThrowInputError("--ensemble: ", e);
  if (f.ensemble > 1 && to.tracker.pixel_budget == 0)
    ThrowInputError("--ensemble ", f.ensemble, ": the members differ in the fast search's pixel "
                    "budget, so they need the fast search (not --exhaustive or the paper "
                    "matcher's exhaustive default; add --fast)");
  if (f.init_frame && *f.init_frame < 0)
    ThrowInputError("--init-frame: ", *f.init_frame, "; expected a frame number >= 0");
  CheckDetectorConfidence("--init-min-confidence", f.init_min_confidence);
  const std::optional<PersonRule> init_person =
      f.init_person ? std::optional(PersonRuleFlag("--init-person", *f.init_person))
                    : std::nullopt;
  {
    // Every output in the folder against the inputs (the video may be an
    // earlier run's overlay.mp4 in it).
    const std::filesystem::path out(f.out_dir);
    std::vector<NamedPath> outputs;
    for (const char* name : {"poses.json", "poses.csv", "motion.bvh", "overlay.mp4"})
      outputs.push_back({out / name, std::string("the output ") + name});
    RefuseOverlappingPaths(outputs, {{f.video, "video"}, {f.init, "--init file"},
                                     {f.skeleton_file, "--skeleton file"}});
  }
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
  if (init_person) init_read.people.rule = *init_person;
  const InitSource init_source = ReadInitSource(f.init, init_read, init_options);
  if (!init_source.from_keypoints && f.init_min_confidence)
    ThrowInputError(f.init, ": an initialisation file; --init-min-confidence applies to "
                    "keypoints only");
  if (!init_source.from_keypoints && f.init_person)
    ThrowInputError(f.init, ": an initialisation file; --init-person applies to keypoints "
                    "only");
  TrackVideoInput input;
  input.video_name = f.video;
  input.init = init_source.init;
  input.init_name = f.init;
  if (const auto& k = init_source.from_keypoints) {
    input.init_from_keypoints = nlohmann::json{{"format", init_source.keypoint_format},
                                               {"frame", k->init.frame},
                                               {"rule", k->rule},
                                               {"complete_frames", k->complete_frames},
                                               {"min_confidence", init_options.min_confidence}};
    if (init_source.people.frames > 0)
      (*input.init_from_keypoints)["people"] = init_source.people.ToJson();
  }
  input.camera = f.camera.Make(source->width(), source->height(), &input.camera_source);
  input.skeleton_source =
      f.skeleton_file.empty() ? "estimated from the marked frame (paper 4.1)" : f.skeleton_file;
  if (!f.skeleton_file.empty()) to.body.skeleton = ReadSkeletonFile(f.skeleton_file);
  if (f.height_m) {
    if (const std::string e = Skeleton::CheckHeightMetres(*f.height_m); !e.empty())
      ThrowInputError("--height-m: ", e);
    if (to.body.skeleton) {
      to.body.skeleton = to.body.skeleton->WithHeightMetres(*f.height_m);
    } else {
      to.body.height_m = f.height_m;
    }
    input.skeleton_source += ", scaled to a height of " + Fixed(*f.height_m, 2) + " m";
  }

  // Ctrl-C, SIGTERM or SIGHUP stops the run between frames (what is done is
  // written, marked incomplete; before the marked frame, nothing) until
  // tracking ends; then the usual action again (the outputs are written
  // atomically). The progress bar on stderr when it is a terminal.
  StopSignals stop;
  std::optional<ProgressBar> bar;
  TrackVideoCallbacks callbacks;
  callbacks.progress = [&](int done, int total) {
    if (!bar) bar.emplace(total);
    bar->Update(done);
  };
  callbacks.stop = [&] { return stop.Requested(); };
  callbacks.tracking_ended = [&] { stop.Restore(); };
  TrackVideoResult r;
  try {
    r = TrackVideo(*source, input, to, f.out_dir, callbacks);
  } catch (const Interrupted& e) {
    if (bar) bar->Finish();
    throw Interrupted(std::string(e.what()) + " (" + stop.Name() + ")", stop.ExitCode());
  } catch (...) {
    if (bar) bar->Finish();
    throw;
  }
  if (bar) {
    bar->Update(r.frames, true);
    bar->Finish();
  }

  if (const auto& k = init_source.from_keypoints)
    std::cout << "initialisation: frame " << k->init.frame << " of the " << init_source.keypoint_format
              << " keypoints (" << k->rule << ", " << k->complete_frames
              << " frames with all 16 joints detected), written as "
              << (std::filesystem::path(f.out_dir) / "init.json").string() << "\n";
  std::cout << r.tracking.BriefReport() << "\n"
            << "camera: f = " << input.camera.FocalPx() << " px (" << input.camera_source << ")\n"
            << "tracking: " << (r.frames - 1) << " frames in " << r.tracking_seconds << " s ("
            << r.TrackingFps() << " frames/s, excluding decoding; " << r.wall_seconds
            << " s in all)\n"
            << "wrote " << r.files.poses_json.string() << ", " << r.files.poses_csv.string()
            << ", " << r.files.motion_bvh.string()
            << (r.overlay_video ? ", " + r.overlay_video->string() : "")
            << (r.overlay_pngs_written.empty()
                    ? ""
                    : " and " + std::to_string(r.overlay_pngs_written.size()) +
                          " overlay_NNNNN.png")
            << "\n";
  for (int i : r.overlay_pngs_missing)
    std::cerr << "monocap: warning: --overlay-frames: frame " << i
              << " is not among the frames in poses.json (" << r.first_index << " to "
              << r.last_index << ": the marked frame and the " << r.frames - 1
              << " tracked after it); no image written for it\n";
  if (r.stopped)
    throw Interrupted("stopped by " + stop.Name() + " after " + std::to_string(r.frames) +
                          " frames (the marked frame and " + std::to_string(r.frames - 1) +
                          " tracked); partial results written (complete = false)",
                      stop.ExitCode());
}

}  // namespace

void RegisterTrackCommand(CLI::App& app) {
  auto f = std::make_shared<TrackFlags>();
  CLI::App* cmd = app.add_subcommand(
      "track", "Track the body through a video from joints marked on one frame (paper 5)");
  cmd->add_option("video", f->video, "Video file or folder of numbered images")->required();
  cmd->add_option("--init", f->init,
                  "init.json: the joints marked on the first frame; or another detector's "
                  "keypoints (OpenPose folder or file, COCO JSON, MMPose or OpenPifPaf predictions, YOLO labels, monocap keypoints JSON) to "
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
  cmd->add_option("--height-m", f->height_m,
                  "Performer's height in metres: the 3D comes out in metres (the lengths from "
                  "the marked frame, or --skeleton's, scaled to it)");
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
