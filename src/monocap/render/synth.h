// Synthetic tracking inputs with exact ground truth (`monocap synth`,
// docs/synth.md): a motion (a BVH through LoadMocapMotion, or the paper's
// §6.3 arm spiral) rendered as a clothed person in a room through the
// virtual camera of eval/virtual_camera.h, with the files the tracker and
// the evaluation read.
//
// Conventions:
// - World: the motion's axes, Y up, metres; camera placement, pixels and
//   camera axes as ProjectMotion (azimuth 0 in front of the subject as it
//   stands in the first frame), aimed at the first frame's hip centre.
// - The sequence starts in the paper's initialisation pose (§4: standing,
//   facing the camera, arms straight at the sides): the rest pose of the
//   motion's mean skeleton, facing where the motion's first frame faces
//   (from its hips), its pelvis above the first frame's pelvis with the lower
//   foot at the first frame's lowest ankle height. The girdles (hip segments,
//   clavicles) keep the first frame's angle in the image plane (alpha in
//   their parent's frame): they are bone, rigid with the pelvis and chest.
//   Aiming at frame 0's hip centre (aim_at_hip_centre) frames the rest pose
//   as a body with level hips is framed. Over `lead_in_frames` frames
//   it blends into the motion's first frame (each segment's direction in its
//   parent's frame slerped, the pelvis and the segment lengths interpolated,
//   cosine ease), then the motion follows. The spiral has this lead-in built
//   in (ArmSpiralOptions::lead_in_frames), so nothing is prepended to it.
// - `frames` counts every output frame, lead-in included.
// - Outputs in the output folder: video.mp4 (MPEG-4), init.json (frame 0's
//   exact joints, the renderer's rectangle widths), truth.json (poses.json
//   format, the exact 3D and 2D), keypoints.json (exact 2D, no noise) and
//   skeleton.json (the mean segment lengths, metres).
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "monocap/eval/virtual_camera.h"
#include "monocap/render/body_renderer.h"

namespace monocap {

struct SynthOptions {
  std::string motion_path;  // a BVH file; empty when `spiral`
  bool spiral = false;
  VirtualCameraOptions camera = [] {
    VirtualCameraOptions o;
    o.elevation_deg = 0.0;
    return o;
  }();
  double fps = 30.0;        // the motion is subsampled to (about) this rate
  int frames = -1;          // total output frames; -1: the whole motion (spiral: 300)
  int lead_in_frames = 30;
  unsigned seed = 1;        // background pattern and noise
  bool contact_shadow = true;
  BodyAppearance appearance;
  std::string Check() const;
};

// Prepends `frames` frames that blend from the facing rest pose into the
// motion's first frame (see above). `frames` = 0 returns the motion unchanged.
GroundTruthMotion PrependRestLeadIn(const GroundTruthMotion& motion, int frames);

// The motion as it will be rendered: loaded or generated, subsampled,
// truncated to `frames`, with the lead-in.
GroundTruthMotion MakeSynthMotion(const SynthOptions& options);

struct SynthResult {
  int frames = 0;
  int lead_in_frames = 0;
  double fps = 0.0;
  int width = 0, height = 0;
  std::string source;
  double seconds = 0.0;  // wall time of the whole run (mostly rendering and encoding)
  std::filesystem::path out_dir;
  std::string Summary() const;  // one line
};

// Renders and writes everything into `out_dir` (created if missing);
// `progress`, when given, after each frame rendered (frames done, total).
// InputError for bad options, an unreadable motion, a subject that leaves
// frame 0's image or comes nearer the camera than its minimum depth.
SynthResult Synthesize(const SynthOptions& options, const std::filesystem::path& out_dir,
                       const std::function<void(int done, int total)>& progress = {});

}  // namespace monocap
