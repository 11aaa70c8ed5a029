// monocap project MOTION.bvh -o OUTDIR [camera options]
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include "commands.h"
#include "monocap/eval/experiments.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/io/skeleton_io.h"
#include "options.h"

namespace monocap::cli {
namespace {

struct ProjectFlags {
  std::string bvh;
  std::string out_dir;
  VirtualCameraOptions camera;
  double fps = 30.0;
  int first = 0;
  int count = -1;
  bool keep_outside = false;
};

void RunProject(const ProjectFlags& f) {
  CheckVirtualCameraFlags(f.camera);
  if (!(std::isfinite(f.fps) && f.fps > 0))
    ThrowInputError("--fps: ", f.fps, "; expected a positive frame rate");
  if (f.first < 0) ThrowInputError("--first: ", f.first, "; expected a frame number >= 0");
  if (f.count < -1 || f.count == 0)
    ThrowInputError("--count: ", f.count, "; expected a number of frames >= 1");
  // The outputs may not be the motion read.
  {
    const std::filesystem::path dir(f.out_dir);
    RefuseOverlappingPaths({{dir / "keypoints.json", "the output keypoints.json"},
                            {dir / "truth.json", "the output truth.json"},
                            {dir / "skeleton.json", "the output skeleton.json"}},
                           {{f.bvh, "motion"}});
  }
  GroundTruthMotion m = LoadMocapMotion(f.bvh);
  if (m.world.empty()) ThrowInputError(f.bvh, ": the motion has no frames; expected at least one");
  const int stride = SubsampleStride(m.fps, f.fps);
  m = Subsample(m, stride);
  if (f.first > 0 || f.count >= 0) {
    if (static_cast<size_t>(f.first) >= m.world.size())
      ThrowInputError("--first: ", f.first, "; the motion has ", m.world.size(),
                      " frames at ", m.fps, " fps (", f.bvh, "); expected a frame number below ", m.world.size());
    const size_t begin = std::min<size_t>(f.first, m.world.size());
    const size_t end = f.count < 0 ? m.world.size() : std::min(m.world.size(), begin + f.count);
    m.world = std::vector<JointPositions>(m.world.begin() + begin, m.world.begin() + end);
  }
  ProjectedMotion pm = ProjectMotion(m, f.camera);
  // A real camera does not see joints outside its image: drop them from the
  // keypoints (the truth keeps them) unless asked to keep them.
  int outside = 0;
  if (!f.keep_outside) pm.keypoints = pm.VisibleKeypoints(&outside);
  if (std::none_of(pm.keypoints.frames.begin(), pm.keypoints.frames.end(), HasAnyJoint))
    ThrowInputError(f.bvh, ": no joint of any of the ", pm.keypoints.frames.size(),
                    " frames falls inside the ", pm.keypoints.width, "x", pm.keypoints.height,
                    " image; move the camera (--distance-m, --azimuth-deg, --elevation-deg), "
                    "give a larger --width/--height or --keep-outside");
  MakeOutputFolder(f.out_dir);
  const std::filesystem::path dir(f.out_dir);
  WriteKeypointsJson(dir / "keypoints.json", pm.keypoints);
  WriteSkeletonFile(dir / "skeleton.json", pm.skeleton);
  const LiftResult truth = pm.TruthResult();
  PosesMetadata meta = PosesMetadata::GroundTruth(f.bvh, pm.camera, pm.skeleton, m.fps);
  meta.extra["virtual_camera"] = f.camera.ToJson();
  WritePosesJson(dir / "truth.json", truth, meta);
  std::cout << "projected " << pm.keypoints.frames.size() << " frames at " << m.fps << " fps";
  if (outside) std::cout << " (" << outside << " joint positions outside the image left out)";
  if (pm.dropped_frames) std::cout << " (" << pm.dropped_frames << " frames too near the camera left out)";
  std::cout << "; wrote keypoints.json, truth.json, skeleton.json in " << f.out_dir << "\n";
}

}  // namespace

void RegisterProjectCommand(CLI::App& app) {
  auto f = std::make_shared<ProjectFlags>();
  CLI::App* cmd = app.add_subcommand(
      "project", "3D motion from a BVH through a virtual camera: keypoints plus 3D ground truth");
  cmd->add_option("motion", f->bvh, "BVH motion (CMU or our own export)")->required();
  cmd->add_option("-o,--out", f->out_dir, "Output folder")->required();
  cmd->add_option("--focal-px", f->camera.focal_px, "Focal length, pixels")->capture_default_str();
  cmd->add_option("--width", f->camera.width, "Image width")->capture_default_str();
  cmd->add_option("--height", f->camera.height, "Image height")->capture_default_str();
  cmd->add_option("--distance-m", f->camera.distance_m, "Camera to first-frame pelvis")
      ->capture_default_str();
  cmd->add_option("--azimuth-deg", f->camera.azimuth_deg,
                  "0 = in front of the subject, positive toward the subject's left")
      ->capture_default_str();
  cmd->add_option("--elevation-deg", f->camera.elevation_deg, "Positive = above")
      ->capture_default_str();
  cmd->add_option("--noise-px", f->camera.noise_px, "2D Gaussian noise, pixels")
      ->capture_default_str();
  cmd->add_option("--seed", f->camera.seed, "Noise seed")->capture_default_str();
  cmd->add_option("--fps", f->fps, "Output frame rate (the motion is subsampled)")
      ->capture_default_str();
  cmd->add_option("--first", f->first, "First output frame")->capture_default_str();
  cmd->add_option("--count", f->count, "Number of output frames (default: all)");
  cmd->add_flag("--keep-outside", f->keep_outside,
                "Keep joints that fall outside the image in keypoints.json");
  cmd->add_flag("--drop-near-frames", f->camera.drop_near_frames,
                "Leave out frames where the motion comes nearer the camera than 0.5 m");
  cmd->callback([f] { RunProject(*f); });
}

}  // namespace monocap::cli
