// monocap lift KEYPOINTS [--skeleton S] [--focal-px F | --fov-deg D] -o OUTDIR
#include <iostream>
#include <memory>

#include "commands.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/lifting/lifter.h"
#include "monocap/util/error.h"
#include "options.h"

namespace monocap::cli {
namespace {

struct LiftFlags {
  KeypointFlags keypoints;
  CameraFlags camera;
  SkeletonFlags skeleton;
  std::string out_dir;
  std::string signs = "continuity";
  std::string model = "perspective";
  std::string root = "first-frame-reference";
  std::vector<std::string> nearer, farther;
};

std::array<std::optional<int>, kNumSegments> SignHints(const LiftFlags& f) {
  std::array<std::optional<int>, kNumSegments> hints{};
  auto add = [&](const std::vector<std::string>& names, int sign) {
    for (const auto& n : names) {
      const int s = SegmentFromName(n);
      if (s < 0) ThrowInputError("--nearer/--farther: unknown segment '", n, "'");
      hints[s] = sign;
    }
  };
  add(f.nearer, -1);
  add(f.farther, 1);
  return hints;
}

void RunLift(const LiftFlags& f) {
  const KeypointSequence seq = f.keypoints.Read();
  std::string camera_how, skeleton_how;
  const Camera cam = f.camera.Make(seq.width, seq.height, &camera_how);
  const Skeleton sk = f.skeleton.Make(seq, &skeleton_how);
  LiftOptions lo;
  if (f.model == "perspective") lo.model = ProjectionModel::kPerspective;
  else if (f.model == "orthographic") lo.model = ProjectionModel::kScaledOrthographic;
  else ThrowInputError("--model: expected perspective or orthographic, got '", f.model, "'");
  if (f.root == "first-frame-reference") lo.root_scale = RootScaleMode::kFirstFrameReference;
  else if (f.root == "first-frame-all") lo.root_scale = RootScaleMode::kFirstFrameAllSegments;
  else ThrowInputError("--root: expected first-frame-reference or first-frame-all, got '", f.root, "'");

  std::unique_ptr<DepthSignPolicy> policy;
  const PaperSignPolicy paper(SignHints(f));
  if (f.signs == "paper") policy = std::make_unique<PaperSignPolicy>(paper);
  else if (f.signs == "continuity") policy = std::make_unique<ContinuitySignPolicy>(paper);
  else ThrowInputError("--signs: expected paper or continuity, got '", f.signs, "'");

  Lifter lifter(sk, cam, lo, std::move(policy));
  const LiftResult result = lifter.LiftSequence(seq);

  MakeOutputDir(f.out_dir);
  PosesMetadata meta;
  meta.source = seq.source;
  meta.camera = cam;
  meta.skeleton = sk;
  meta.projection_model = ProjectionModelName(lo.model);
  meta.sign_policy = lifter.sign_policy().Name();
  meta.root_scale_mode = RootScaleModeName(lo.root_scale);
  meta.fps = seq.fps;
  meta.extra["camera_source"] = camera_how;
  meta.extra["skeleton_source"] = skeleton_how;
  meta.extra["summary"] = {{"frames", result.summary.frames},
                           {"clamped_joints", result.summary.clamped_joints},
                           {"missing_joints", result.summary.missing_joints}};
  const MotionOutputFiles files = WriteMotionOutputs(f.out_dir, result, meta);
  std::cout << result.summary.BriefReport() << "\n"
            << "camera: f = " << cam.FocalPx() << " px (" << camera_how << ")\n"
            << "skeleton: " << skeleton_how << (sk.IsMetric() ? " [metres]" : " [relative units]")
            << "\nwrote " << files.poses_json.string() << ", " << files.poses_csv.string() << ", "
            << files.motion_bvh.string() << "\n";
}

}  // namespace

void RegisterLiftCommand(CLI::App& app) {
  auto flags = std::make_shared<LiftFlags>();
  CLI::App* cmd = app.add_subcommand("lift", "Lift 2D keypoints to 3D motion (paper 3.3, 5.1)");
  flags->keypoints.Add(*cmd, "Keypoints: our JSON, an OpenPose folder, or COCO JSON");
  flags->camera.Add(*cmd);
  flags->skeleton.Add(*cmd);
  cmd->add_option("-o,--out", flags->out_dir, "Output folder")->required();
  cmd->add_option("--signs", flags->signs, "Depth-sign policy: paper, continuity")
      ->capture_default_str();
  cmd->add_option("--nearer", flags->nearer,
                  "Segments whose child joint is nearer the camera (paper's rule; first frame "
                  "for continuity)")->delimiter(',');
  cmd->add_option("--farther", flags->farther, "Segments whose child joint is farther")
      ->delimiter(',');
  cmd->add_option("--model", flags->model, "Projection model: perspective, orthographic")
      ->capture_default_str();
  cmd->add_option("--root", flags->root,
                  "Root scale: first-frame-reference (paper 4.1) or first-frame-all")
      ->capture_default_str();
  cmd->callback([flags] { RunLift(*flags); });
}

}  // namespace monocap::cli
