// monocap lift KEYPOINTS [--skeleton S] [--focal-px F | --fov-deg D] -o OUTDIR [--stream]
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "commands.h"
#include "monocap/io/frame_spill.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/lift_run.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/io/poses_io.h"
#include "monocap/lifting/lifter.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/lifting/skeleton_fit.h"
#include "monocap/util/error.h"
#include "monocap/util/format.h"
#include "monocap/util/stop_signals.h"
#include "options.h"

namespace monocap::cli {
namespace {

struct LiftFlags {
  KeypointFlags keypoints;
  CameraFlags camera;
  SkeletonFlags skeleton;
  std::string out_dir;
  std::string signs = "dp";
  std::string model = "perspective";
  std::string root = "per-frame";
  std::string smooth_2d = "auto";
  double smooth_sigma = SequenceLiftOptions{}.smoothing_2d.gaussian_sigma_frames;
  int online_lag = 16;
  int online_refinement_lag = -1;
  int threads = -1;
  double noise_px = SequenceLiftOptions{}.noise_px;
  double torso_lean_weight = SequenceLiftOptions{}.torso_lean_weight;
  int torso_lean_window = SequenceLiftOptions{}.torso_lean_half_window;
  bool lengths_from_video = false;
  bool stream = false;
  int stream_chunk = 30;
  std::vector<std::string> nearer, farther;
};

std::array<std::optional<int>, kNumSegments> SignHints(const LiftFlags& f) {
  std::array<std::optional<int>, kNumSegments> hints{};
  auto add = [&](const std::vector<std::string>& names, int sign) {
    for (const auto& n : names) {
      const int s = SegmentFromName(n);
      if (s < 0)
        ThrowInputError("--nearer/--farther: unknown segment '", n, "'; expected one of ",
                        SegmentNameList());
      if (hints[s] && *hints[s] != sign)
        ThrowInputError("--nearer/--farther: segment '", n, "' is given as both nearer and farther");
      hints[s] = sign;
    }
  };
  add(f.nearer, -1);
  add(f.farther, 1);
  return hints;
}

// The sequence lifter's options the flags give (InputError naming a bad
// flag value; not yet checked as a whole).
SequenceLiftOptions SequenceOptionsFromFlags(const LiftFlags& f, ProjectionModel model) {
  SequenceLiftOptions so =
      f.signs == "online" ? SequenceLiftOptions::Online(f.online_lag) : SequenceLiftOptions{};
  so.model = model;
  if (f.root == "per-frame") so.root = RootDepthMode::kPerFrame;
  else if (f.root == "first-frame") so.root = RootDepthMode::kConstantFirstFrame;
  else
    ThrowInputError("--root: expected per-frame, first-frame, first-frame-reference or "
                    "first-frame-all, got '", f.root, "'");
  if (f.signs == "dp") so.signs = SequenceSignMode::kSequence;
  else if (f.signs == "online") so.signs = SequenceSignMode::kOnline;
  else if (f.signs == "continuity") so.signs = SequenceSignMode::kContinuity;
  else ThrowInputError("--signs: expected dp, online, continuity or paper, got '", f.signs, "'");
  so.online_lag = f.online_lag;
  so.online_refinement_lag = f.online_refinement_lag;
  so.num_threads = f.threads;
  so.noise_px = f.noise_px;
  so.torso_lean_weight = f.torso_lean_weight;
  so.torso_lean_half_window = f.torso_lean_window;
  const std::string smooth =
      f.smooth_2d == "auto" ? "gaussian" : f.smooth_2d;
  so.smoothing_2d.method = SmoothingMethodFromName(smooth);
  so.smoothing_2d.gaussian_sigma_frames = f.smooth_sigma;
  return so;
}

// Another detector's chest was made at Table 2's 20/54 of the torso; a
// skeleton file that splits it otherwise puts it where its lengths do
// (MoveDerivedChest). The fraction to move it to, or nothing.
std::optional<double> ChestFractionToUse(const LiftFlags& f, const Skeleton& sk) {
  if (f.skeleton.skeleton_file.empty() || std::abs(ChestFraction(sk) - ChestFraction()) <= 1e-9)
    return std::nullopt;
  return ChestFraction(sk);
}

// What CompareSkeletonWithVideo found, for stderr, with the remedy.
std::string SkeletonMisfitWarning(const SkeletonFit& fit, const std::string& skeleton_file,
                                  const std::string& keypoints, bool detector) {
  std::string w = "monocap lift: warning: " + skeleton_file + ": its proportions do not fit " +
                  keypoints + "'s: " + fit.MisfitList() +
                  " (the file's length over the video's, the limbs' median scaled to 1; "
                  "expected " + Fixed(fit.options.low, 2) + " to " + Fixed(fit.options.high, 2) +
                  ")";
  if (detector)
    w += ". A detector's pelvis is the midpoint of its hips and its neck base the midpoint of "
         "its shoulders; a skeleton measured between motion capture's joints (CMU's pelvis lies "
         "about 10 cm above the hips) does not fit them";
  return w + ". Give --lengths-from-video (with --height-m for metres) or lengths measured "
             "between the input's points (docs/formats.md, \"Skeleton file\")\n";
}

ProjectionModel ModelFromFlag(const std::string& name) {
  try {
    return ProjectionModelFromName(name);
  } catch (const InputError& e) {
    ThrowInputError("--model: ", e.what());
  }
}

// The bytes of a file descriptor (the standard input, a FIFO, a file) as a
// stream that ends when they end or when a stop signal comes (Ctrl-C,
// SIGTERM, SIGHUP; once ListenTo has been called): it waits for data in
// slices of 0.2 s (poll), checking for the signal between them, since a read
// waiting on a pipe is resumed after the signal, not ended.
class InterruptibleInput : public std::streambuf {
 public:
  explicit InterruptibleInput(int fd) : fd_(fd) {}
  bool failed() const { return failed_; }
  void ListenTo(const StopSignals* stop) { stop_ = stop; }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    while (!Stopped()) {
      pollfd p{fd_, POLLIN, 0};
      const int ready = poll(&p, 1, 200);
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) continue;
      const ssize_t n = ready < 0 ? -1 : read(fd_, buffer_, sizeof buffer_);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        failed_ = n < 0;
        return traits_type::eof();
      }
      setg(buffer_, buffer_, buffer_ + n);
      return traits_type::to_int_type(*gptr());
    }
    return traits_type::eof();
  }

 private:
  bool Stopped() const { return stop_ && stop_->Requested(); }

  int fd_;
  bool failed_ = false;
  const StopSignals* stop_ = nullptr;
  char buffer_[1 << 16];
};

