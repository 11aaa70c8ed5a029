// monocap baselines VIDEO --init INIT.json --truth TRUTH.json -o OUTDIR
//   [--methods csrt,kcf,lk,dis,still] [--threads 1] [--scale 1]
//   [--add NAME=PATH/poses.json ...]
// Runs the per-joint baseline trackers, writes OUTDIR/<method>/poses.json,
// and the comparison table OUTDIR/baselines.md / baselines.json (with any
// existing runs given by --add as extra columns). docs/baselines.md.
#include <algorithm>
#include <climits>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include <opencv2/core.hpp>

#include "commands.h"
#include "monocap/baselines/baseline_report.h"
#include "monocap/baselines/point_trackers.h"
#include "monocap/eval/pose2sim.h"
#include "monocap/io/atomic_file.h"
#include "monocap/io/init_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/util/error.h"
#include "monocap/video/video_source.h"
#include "options.h"
#include "progress.h"

namespace monocap::cli {
namespace {

struct BaselinesFlags {
  std::string video;
  std::string init;
  std::string truth;
  std::string out_dir;
  std::string methods = "csrt,kcf,lk,dis,still";
  int threads = 1;
  double scale = 1.0;
  int max_frames = -1;
  double height_px = 0.0;
  double lost_fraction = 0.15;
  std::vector<std::string> add;
  BaselineOptions trackers;
};

void RunBaselinesCommand(const BaselinesFlags& f) {
  // OpenCV's pool crashed at 70000 threads; more than 256 is a typing error.
  if (f.threads < 1 || f.threads > 256)
    ThrowInputError("--threads: expected 1 to 256 OpenCV threads, got ", f.threads);
  // The flags named before the library's checks, which name its fields.
  const BaselineOptions& t = f.trackers;
  if (!(t.box_fraction > 0 && t.box_fraction <= 1))
    ThrowInputError("--box-fraction: ", t.box_fraction,
                    "; expected a fraction of the person's height, more than 0 and at most 1");
  if (t.lk_window_px < 5 || t.lk_window_px > 255 || t.lk_window_px % 2 == 0)
    ThrowInputError("--lk-window: ", t.lk_window_px, "; expected an odd number of pixels, 5 to 255");
  if (t.lk_levels < 1 || t.lk_levels > 8)
    ThrowInputError("--lk-levels: ", t.lk_levels, "; expected 1 to 8 pyramid levels");
  if (t.dis_preset != "medium" && t.dis_preset != "fast" && t.dis_preset != "ultrafast")
    ThrowInputError("--dis-preset: \"", t.dis_preset, "\"; expected medium, fast or ultrafast");
  if (f.max_frames == 0 || f.max_frames < -1)
    ThrowInputError("--frames: ", f.max_frames, "; expected a number of frames >= 1");
  if (!(f.scale > 0 && f.scale <= 4))
    ThrowInputError("--scale: ", f.scale, "; expected a resizing factor more than 0 and at "
                    "most 4");
  if (const std::string e = f.trackers.Check(); !e.empty()) ThrowInputError("baselines: ", e);
  if (!(f.lost_fraction > 0 && f.lost_fraction <= 1))
    ThrowInputError("--lost-fraction: ", f.lost_fraction, "; expected a fraction of the "
                    "person's height, more than 0 and at most 1");
  const std::vector<BaselineMethod> methods = ParseBaselineList(f.methods);
  {
    // No output may be an input (a --truth or --add at OUT/<method>/poses.json
    // was overwritten by that method's run).
    const std::filesystem::path dir(f.out_dir);
    std::vector<NamedPath> outputs = {{dir / "baselines.md", "the output baselines.md"},
                                      {dir / "baselines.json", "the output baselines.json"}};
    for (BaselineMethod m : methods)
      outputs.push_back({dir / BaselineName(m) / "poses.json",
                         "the output " + BaselineName(m) + "/poses.json"});
    std::vector<NamedPath> inputs = {{f.video, "video"}, {f.init, "--init file"},
                                     {f.truth, "--truth file"}};
    for (const std::string& item : f.add)
      if (const size_t eq = item.find('='); eq != std::string::npos)
        inputs.push_back({item.substr(eq + 1), "--add file"});
    RefuseOverlappingPaths(outputs, inputs);
  }
  cv::setNumThreads(f.threads);
  const InitFile init = ReadInitFile(f.init);
  // A run (or a truth) of another video: its image size is not this one's.
  const auto check_same_video = [&](const std::string& path, const PosesFile& poses) {
    if (const auto wh = poses.ImageSize();
        wh && (wh->first != init.width || wh->second != init.height))
      ThrowInputError(path, ": metadata.camera.image_size is [", wh->first, ",", wh->second,
                      "]; expected the video's ", init.width, "x", init.height, " (", f.init,
                      "; a file of another video?)");
  };
  const PosesFile truth_file = ReadPosesJson(f.truth);
  check_same_video(f.truth, truth_file);
  std::vector<int> truth_frames;
  std::vector<ImagePoints> truth;
  for (const LiftedFrame& frame : truth_file.frames) {
    ImagePoints p;
    for (int j = 0; j < kNumJoints; ++j) {
      if (!frame.joints[j].valid)
        ThrowInputError(f.truth, ": frame ", frame.index, ": joint ", JointName(j),
                        " is not valid; the truth needs every joint");
      p[j] = frame.joints[j].image;
    }
    truth_frames.push_back(frame.index);
    truth.push_back(p);
  }
  if (truth.empty()) ThrowInputError(f.truth, ": no frames");

  // Person height: the truth at the init frame (else its first frame).
  constexpr double kMinPersonPx = VirtualCameraOptions::kMinPersonPx;
  if (!(std::isfinite(f.height_px) &&
        (f.height_px == 0 || (f.height_px >= kMinPersonPx &&
                              f.height_px <= 10.0 * std::max(init.width, init.height)))))
    ThrowInputError("--height-px: ", f.height_px, "; expected the person's height in pixels, ",
                    kMinPersonPx, " to 10 times the image's larger side (0: from the truth)");
  // The trackers work on the frames resized by --scale: too small a frame has
  // no room for their boxes.
  constexpr int kMinScaledSide = 32;
  if (std::min(init.width, init.height) * f.scale < kMinScaledSide)
    ThrowInputError("--scale ", f.scale, ": the ", init.width, "x", init.height,
                    " frames would be ", std::lround(init.width * f.scale), "x",
                    std::lround(init.height * f.scale), "; expected at least ", kMinScaledSide,
                    " px a side");
  double height = f.height_px;
  if (height <= 0) {
    size_t at = 0;
    for (size_t i = 0; i < truth_frames.size(); ++i)
      if (truth_frames[i] == init.frame) at = i;
    height = PersonHeightPx(truth[at]);
  }

  // The table's options and the frames to score, checked before the long run.
  {
    BaselineTableOptions table;
    table.person_height_px = height;
    table.lost_fraction = f.lost_fraction;
    if (const std::string e = table.Check(); !e.empty())
      ThrowInputError("--lost-fraction ", f.lost_fraction, " / person height ", height, ": ", e);
  }

  // Existing runs first parsed, so a bad --add fails before the long run.
  std::vector<NamedRun> extra;
  for (const std::string& item : f.add) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      ThrowInputError("--add: expected NAME=PATH/poses.json, got \"", item, "\"");
    const std::string name = item.substr(0, eq), path = item.substr(eq + 1);
    // The name heads a column of the markdown tables and keys the JSON.
    if (name.find_first_of("|`\n\r") != std::string::npos)
      ThrowInputError("--add ", item, ": the name may not contain |, ` or a line break");
    for (BaselineMethod m : AllBaselines())
      if (name == BaselineName(m))
        ThrowInputError("--add ", item, ": '", name, "' is a baseline's name");
    for (const NamedRun& r : extra)
      if (r.name == name) ThrowInputError("--add ", item, ": the name '", name, "' is given twice");
    const PosesFile poses = ReadPosesJson(path);
    check_same_video(path, poses);
    extra.push_back(RunFromPoses(name, poses, path));
    // Scored on the frames it has: say so when that is fewer than the truth's.
    if (extra.back().frame_indices.size() < truth_frames.size())
      std::cerr << "monocap baselines: note: --add " << name << " has "
                << extra.back().frame_indices.size() << " frames, the truth "
                << truth_frames.size() << "; it is scored on its frames only\n";
  }

