// Example: track a video through the library API alone, as `monocap track`
// does, with a progress line of its own.
//
//   track_video VIDEO INIT FOCAL_PX OUTDIR
//
// INIT is an initialisation file (init.json: the joints marked on one frame)
// or another detector's keypoints (OpenPose folder, COCO JSON, monocap
// keypoints), from whose first complete frame tracking starts. Writes
// poses.json, poses.csv, motion.bvh and overlay.mp4 into OUTDIR with the
// default tracker (docs/tracking.md).
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "monocap/camera/camera.h"
#include "monocap/marking/keypoint_init.h"
#include "monocap/tracking/track_video.h"
#include "monocap/util/error.h"
#include "monocap/video/video_source.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: " << argv[0] << " VIDEO INIT FOCAL_PX OUTDIR\n";
    return 2;
  }
  try {
    auto video = monocap::VideoSource::Open(argv[1]);
    // Keypoints without a size or rate of their own take the video's.
    monocap::KeypointReadOptions read;
    read.image_width = video->width();
    read.image_height = video->height();
    const monocap::InitSource init = monocap::ReadInitSource(argv[2], read);

    monocap::TrackVideoInput input;
    input.video_name = argv[1];
    input.init = init.init;
    input.init_name = argv[2];
    if (init.from_keypoints)
      input.init_from_keypoints = nlohmann::json{{"format", init.keypoint_format},
                                                 {"frame", init.init.frame}};
    input.camera =
        monocap::Camera::FromFocalPx(video->width(), video->height(), std::atof(argv[3]));
    input.camera_source = "focal length given";
    input.skeleton_source = "estimated from the marked frame";

    monocap::TrackVideoCallbacks callbacks;
    callbacks.progress = [](int done, int total) {
      std::fprintf(stderr, "\rframe %d of %d", done, total);
    };
    const monocap::TrackVideoResult r =
        monocap::TrackVideo(*video, input, monocap::TrackVideoOptions{}, argv[4], callbacks);
    std::cerr << "\n";
    std::cout << r.tracking.BriefReport() << "\n"
              << r.frames << " frames, " << r.TrackingFps() << " frames/s; wrote "
              << r.files.poses_json.string() << "\n";
  } catch (const monocap::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
