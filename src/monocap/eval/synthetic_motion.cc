#include "monocap/eval/synthetic_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "monocap/kinematics/kinematics.h"
#include "monocap/util/error.h"

namespace monocap {

std::string ArmSpiralOptions::Check() const {
  if (frames < 2) return "a spiral needs at least 2 frames";
  // 100 000 frames is 55 minutes at 30 fps; more is a typing error (2^31
  // ran out of memory).
  if (frames > 100'000) return "a spiral has at most 100000 frames";
  if (!(fps > 0)) return "fps must be positive";
  if (!(height_m > 0)) return "height must be positive";
  if (lead_in_frames < 0 || lead_in_frames >= frames)
    return StrCat("the lead-in of ", lead_in_frames, " frames (standing still before the arm moves) "
                  "must be shorter than the motion's ", frames, " frames; expected at least ",
                  std::max(2, lead_in_frames + 1), " frames");
  return {};
}

GroundTruthMotion MakeArmSpiralMotion(const ArmSpiralOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("arm spiral: ", e);
  const double d2r = std::numbers::pi / 180.0;
  const Skeleton sk = Skeleton().WithHeightMetres(o.height_m);
  GroundTruthMotion m;
  m.fps = o.fps;
  m.source = "built-in arm spiral";
  for (int i = 0; i < o.frames; ++i) {
    const double blend = o.lead_in_frames > 0 ? std::min(1.0, i / double(o.lead_in_frames)) : 1.0;
    const double w = 0.5 - 0.5 * std::cos(std::numbers::pi * blend);  // smooth start
    const double t = std::max(0, i - o.lead_in_frames) / double(o.frames - o.lead_in_frames - 1);
    SegmentAngles a{};
    // Left upper arm: raised out to the side (alpha > 0 swings the hanging
    // arm toward the subject's left) and forward (gamma > 0 brings it toward
    // the camera for a left arm hanging down).
    a[kLeftUpperArm].alpha = w * 50 * d2r;
    a[kLeftUpperArm].gamma = w * 25 * d2r;
    const double cone = (o.start_cone_deg + (o.end_cone_deg - o.start_cone_deg) * t) * d2r * w;
    const double phi = 2 * std::numbers::pi * o.turns * t;
    const Eigen::Vector3d dir(std::sin(cone) * std::cos(phi), -std::cos(cone),
                              std::sin(cone) * std::sin(phi));
    a[kLeftLowerArm] = SegmentAnglesFromDirection(kLeftLowerArm, dir);
    // A gentle sway of the torso so that the root segment is not frozen.
    a[kLowerTorso].alpha = 3 * d2r * std::sin(2 * std::numbers::pi * i / 150.0) * w;
    const JointPositions cam = ForwardKinematics(Eigen::Vector3d::Zero(), a, sk);
    JointPositions world;
    for (int j = 0; j < kNumJoints; ++j) world[j] = CameraFromBase().transpose() * cam[j];
    // Stand on the ground: pelvis at leg height.
    for (auto& p : world) p.y() += sk.Length(kRightThigh) + sk.Length(kRightLeg);
    m.world.push_back(world);
  }
  return m;
}

}  // namespace monocap
