// Example: lift a keypoint file to 3D through the library API alone.
//
//   lift_keypoints KEYPOINTS FOCAL_PX OUTDIR [WxH]
//
// Reads keypoints (our JSON, an OpenPose folder or COCO JSON; WxH is the
// image size for formats that carry none, as OpenPose's; with several
// people detected, the performer is followed), lifts them as `monocap lift`
// does by default (monocap::LiftToFiles, the command's pipeline) — the
// sequence lifter: depth signs decided over the whole sequence, the root's
// depth estimated in every frame, long sequences in overlapping chunks —
// with Table 2's proportions, and writes poses.json, poses.csv and
// motion.bvh into OUTDIR. (The paper's own pipeline, a root fixed at frame 0
// and a sign rule per frame, is LiftRunOptions::pipeline kFrameByFrame, or
// monocap::Lifter itself; docs/lifting.md compares the two.)
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <utility>

#include "monocap/camera/camera.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/lift_run.h"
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
    // What monocap lift does with these arguments: LiftToFiles is its pipeline.
    monocap::LiftRunInput input;
    input.keypoints = monocap::ReadKeypoints(argv[1], read, &input.format, &input.people);
    input.camera = monocap::Camera::FromFocalPx(input.keypoints.width, input.keypoints.height,
                                                std::atof(argv[2]));
    input.camera_source = "focal length given";
    input.skeleton_source = "Table 2 default lengths";  // monocap::Skeleton(): relative units
    const monocap::LiftRunOptions options;  // the defaults: the best measured
    const monocap::LiftRunResult run = monocap::LiftToFiles(std::move(input), options, argv[3]);
    std::cout << run.summary.BriefReport() << "\nwrote " << run.files.poses_json.string()
              << "\n";
  } catch (const monocap::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
