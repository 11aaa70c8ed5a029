// monocap synth [MOTION.bvh | --spiral] -o OUTDIR [camera and timing options]:
// a rendered test video of a clothed person with exact ground truth.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "monocap/render/synth.h"
#include "monocap/util/error.h"
#include "options.h"
#include "progress.h"

namespace monocap::cli {
namespace {

struct SynthFlags {
  std::string out_dir;
  bool no_shadow = false;
  SynthOptions options;
};

void RunSynth(SynthFlags& f) {
  if (f.options.motion_path.empty() && !f.options.spiral)
    throw CLI::RequiredError("a MOTION file or --spiral");
  f.options.contact_shadow = !f.no_shadow;
  // The flags named before the library's checks, which name its fields.
  CheckVirtualCameraFlags(f.options.camera);
  const SynthOptions& o = f.options;
  // FFmpeg's writer refuses frame rates far from any camera's; 100 000
  // frames is 55 minutes at 30 fps, more a typing error (and memory).
  constexpr int kMaxFrames = 100'000;
  if (!(std::isfinite(o.fps) && o.fps >= 1 && o.fps <= 1000))
    ThrowInputError("--fps: ", o.fps, "; expected 1 to 1000 frames per second");
  if (o.frames == 0 || o.frames < -1 || o.frames > kMaxFrames)
    ThrowInputError("--frames: ", o.frames, "; expected 1 to ", kMaxFrames, " frames");
  if (o.lead_in_frames < 0 || o.lead_in_frames > kMaxFrames)
    ThrowInputError("--lead-in-frames: ", o.lead_in_frames, "; expected 0 to ", kMaxFrames,
                    " frames");
  const int total = o.frames > 0 ? o.frames : o.spiral ? 300 : -1;
  if (total > 0 && o.lead_in_frames >= total)
    ThrowInputError("--lead-in-frames: ", o.lead_in_frames, "; expected fewer than the ", total,
                    o.frames > 0 ? " --frames asked for" : " frames of the spiral");
  if (o.camera.width % 2 != 0 || o.camera.height % 2 != 0 || o.camera.width > 8192 ||
      o.camera.height > 8192)
    ThrowInputError("--width/--height: ", o.camera.width, "x", o.camera.height,
                    "; expected even sizes of at most 8192 pixels (the video codec needs even "
                    "ones)");
  if (o.appearance.supersampling < 1 || o.appearance.supersampling > 8)
    ThrowInputError("--supersampling: ", o.appearance.supersampling, "; expected 1 to 8");
  std::optional<ProgressBar> bar;
  const SynthResult result = Synthesize(f.options, f.out_dir, [&](int done, int total) {
    if (!bar) bar.emplace(total);
    bar->Update(done, done == total);
  });
  if (bar) bar->Finish();
  std::cout << result.Summary() << "\n";
}

}  // namespace

void RegisterSynthCommand(CLI::App& app) {
  auto f = std::make_shared<SynthFlags>();
  SynthOptions& o = f->options;
  CLI::App* cmd = app.add_subcommand(
      "synth",
      "Render a test video of a clothed person from a BVH motion or the paper's arm spiral, "
      "with init.json and exact ground truth");
  CLI::Option* motion =
      cmd->add_option("motion", o.motion_path, "BVH motion (CMU or our own export)");
  cmd->add_flag("--spiral", o.spiral, "The paper's 6.3 left-arm spiral instead of a BVH")
      ->excludes(motion);
  cmd->add_option("-o,--out", f->out_dir, "Output folder")->required();
  cmd->add_option("--width", o.camera.width, "Image width, pixels")->capture_default_str();
  cmd->add_option("--height", o.camera.height, "Image height, pixels")->capture_default_str();
  cmd->add_option("--focal-px", o.camera.focal_px, "Focal length, pixels")->capture_default_str();
  cmd->add_option("--distance-m", o.camera.distance_m, "Camera to the first frame's hip centre")
      ->capture_default_str();
  cmd->add_option("--azimuth-deg", o.camera.azimuth_deg,
                  "0 = in front of the subject, positive toward the subject's left")
      ->capture_default_str();
  cmd->add_option("--elevation-deg", o.camera.elevation_deg, "Positive = above")
      ->capture_default_str();
  cmd->add_option("--fps", o.fps, "Output frame rate (the motion is subsampled)")
      ->capture_default_str();
  cmd->add_option("--frames", o.frames,
                  "Total output frames, lead-in included (default: the whole motion; spiral 300)");
  cmd->add_option("--lead-in-frames", o.lead_in_frames,
                  "Frames blending from the initialisation pose into the motion")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Background pattern seed")->capture_default_str();
  cmd->add_option("--supersampling", o.appearance.supersampling,
                  "Samples per pixel along each axis (anti-aliasing)")
      ->capture_default_str();
  cmd->add_flag("--no-shadow", f->no_shadow, "No contact shadow under the feet");
  cmd->callback([f] { RunSynth(*f); });
}

}  // namespace monocap::cli