// monocap lift KEYPOINTS --stream: the keypoints read line by line as they
// come (a file, or "-" for the standard input), each frame lifted once its
// chunk's context has come and appended to OUT/poses.jsonl then; at the
// stream's end the usual poses.json, poses.csv and motion.bvh.
void RunLiftStream(const LiftFlags& f) {
  if (f.root == "first-frame-reference" || f.root == "first-frame-all" || f.signs == "paper" ||
      f.signs == "continuity")
    ThrowInputError("--stream: the frame-by-frame policies (--root ", f.root, ", --signs ",
                    f.signs, ") are not streamed; use --signs dp or online with --root "
                    "per-frame or first-frame");
  if (!f.nearer.empty() || !f.farther.empty())
    ThrowInputError("--stream: --nearer/--farther are the paper's hints for frame 0, which a "
                    "stream does not use");
  if (f.lengths_from_video)
    ThrowInputError("--stream: --lengths-from-video needs the whole video; estimate the "
                    "lengths from a recording first (monocap lift --lengths-from-video writes "
                    "them in poses.json's skeleton) or give --skeleton");
  if (f.skeleton.lengths_from_frame)
    ThrowInputError("--stream: --lengths-from-frame needs that frame before the stream starts; "
                    "give --skeleton (and --height-m for metres)");
  if (f.stream_chunk < 1)
    ThrowInputError("--stream-chunk: ", f.stream_chunk, "; expected at least 1 frame");
  const ProjectionModel model = ModelFromFlag(f.model);
  SequenceLiftOptions so = SequenceOptionsFromFlags(f, model);
  so.chunk_frames = f.stream_chunk;
  if (const std::string e = StreamingLifter::Check(so); !e.empty())
    ThrowInputError("lift options: ", e);
  const KeypointReadOptions ro = f.keypoints.Options();
  // Reading its own poses.jsonl (or poses.json) would truncate the input.
  if (f.keypoints.path != "-") {
    const std::filesystem::path out(f.out_dir);
    RefuseOverlappingPaths({{out / "poses.jsonl", "the output poses.jsonl"},
                            {out / "poses.partial.jsonl", "the output poses.partial.jsonl"},
                            {out / "poses.json", "the output poses.json"}},
                           {{f.keypoints.path, "keypoint stream"}});
  }
  int fd = STDIN_FILENO;
  std::string source = "standard input";
  struct CloseFd {
    int fd = -1;
    ~CloseFd() {
      if (fd >= 0) close(fd);
    }
  } owned;
  if (f.keypoints.path != "-") {
    if (std::filesystem::is_directory(f.keypoints.path))
      ThrowInputError(f.keypoints.path, ": is a folder; --stream reads one file of JSON lines "
                      "(or - for the standard input)");
    // (A FIFO's open waits for its writer, as a stream's reader should.)
    fd = owned.fd = open(f.keypoints.path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
      ThrowInputError(f.keypoints.path, ": cannot open it for reading (", std::strerror(errno),
                      ")");
    source = f.keypoints.path;
  }
  InterruptibleInput input_buffer(fd);
  std::istream in(&input_buffer);
  KeypointLineReader reader(in, source, ro);
  std::string camera_how, skeleton_how;
  const Camera cam = f.camera.Make(reader.width(), reader.height(), &camera_how);
  KeypointSequence no_frames;
  no_frames.source = source;
  const Skeleton sk = f.skeleton.Make(no_frames, &skeleton_how);
  // As without --stream: OpenPifPaf's chest where the skeleton file puts it.
  const std::optional<double> chest = ChestFractionToUse(f, sk);
  bool stream_chest = false;

  MakeOutputFolder(f.out_dir);
  // poses.jsonl grows from now on: an earlier run's poses.json must not
  // stay beside it looking complete (if this stream fails or is killed).
  RemoveEarlierPosesJson(f.out_dir);
  const std::filesystem::path lines_path = std::filesystem::path(f.out_dir) / "poses.jsonl";
  std::ofstream lines(lines_path, std::ios::trunc);
  if (!lines) ThrowInputError(lines_path.string(), ": cannot open it for writing");
  LiftedFrameSpill spill(f.out_dir);
  SequenceLiftReport report;
  StreamingLifter lifter(sk, cam, so, reader.width(), reader.height(), reader.fps(), source,
                         [&](LiftedFrame&& frame) {
                           WritePosesFrameLine(lines, frame);
                           lines.flush();
                           spill.Add(frame);
                         },
                         &report);
  std::cerr << "streaming: each frame is written to " << lines_path.string() << " at most "
            << lifter.LatencyFrames() << " frames after it comes (chunks of " << f.stream_chunk
            << " frames, " << so.ChunkContextFrames() << " frames of context)\n";

  // Ctrl-C, SIGTERM or SIGHUP ends the stream: the frames held are lifted
  // and every output written (metadata.complete false).
  StopSignals stop;
  input_buffer.ListenTo(&stop);
  LiftSummary summary;
  try {
    while (!stop.Requested()) {
      std::optional<KeypointFrame> frame;
      try {
        frame = reader.Next();
      } catch (const InputError&) {
        if (!stop.Requested()) throw;  // else the read the signal broke
      }
      stream_chest = chest && reader.format() == KeypointFormat::kOpenPifPaf;
      if (!frame) break;
      if (stream_chest) MoveDerivedChest(&*frame, *chest);
      lifter.Add(std::move(*frame));
    }
    if (input_buffer.failed() && !stop.Requested())
      ThrowInputError(source, ": read error after ", reader.frames_read(), " frames (",
                      std::strerror(errno), ")");
    summary = lifter.Finish();
  } catch (const std::exception& e) {
    lines.close();
    std::error_code ec;
    // Stopped before anything could be lifted (nobody seen yet): an
    // interruption, not an input error, and nothing left behind.
    if (stop.Requested() && lifter.frames_handed_over() == 0) {
      std::filesystem::remove(lines_path, ec);
      throw Interrupted("stream ended by " + stop.Name() + " before anything could be lifted (" +
                            e.what() + "); nothing written",
                        stop.ExitCode());
    }
    // What was final stays, under a name that says it is not the whole.
    const std::filesystem::path partial = std::filesystem::path(f.out_dir) / "poses.partial.jsonl";
    std::filesystem::rename(lines_path, partial, ec);
    ThrowInputError(e.what(), "; ", lifter.frames_handed_over(), " frames were final before it",
                    ec ? "" : ", kept in " + partial.string());
  }
  lines.close();
  const bool interrupted = stop.Requested();

  PosesMetadata meta;
  meta.source = source;
  meta.camera = cam;
  meta.skeleton = sk;
  meta.projection_model = ProjectionModelName(model);
  meta.sign_policy = SequenceSignModeName(so.signs);
  meta.root_scale_mode = RootDepthModeName(so.root);
  nlohmann::json method = so.ToJson();
  method["decided_by_anatomy"] = report.decided_by_anatomy;
  method["decisions"] = report.decisions;
  meta.extra["method"] = method;
  meta.fps = reader.fps();
  meta.extra["camera_source"] = camera_how;
  meta.extra["skeleton_source"] = skeleton_how;
  meta.extra["stream"] = {{"chunk_frames", f.stream_chunk},
                          {"context_frames", so.ChunkContextFrames()},
                          {"latency_frames", lifter.LatencyFrames()},
                          {"format", KeypointFormatName(reader.format())},
                          {"ended", interrupted ? "interrupted (" + stop.Name() + ")" : "end of input"}};
  if (reader.people().frames > 0) meta.extra["people"] = reader.people().ToJson();
  if (stream_chest) meta.extra["chest_fraction"] = *chest;
  meta.extra["summary"] = {{"frames", summary.frames},
                           {"clamped_joints", summary.clamped_joints},
                           {"missing_joints", summary.missing_joints}};
  if (interrupted) meta.complete = false;
  const MotionOutputFiles files = WriteMotionOutputs(f.out_dir, spill.Source(), summary, meta);
  std::cout << summary.BriefReport() << "\n"
            << "camera: f = " << cam.FocalPx() << " px (" << camera_how << ")\n"
            << "skeleton: " << skeleton_how << (sk.IsMetric() ? " [metres]"
                               : " [relative units: give --height-m (or a skeleton in metres) "
                                 "for metres]")
            << "\n"
            << "stream: " << summary.frames << " frames, "
            << (interrupted ? "stopped by " + stop.Name() : "to its end")
            << "\nwrote " << lines_path.string() << ", " << files.poses_json.string() << ", "
            << files.poses_csv.string() << ", " << files.motion_bvh.string() << "\n";
  if (interrupted)
    throw Interrupted("stream ended by " + stop.Name() + " after " +
                          std::to_string(summary.frames) +
                          " frames: every frame read was lifted and written, poses.json marked "
                          "incomplete",
                      stop.ExitCode());
}

void RunLift(const LiftFlags& f) {
  if (f.stream) return RunLiftStream(f);
  const bool frame_by_frame = f.root == "first-frame-reference" || f.root == "first-frame-all";
  // The flags are checked before any file is read.
  LiftRunOptions options;
  options.sign_hints = SignHints(f);
  if (!frame_by_frame && (!f.nearer.empty() || !f.farther.empty()))
    ThrowInputError("--nearer/--farther: the paper's hints for frame 0 apply with --root "
                    "first-frame-reference or first-frame-all; with --root ", f.root,
                    " the depth signs are chosen over the whole sequence");
  if (!frame_by_frame && f.signs == "paper")
    ThrowInputError("--signs paper: the paper's rule needs --root first-frame-reference or "
                    "first-frame-all, got --root ", f.root);
  if (frame_by_frame && f.lengths_from_video)
    ThrowInputError("--lengths-from-video: the lengths are estimated by the sequence lifter "
                    "(--root per-frame or first-frame); with --root ", f.root,
                    " give the lengths with --skeleton");
  if (frame_by_frame && f.signs != "paper" && f.signs != "continuity")
    ThrowInputError("--signs ", f.signs, " needs --root per-frame or first-frame; with --root ",
                    f.root, " use paper or continuity");
  options.model = ModelFromFlag(f.model);
  if (frame_by_frame) {
    options.pipeline = LiftPipeline::kFrameByFrame;
    options.frame_root = f.root == "first-frame-reference" ? RootScaleMode::kFirstFrameReference
                                                           : RootScaleMode::kFirstFrameAllSegments;
    options.continuity_signs = f.signs == "continuity";
  } else {
    options.sequence = SequenceOptionsFromFlags(f, options.model);
    options.lengths_from_video = f.lengths_from_video;
    // Checked before the keypoints are read and the lengths estimated.
    if (const std::string e = options.sequence.Check(); !e.empty())
      ThrowInputError("lift options: ", e);
  }
  LiftRunInput input;
  input.keypoints = f.keypoints.Read(&input.people, &input.format);
  RequireSomeoneToLift(input.keypoints);  // before the lengths are estimated from it
  input.camera = f.camera.Make(input.keypoints.width, input.keypoints.height,
                               &input.camera_source);
  input.skeleton = f.skeleton.Make(input.keypoints, &input.skeleton_source);
  input.skeleton_from_file = !f.skeleton.skeleton_file.empty();
  const std::string keypoints_source = input.keypoints.source;
  const bool detector = input.format != KeypointFormat::kMonocap;
  const PersonChoiceSummary people = input.people;
  const bool metric = input.skeleton.IsMetric();
  const double focal_px = input.camera.FocalPx();
  const std::string camera_how = input.camera_source;
  const LiftRunResult run = LiftToFiles(std::move(input), options, f.out_dir);
  // A skeleton file whose proportions the video contradicts (typically one
  // measured between motion capture's joints, lifting a detector's points)
  // is worth a warning: it lifts several times worse than the video's own.
  if (run.fit && run.fit->checked && !run.fit->Fits())
    std::cerr << SkeletonMisfitWarning(*run.fit, f.skeleton.skeleton_file, keypoints_source,
                                       detector);
  const MotionOutputFiles& files = run.files;
  std::cout << run.summary.BriefReport() << "\n"
            << "camera: f = " << focal_px << " px (" << camera_how << ")\n"
            << "skeleton: " << run.skeleton_source << (metric ? " [metres]"
                               : " [relative units: give --height-m (or a skeleton in metres) "
                                 "for metres]");
  if (people.frames_with_several > 0)
    std::cout << "\npeople: several in " << people.frames_with_several << " of " << people.frames
              << " frames; "
              << (people.rule == PersonRule::kFollow
                      ? "the performer followed (" + std::to_string(people.frames_left_empty) +
                            " frames without it left empty, " +
                            std::to_string(people.reacquired) + " times re-acquired" +
                            (people.track_id_overruled > 0
                                 ? ", the detector's id overruled in " +
                                       std::to_string(people.track_id_overruled) +
                                       (people.track_id_overruled == 1 ? " frame" : " frames")
                                 : std::string()) +
                            ")"
                      : std::string("each frame's largest taken"));
  std::cout
            << "\nwrote " << files.poses_json.string() << ", " << files.poses_csv.string() << ", "
            << files.motion_bvh.string() << "\n";
}

}  // namespace

