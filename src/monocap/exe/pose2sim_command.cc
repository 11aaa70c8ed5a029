// monocap pose2sim-truth --data DIR/video/pose2sim --camera cam01 -o OUTDIR
// 2D/3D ground truth of the pose2sim demo in one camera: init.json,
// truth.json and frame0_check.png (the reprojection drawn on the first frame).
#include <cmath>
#include <iostream>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "monocap/eval/pose2sim.h"
#include "monocap/io/init_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/util/error.h"
#include "monocap/video/video_source.h"
#include "monocap/video/video_writer.h"
#include "options.h"

namespace monocap::cli {
namespace {

struct Pose2simFlags {
  std::string data;
  std::string out_dir;
  Pose2simTruthOptions options;
  std::string trc;
  bool no_check_image = false;
};

void RunPose2simTruth(const Pose2simFlags& f) {
  Pose2simTruthOptions o = f.options;
  o.trc = f.trc;
  const Pose2simTruth truth = MakePose2simTruth(f.data, o);
  const std::filesystem::path dir(f.out_dir);
  // The outputs may not be the files read (--trc truth.json into its own
  // folder replaced the markers with the truth).
  RefuseOverlappingPaths({{dir / "init.json", "the output init.json"},
                          {dir / "truth.json", "the output truth.json"},
                          {dir / "frame0_check.png", "the output frame0_check.png"}},
                         {{truth.trc_path, "TRC file"}, {truth.video_path, "video"}});
  // The initialisation checked before the output folder is made: a joint
  // outside the image is the calibration's fault (its distortion, its
  // camera), not the output file's.
  const InitFile init = truth.Init();
  try {
    (void)InitToJson(init);
  } catch (const InputError& e) {
    ThrowInputError(truth.trc_path.string(), " through camera ", truth.calibration.name,
                    " of the calibration: ", e.what(),
                    "; expected the calibration of this video (its distortions, its camera)");
  }
  MakeOutputFolder(f.out_dir);
  WriteInitFile(dir / "init.json", init);

  PosesMetadata meta = PosesMetadata::GroundTruth(truth.trc_path.string(), truth.PinholeCamera(),
                                                  truth.skeleton, truth.fps);
  const CalibratedCamera& c = truth.calibration;
  meta.extra["pose2sim"] = {
      {"camera", c.name},
      {"video", truth.video_path.string()},
      {"calibrated_size", {c.width, c.height}},
      {"K", {{c.K(0, 0), c.K(0, 1), c.K(0, 2)}, {c.K(1, 0), c.K(1, 1), c.K(1, 2)},
             {c.K(2, 0), c.K(2, 1), c.K(2, 2)}}},
      {"distortions", c.distortion},
      {"rotation", {c.rotation.x(), c.rotation.y(), c.rotation.z()}},
      {"translation", {c.translation.x(), c.translation.y(), c.translation.z()}},
      {"frame_alignment", "TRC frame n = video frame n - 1"},
      {"person_height_px_first", truth.height_px_first},
      {"person_height_px_max", truth.height_px_max},
      {"notes", truth.notes}};
  WritePosesJson(dir / "truth.json", truth.AsLiftResult(), meta);

  if (!f.no_check_image) {
    const auto video = VideoSource::Open(truth.video_path);
    VideoFrame frame;
    bool found = false;
    while (video->Next(&frame))
      if (frame.index == truth.frame_indices.front()) {
        found = true;
        break;
      }
    if (!found)
      ThrowInputError(truth.video_path.string(), ": frame ", truth.frame_indices.front(),
                      " cannot be read");
    const auto& points = truth.image_points.front();
    auto at = [&](int j) { return cv::Point2d(points[j].x(), points[j].y()); };
    for (int j = 0; j < kNumJoints; ++j)
      if (const int p = ParentJoint(j); p >= 0)
        cv::line(frame.image, at(p), at(j), cv::Scalar(0, 255, 0), 3, cv::LINE_AA);
    for (int j = 0; j < kNumJoints; ++j)
      cv::circle(frame.image, at(j), 6, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
    const auto png = dir / "frame0_check.png";
    WritePngAtomically(png, frame.image);
  } else {
    // An earlier run's check image is of another camera or truth.
    std::error_code ec;
    std::filesystem::remove(dir / "frame0_check.png", ec);
  }

  std::cout << "pose2sim " << c.name << ": " << truth.image_points.size() << " frames at "
            << truth.fps << " fps (video frames " << truth.frame_indices.front() << ".."
            << truth.frame_indices.back() << "), image " << truth.image_width << "x"
            << truth.image_height << "\n";
  std::cout << "person height: " << std::lround(truth.height_px_first) << " px in frame "
            << truth.frame_indices.front() << ", " << std::lround(truth.height_px_max)
            << " px max over frames (head to the farther ankle)\n";
  for (const auto& note : truth.notes) std::cout << "note: " << note << "\n";
  std::cout << "wrote init.json, truth.json" << (f.no_check_image ? "" : ", frame0_check.png")
            << " in " << f.out_dir << "\n";
}

}  // namespace

void RegisterPose2simCommand(CLI::App& app) {
  auto f = std::make_shared<Pose2simFlags>();
  CLI::App* cmd = app.add_subcommand(
      "pose2sim-truth",
      "2D/3D ground truth of the pose2sim demo reprojected into one camera: init.json, truth.json");
  cmd->add_option("--data", f->data, "The pose2sim folder (.../video/pose2sim)")->required();
  cmd->add_option("--camera", f->options.camera, "Camera (cam01..cam04)")->capture_default_str();
  cmd->add_option("--trc", f->trc,
                  "TRC file relative to the folder (default: the unfiltered pose-3d/*.trc)");
  cmd->add_option("-o,--out", f->out_dir, "Output folder")->required();
  cmd->add_flag("--no-check-image", f->no_check_image,
                "Do not draw the reprojection on the first frame (frame0_check.png)");
  cmd->callback([f] { RunPose2simTruth(*f); });
}

}  // namespace monocap::cli
