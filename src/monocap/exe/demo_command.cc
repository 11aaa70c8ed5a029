// monocap demo -o OUTDIR: the built-in demo on data the project makes
// itself — the paper's 6.3 arm spiral, seen by a virtual camera, lifted to
// 3D and compared with its ground truth.
#include <iostream>
#include <memory>

#include "commands.h"
#include "monocap/eval/pose_evaluation.h"
#include "monocap/eval/synthetic_motion.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/io/atomic_file.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/io/poses_io.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/lifting/lifter.h"
#include "options.h"

namespace monocap::cli {
namespace {

struct DemoFlags {
  std::string out_dir = "out/demo";
  double noise_px = 1.0;
  int frames = 300;
};

void RunDemo(const DemoFlags& f) {
  // The spiral's head comes within about 25 px of the image's top: more
  // noise than this would put joints outside the image, which `monocap
  // lift` rightly refuses.
  constexpr double kMaxNoisePx = 5;
  if (!(f.noise_px >= 0 && f.noise_px <= kMaxNoisePx))
    ThrowInputError("--noise-px: ", f.noise_px, "; expected 0 to ", kMaxNoisePx,
                    " pixels for the demo");
  ArmSpiralOptions so;
  so.frames = f.frames;
  const GroundTruthMotion motion = MakeArmSpiralMotion(so);
  VirtualCameraOptions vc;
  vc.elevation_deg = 0;
  vc.noise_px = f.noise_px;
  const ProjectedMotion pm = ProjectMotion(motion, vc);
  // Written keypoints that `monocap lift` would refuse are refused here.
  for (const KeypointFrame& frame : pm.keypoints.frames)
    for (int j = 0; j < kNumJoints; ++j)
      if (const auto& p = frame.joints[j];
          p && !(p->px.x() >= 0 && p->px.x() <= pm.keypoints.width && p->px.y() >= 0 &&
                 p->px.y() <= pm.keypoints.height))
        ThrowInputError("--noise-px ", f.noise_px, ": frame ", frame.index, ", joint ",
                        JointName(j), " at (", p->px.x(), ", ", p->px.y(), ") leaves the ",
                        pm.keypoints.width, "x", pm.keypoints.height, " image; expected less noise");
  MakeOutputFolder(f.out_dir);
  const std::filesystem::path dir(f.out_dir);
  WriteKeypointsJson(dir / "keypoints.json", pm.keypoints);
  WriteSkeletonFile(dir / "skeleton.json", pm.skeleton);

  const PosesMetadata truth_meta =
      PosesMetadata::GroundTruth(motion.source, pm.camera, pm.skeleton, motion.fps);
  const LiftResult truth = pm.TruthResult();
  WritePosesJson(dir / "truth.json", truth, truth_meta);

  // Lift as a user would: known focal length and lengths, the paper's
  // constant root scale from frame 0 (standing parallel to the image), and
  // continuity of the depth signs.
  LiftOptions lo;
  lo.root_scale = RootScaleMode::kFirstFrameAllSegments;
  Lifter lifter(pm.skeleton, pm.camera, lo, std::make_unique<ContinuitySignPolicy>());
  const LiftResult result = lifter.LiftSequence(pm.keypoints);
  PosesMetadata meta = truth_meta;
  meta.source = (dir / "keypoints.json").string();
  meta.sign_policy = lifter.sign_policy().Name();
  meta.root_scale_mode = RootScaleModeName(lo.root_scale);
  meta.extra = nlohmann::json::object();
  WriteMotionOutputs(dir, result, meta);

  PosesFile est_file{result.frames, {}, true};
  PosesFile truth_file{truth.frames, {}, true};
  const PoseEvaluation ev = EvaluatePoses(est_file, truth_file);
  WriteFileAtomically(dir / "eval.md", ev.ToMarkdown());
  WriteFileAtomically(dir / "eval.json", ev.ToJson().dump(2) + "\n");
  std::cout << "monocap demo: the paper's 6.3 left-arm spiral, " << motion.world.size()
            << " frames, 640x480, f = 850 px, 2D noise " << f.noise_px << " px\n"
            << result.summary.BriefReport() << "\n\n"
            << ev.ToMarkdown() << "\nwrote keypoints.json, truth.json, skeleton.json, poses.json, "
            << "poses.csv, motion.bvh, eval.md, eval.json in " << f.out_dir << "\n";
}

}  // namespace

void RegisterDemoCommand(CLI::App& app) {
  auto f = std::make_shared<DemoFlags>();
  CLI::App* cmd = app.add_subcommand("demo", "Built-in demo: the paper's arm spiral, lifted to 3D");
  cmd->add_option("-o,--out", f->out_dir, "Output folder")->capture_default_str();
  cmd->add_option("--noise-px", f->noise_px, "2D noise added to the projected joints")
      ->capture_default_str();
  cmd->add_option("--frames", f->frames, "Number of frames")->capture_default_str();
  cmd->callback([f] { RunDemo(*f); });
}

}  // namespace monocap::cli
