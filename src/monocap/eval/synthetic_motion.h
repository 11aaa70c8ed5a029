// Motions the project generates itself (the built-in demo, tests).
//
// Conventions: world = the body's base frame (kinematics.h): X the
// subject's left, Y up, Z the subject's forward; metres.
#pragma once

#include <string>

#include "monocap/eval/virtual_camera.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct ArmSpiralOptions {
  int frames = 300;
  double fps = 30.0;
  double height_m = 1.75;  // the performer (Table 2 proportions)
  int lead_in_frames = 30;  // blend from the rest pose (arms at the sides)
  double turns = 1.0;       // the forearm's alpha sweeps 360 deg per turn
  double start_cone_deg = 80.0;  // forearm's angle from the upper arm, decreasing
  double end_cone_deg = 10.0;
  std::string Check() const;
};

// The paper's §6.3 sequence: the subject stands facing the camera and the
// left arm moves in a decreasing spiral (upper arm raised forward and out,
// the forearm circling it with a shrinking cone).
GroundTruthMotion MakeArmSpiralMotion(const ArmSpiralOptions& options = {});

}  // namespace monocap
