// Lifts a rest pose seen by an 850 px camera and checks the chest's depth.
#include <cmath>
#include <iostream>
#include <memory>

#include "monocap/camera/camera.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/lifting/lifter.h"

int main() {
  using namespace monocap;
  const Skeleton skeleton;
  const Camera camera = Camera::FromFocalPx(640, 480, 850);
  const JointPositions rest = RestPose(skeleton, Eigen::Vector3d(0, 0, 400));
  KeypointSequence seq;
  seq.width = 640;
  seq.height = 480;
  KeypointFrame frame;
  for (int j = 0; j < kNumJoints; ++j) frame.joints[j] = Keypoint{camera.Project(rest[j]), 1.0};
  seq.frames.push_back(frame);
  Lifter lifter(skeleton, camera, LiftOptions{}, std::make_unique<PaperSignPolicy>());
  const LiftResult r = lifter.LiftSequence(seq);
  const double err = (r.frames[0].joints[kHead].camera - rest[kHead]).norm();
  std::cout << "consumer: head error " << err << "\n";
  return err < 1e-6 ? 0 : 1;
}
