// Example: lift a keypoint file to 3D through the library API alone.
//
//   lift_keypoints KEYPOINTS FOCAL_PX OUTDIR [WxH]
//
// Reads keypoints (our JSON, an OpenPose folder or COCO JSON; WxH is the
// image size for formats that carry none, as OpenPose's; with several
// people detected, the performer is followed), lifts them as `monocap lift`
// does by default — the sequence lifter: depth signs decided over the whole
// sequence, the root's depth estimated in every frame, long sequences in
// overlapping chunks — with Table 2's proportions, and writes poses.json,
// poses.csv and motion.bvh into OUTDIR. (The paper's own pipeline, a root
// fixed at frame 0 and a sign rule per frame, is monocap::Lifter;
// docs/lifting.md compares the two.)
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <utility>

#include "monocap/camera/camera.h"
#include "monocap/io/atomic_file.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/util/error.h"

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::cerr << "usage: " << argv[0] << " KEYPOINTS FOCAL_PX OUTDIR [WxH]\n";
    return 2;
  }
  try {
    monocap::KeypointReadOptions read;
    if (argc == 5 && std::sscanf(argv[4], "%dx%d", &read.image_width, &read.image_height) != 2) {
      std::cerr << "usage: WxH, e.g. 1920x1080, got " << argv[4] << "\n";
      return 2;
    }
    const monocap::KeypointSequence keypoints = monocap::ReadKeypoints(argv[1], read);
    const monocap::Camera camera =
        monocap::Camera::FromFocalPx(keypoints.width, keypoints.height, std::atof(argv[2]));
    const monocap::Skeleton skeleton;            // Table 2's proportions, relative units
    const monocap::SequenceLiftOptions options;  // the defaults: the best measured
    monocap::LiftResult result;
    result.summary = monocap::LiftSequenceInChunks(
        keypoints, skeleton, camera, options,
        [&](monocap::LiftedFrame&& frame) { result.frames.push_back(std::move(frame)); });

    monocap::PosesMetadata metadata;
    metadata.source = argv[1];
    metadata.camera = camera;
    metadata.skeleton = skeleton;
    metadata.projection_model = monocap::ProjectionModelName(options.model);
    metadata.sign_policy = monocap::SequenceSignModeName(options.signs);
    metadata.root_scale_mode = monocap::RootDepthModeName(options.root);
    metadata.fps = keypoints.fps;
    metadata.extra["method"] = options.ToJson();
    monocap::MakeOutputFolder(argv[3]);
    monocap::WriteMotionOutputs(argv[3], result, metadata);
    std::cout << result.summary.BriefReport() << "\n";
  } catch (const monocap::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