  BaselineRunOptions options;
  options.methods = methods;
  options.trackers = f.trackers;
  options.scale = f.scale;
  options.max_frames = f.max_frames;
  auto video = VideoSource::Open(f.video);
  const double fps = video->fps();
  {
    // The frames to be tracked (as far as the video says): the truth must
    // have one of them, else nothing could be scored after the long run.
    long long last = video->frame_count() > 0 ? video->frame_count() - 1 : INT_MAX;
    if (f.max_frames > 0) last = std::min<long long>(last, init.frame + f.max_frames - 1LL);
    if (init.frame > last)
      ThrowInputError(f.init, ": frame ", init.frame, " is beyond the video's last, ", last,
                      " (", f.video, "); expected the initialisation of a frame of this video");
    if (std::none_of(truth_frames.begin(), truth_frames.end(),
                     [&](int t) { return t >= init.frame && t <= last; }))
      ThrowInputError(f.truth, ": no frame among those to be tracked (", init.frame, " to ",
                      last, "); its frames are ", truth_frames.front(), " to ",
                      truth_frames.back(), "; expected the truth of this video");
  }
  std::optional<ProgressBar> bar;
  const BaselineRunResult result =
      RunBaselines(*video, init, options, [&](int done, int total) {
        if (!bar) bar.emplace(total);
        bar->Update(done);
      });
  if (bar) {
    bar->Update(result.frames, true);
    bar->Finish();
  }

