// monocap lift KEYPOINTS [--skeleton S] [--focal-px F | --fov-deg D] -o OUTDIR
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "commands.h"
#include "monocap/io/frame_spill.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/lifting/lifter.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/util/error.h"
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

void RunLiftInto(const LiftFlags& f) {
  const bool frame_by_frame = f.root == "first-frame-reference" || f.root == "first-frame-all";
  // The flags are checked before any file is read.
  const auto hints = SignHints(f);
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
  PersonChoiceSummary people;
  KeypointSequence seq = f.keypoints.Read(&people);
  RequireSomeoneToLift(seq);  // before the lengths are estimated from it
  std::string camera_how, skeleton_how;
  const Camera cam = f.camera.Make(seq.width, seq.height, &camera_how);
  const Skeleton sk = f.skeleton.Make(seq, &skeleton_how);
  Skeleton sk_used = sk;
  const ProjectionModel model = f.model == "perspective"    ? ProjectionModel::kPerspective
                                : f.model == "orthographic" ? ProjectionModel::kScaledOrthographic
                                                            : ProjectionModel(-1);
  if (static_cast<int>(model) < 0)
    ThrowInputError("--model: expected perspective or orthographic, got '", f.model, "'");
  LiftResult result;
  std::optional<LiftedFrameSpill> spill;
  std::string policy_name, root_name;
  nlohmann::json method;
  if (frame_by_frame) {
    // The paper's pipeline (the core lifter): a constant root scale from
    // frame 0 and a per-frame sign rule.
    MakeOutputFolder(f.out_dir);
    LiftOptions lo;
    lo.model = model;
    lo.root_scale = f.root == "first-frame-reference" ? RootScaleMode::kFirstFrameReference
                                                      : RootScaleMode::kFirstFrameAllSegments;
    std::unique_ptr<DepthSignPolicy> policy;
    const PaperSignPolicy paper(hints);
    if (f.signs == "paper") policy = std::make_unique<PaperSignPolicy>(paper);
    else if (f.signs == "continuity") policy = std::make_unique<ContinuitySignPolicy>(paper);
    else
      ThrowInputError("--signs ", f.signs, " needs --root per-frame or first-frame; with --root ",
                      f.root, " use paper or continuity");
    Lifter lifter(sk, cam, lo, std::move(policy));
    result = lifter.LiftSequence(seq);
    policy_name = lifter.sign_policy().Name();
    root_name = RootScaleModeName(lo.root_scale);
  } else {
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
    // Checked before the lengths are estimated and the output folder made.
    if (const std::string e = so.Check(); !e.empty()) ThrowInputError("lift options: ", e);
    Skeleton used = sk;
    if (f.lengths_from_video) {
      used = EstimateLengthsByLifting(seq, sk, cam, so);
      so.UseEstimatedLengths();
      skeleton_how += "; proportions estimated from the video and refined by a lifting";
    }
    // The output folder once the lengths are known (an estimate that fails
    // leaves no folder): the sequence lifter hands its frames to a spill
    // file there (memory bounded by its chunk, not the sequence).
    MakeOutputFolder(f.out_dir);
    SequenceLiftReport report;
    spill.emplace(f.out_dir);
    result.summary = LiftSequenceInChunks(seq, used, cam, so,
                                          [&](LiftedFrame&& frame) { spill->Add(frame); }, &report);
    sk_used = used;
    policy_name = SequenceSignModeName(so.signs);
    root_name = RootDepthModeName(so.root);
    method = so.ToJson();
    method["decided_by_anatomy"] = report.decided_by_anatomy;
    method["decisions"] = report.decisions;
  }

  // The 2D input is not needed any more: free it before the outputs are made.
  std::vector<KeypointFrame>().swap(seq.frames);

  PosesMetadata meta;
  meta.source = seq.source;
  meta.camera = cam;
  meta.skeleton = sk_used;
  meta.projection_model = ProjectionModelName(model);
  meta.sign_policy = policy_name;
  meta.root_scale_mode = root_name;
  if (!method.is_null()) meta.extra["method"] = method;
  meta.fps = seq.fps;
  meta.extra["camera_source"] = camera_how;
  meta.extra["skeleton_source"] = skeleton_how;
  if (people.frames > 0) meta.extra["people"] = people.ToJson();
  meta.extra["summary"] = {{"frames", result.summary.frames},
                           {"clamped_joints", result.summary.clamped_joints},
                           {"missing_joints", result.summary.missing_joints}};
  const MotionOutputFiles files =
      spill ? WriteMotionOutputs(f.out_dir, spill->Source(), result.summary, meta)
            : WriteMotionOutputs(f.out_dir, result, meta);
  std::cout << result.summary.BriefReport() << "\n"
            << "camera: f = " << cam.FocalPx() << " px (" << camera_how << ")\n"
            << "skeleton: " << skeleton_how << (sk.IsMetric() ? " [metres]" : " [relative units]");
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

// A lifting that fails leaves no empty output folder it made (keypoints
// with no joint, no long segment: found once the folder exists), nor the
// empty parents it made for it (-o a/b/c).
void RunLift(const LiftFlags& f) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // Every prefix of the output path that does not exist yet, as the system
  // resolves it (through links and ".."), deepest last.
  std::vector<fs::path> made;
  fs::path prefix;
  for (const fs::path& part : fs::absolute(f.out_dir, ec)) {
    prefix /= part;
    if (part.empty() || part == ".") continue;
    if (!fs::exists(prefix, ec)) made.push_back(prefix);
  }
  try {
    RunLiftInto(f);
  } catch (...) {
    for (auto p = made.rbegin(); p != made.rend(); ++p)
      if (fs::is_directory(*p, ec) && fs::is_empty(*p, ec)) fs::remove(*p, ec);
    throw;
  }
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
  cmd->callback([flags] { RunLift(*flags); });
}

}  // namespace monocap::cli