void RegisterLiftCommand(CLI::App& app) {
  auto flags = std::make_shared<LiftFlags>();
  CLI::App* cmd = app.add_subcommand("lift", "Lift 2D keypoints to 3D motion (paper 3.3, 5.1)");
  flags->keypoints.Add(*cmd, "Keypoints: our JSON, an OpenPose folder, COCO JSON, MMPose or OpenPifPaf predictions, or YOLO pose labels");
  flags->camera.Add(*cmd);
  flags->skeleton.Add(*cmd);
  cmd->add_option("-o,--out", flags->out_dir, "Output folder")->required();
  cmd->add_option("--signs", flags->signs,
                  "Depth signs: dp (whole sequence), online (bounded lag), continuity, paper")
      ->capture_default_str();
  cmd->add_option("--nearer", flags->nearer,
                  "Segments whose child joint is nearer the camera (paper's rule; first frame "
                  "for continuity)")->delimiter(',');
  cmd->add_option("--farther", flags->farther, "Segments whose child joint is farther")
      ->delimiter(',');
  cmd->add_option("--model", flags->model, "Projection model: perspective, orthographic")
      ->capture_default_str();
  cmd->add_option("--root", flags->root,
                  "Root depth: per-frame (estimated every frame), first-frame (its estimate "
                  "held), first-frame-reference (paper 4.1: lower-arm scale of frame 0, with "
                  "--signs paper|continuity), first-frame-all")
      ->capture_default_str();
  cmd->add_option("--smooth-2d", flags->smooth_2d,
                  "2D filtering: auto (gaussian with --smooth-sigma: ceil(3 sigma) frames of look-ahead, also online), none, gaussian, one-euro (causal)")
      ->capture_default_str();
  cmd->add_option("--smooth-sigma", flags->smooth_sigma, "Gaussian sigma in frames")
      ->capture_default_str();
  cmd->add_option("--online-lag", flags->online_lag,
                  "Frames of look-ahead of each sign decision for --signs online (the whole "
                  "look-ahead, in poses.json's lookahead_frames, adds the root's window and "
                  "the segment tree's depth)")
      ->capture_default_str();
  cmd->add_option("--online-refinement-lag", flags->online_refinement_lag,
                  "--signs online: the lag of the liftings that only refine the root (-1: "
                  "--online-lag)")
      ->capture_default_str();
  cmd->add_option("--noise-px", flags->noise_px,
                  "2D noise in pixels as the sign paths assume it (the default suits marks "
                  "with about 1 px of noise)")
      ->capture_default_str();
  cmd->add_option("--threads", flags->threads,
                  "Threads of the sequence lifter (-1: every core); the result does not "
                  "depend on it")
      ->capture_default_str();
  cmd->add_option("--torso-lean-weight", flags->torso_lean_weight,
                  "Weight of the prior that the torso leans toward the body's front as it did "
                  "over the surrounding frames (0: off; perspective, per-frame root only)")
      ->capture_default_str();
  cmd->add_option("--torso-lean-window", flags->torso_lean_window,
                  "Half width of that prior's window in frames (its future half adds to "
                  "--signs online's look-ahead)")
      ->capture_default_str();
  cmd->add_flag("--lengths-from-video", flags->lengths_from_video,
                "Estimate the performer's proportions from the whole video (refined by one lifting)");
  cmd->add_flag("--stream", flags->stream,
                "Read the keypoints as they come, one JSON frame per line (a file, or - for "
                "the standard input: our frames or OpenPifPaf's video lines), and append each "
                "lifted frame to OUT/poses.jsonl once final; poses.json, poses.csv, motion.bvh "
                "at the end (Ctrl-C ends the stream)");
  cmd->add_option("--stream-chunk", flags->stream_chunk,
                  "--stream: frames lifted together (latency = chunk + context - 1 frames)")
      ->capture_default_str();
  cmd->callback([flags] { RunLift(*flags); });
}

}  // namespace monocap::cli