  MakeOutputFolder(f.out_dir);
  const std::filesystem::path dir(f.out_dir);
  std::vector<NamedRun> runs;
  for (const BaselineTrack& track : result.tracks) {
    MakeOutputFolder((dir / track.name).string());
    WriteImageOnlyPoses(dir / track.name / "poses.json", track, result.width, result.height, fps,
                        f.video,
                        {{"threads", f.threads},
                         {"scale", f.scale},
                         {"tracked_size", {result.tracked_width, result.tracked_height}}});
    NamedRun run;
    run.name = track.name;
    run.source = (dir / track.name / "poses.json").string();
    run.frame_indices = track.frame_indices;
    run.points = track.points;
    run.ms_per_frame = track.ms_per_frame;
    run.cpu_ms_per_frame = track.cpu_ms_per_frame;
    run.init_ms = track.init_ms;
    runs.push_back(std::move(run));
  }
  for (auto& r : extra) runs.push_back(std::move(r));

  BaselineTableOptions table;
  table.person_height_px = height;
  table.lost_fraction = f.lost_fraction;
  table.title = "2D tracking baselines on " + std::filesystem::path(f.video).filename().string();
  table.decode_ms_per_frame = result.decode_ms_per_frame;
  table.decode_cpu_ms_per_frame = result.decode_cpu_ms_per_frame;
  table.notes.push_back(StrCat(
      "Video ", result.width, "x", result.height, ", tracked at ", result.tracked_width, "x",
      result.tracked_height, " (scale ", f.scale, "), ", result.frames, " frames from frame ",
      init.frame, ", OpenCV threads ", f.threads, ". Errors in the video's pixels. ms/frame: ",
      "the 16 joints' update, decoding excluded (wall clock, and the tracking thread's CPU "
      "time)",
      f.scale != 1.0 ? StrCat(" (resizing: ", result.resize_ms_per_frame, " ms/frame)")
                     : std::string(),
      "."));
  const BaselineReport report = EvaluateRuns(runs, truth_frames, truth, table);
  const std::string md = report.ToMarkdown();
  WriteFileAtomically(dir / "baselines.md", md);
  WriteFileAtomically(dir / "baselines.json", report.ToJson().dump(2) + "\n");
  std::cout << md << "\nwrote baselines.md, baselines.json and <method>/poses.json in "
            << f.out_dir << "\n";
}

}  // namespace

void RegisterBaselinesCommand(CLI::App& app) {
  auto f = std::make_shared<BaselinesFlags>();
  CLI::App* cmd = app.add_subcommand(
      "baselines",
      "Per-joint 2D tracking baselines (CSRT, KCF, Lucas-Kanade, DIS flow, standing still) "
      "scored against 2D truth");
  cmd->add_option("video", f->video, "Video file or image folder")->required();
  cmd->add_option("--init", f->init, "init.json: the first frame's 16 joints")->required();
  cmd->add_option("--truth", f->truth, "Ground truth poses.json (image positions)")->required();
  cmd->add_option("-o,--out", f->out_dir, "Output folder")->required();
  cmd->add_option("--methods", f->methods, "Comma-separated: csrt, kcf, lk, dis, still")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "OpenCV threads (cv::setNumThreads)")
      ->capture_default_str();
  cmd->add_option("--scale", f->scale,
                  "Resize frames by this factor before tracking (errors stay in video pixels)")
      ->capture_default_str();
  cmd->add_option("--frames", f->max_frames, "Track at most this many frames (default, or -1: all)");
  cmd->add_option("--height-px", f->height_px,
                  "Person height in pixels (default: head to farther ankle in the truth's init "
                  "frame)");
  cmd->add_option("--lost-fraction", f->lost_fraction,
                  "A joint is lost when its error exceeds this fraction of the height")
      ->capture_default_str();
  cmd->add_option("--add", f->add,
                  "NAME=PATH/poses.json: an existing run (e.g. monocap track) as an extra column "
                  "(repeatable)");
  cmd->add_option("--box-fraction", f->trackers.box_fraction,
                  "CSRT/KCF box side as a fraction of the person's height")
      ->capture_default_str();
  cmd->add_option("--lk-window", f->trackers.lk_window_px, "Lucas-Kanade window, pixels (odd)")
      ->capture_default_str();
  cmd->add_option("--lk-levels", f->trackers.lk_levels, "Lucas-Kanade pyramid levels")
      ->capture_default_str();
  cmd->add_option("--dis-preset", f->trackers.dis_preset, "DIS preset: medium, fast, ultrafast")
      ->capture_default_str();
  cmd->callback([f] { RunBaselinesCommand(*f); });
}

}  // namespace monocap::cli
