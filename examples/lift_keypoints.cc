// Example: lift a keypoint file to 3D through the library API alone.
//
//   lift_keypoints KEYPOINTS.json FOCAL_PX OUTDIR
//
// Reads keypoints (our JSON, an OpenPose folder or COCO JSON), lifts them with
// Table 2 lengths, the paper's first-frame root scale and continuity of depth
// signs, and writes poses.json, poses.csv and motion.bvh into OUTDIR.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "monocap/camera/camera.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/lifting/lifter.h"
#include "monocap/util/error.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: " << argv[0] << " KEYPOINTS FOCAL_PX OUTDIR\n";
    return 2;
  }
  try {
    const monocap::KeypointSequence keypoints = monocap::ReadKeypoints(argv[1]);
    const monocap::Camera camera =
        monocap::Camera::FromFocalPx(keypoints.width, keypoints.height, std::atof(argv[2]));
    monocap::Lifter lifter(monocap::Skeleton(), camera, monocap::LiftOptions{},
                           std::make_unique<monocap::ContinuitySignPolicy>());
    const monocap::LiftResult result = lifter.LiftSequence(keypoints);

    monocap::PosesMetadata metadata;
    metadata.source = argv[1];
    metadata.camera = camera;
    metadata.skeleton = lifter.skeleton();
    metadata.projection_model = "perspective";
    metadata.sign_policy = lifter.sign_policy().Name();
    metadata.root_scale_mode = monocap::RootScaleModeName(lifter.options().root_scale);
    metadata.fps = keypoints.fps;
    std::filesystem::create_directories(argv[3]);
    monocap::WriteMotionOutputs(argv[3], result, metadata);
    std::cout << result.summary.BriefReport() << "\n";
  } catch (const monocap::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
