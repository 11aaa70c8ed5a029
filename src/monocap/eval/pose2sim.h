// Real-video ground truth from the pose2sim demo (../shared/data/video/pose2sim,
// see its README): a Qualisys calibration in TOML, the person's 3D keypoints
// in an OpenSim TRC file, reprojected into one camera to give 2D truth per
// video frame for the tracking baselines and the tracker.
//
// Conventions:
// - Calibration (Calib_qualisys.toml): one table per camera with `matrix`
//   (K, pixels), `distortions` [k1 k2 p1 p2], `rotation` (Rodrigues vector,
//   world -> camera), `translation` (metres), `size` [W, H] (pixels). A
//   table without `matrix` (e.g. [metadata]) is not a camera. The camera
//   point of a world point X is R X + t, in OpenCV camera axes (X right,
//   Y down, Z forward) — the project's camera axes (camera.h).
// - TRC: tab-separated text. Line 1 "PathFileType ...", line 2 the header
//   keys (DataRate, NumFrames, NumMarkers, Units, ...), line 3 their values,
//   line 4 "Frame# Time <marker> <blank> <blank> ...", line 5 "X1 Y1 Z1 ...",
//   then one row per frame: frame number, time, X Y Z per marker. Empty or
//   non-numeric cells and missing trailing cells are missing data (NaN).
//   Units "m" or "mm" (converted to metres).
// - Axes: pose2sim's TRC is Y up and its axes differ from the calibration's
//   world: world = (Z, X, Y) of the TRC file (the data README).
// - Joints from the 21 pose2sim markers: pelvis = midpoint of RHip and LHip;
//   neck_base = Neck; chest = pelvis + 20/54 (neck_base - pelvis) (Table 2's
//   lower torso over lower + upper torso); head = Head; shoulders, elbows,
//   wrists, hips, knees, ankles = the markers of the same name (R = the
//   subject's right = our right_*).
// - Frames: TRC frame n (from 1) is video frame n - 1 (checked by drawing
//   the reprojection on frame 0 of cam01).
// - Image points come from cv::projectPoints with the distortion as given;
//   K is used as given even when the video's size differs from the
//   calibration's `size` (cam01: 1080 x 1920 video, 1088 x 1920 calibrated:
//   the encoder's padding column block, the principal point stays in
//   pixels). The mismatch is reported in Pose2simTruth::notes. Only such
//   padding is accepted: each calibrated side equal to the video's or up to
//   15 px larger; any other size is an InputError naming the video, the
//   calibration file, the camera and both sizes.
// - The video must have one frame per TRC frame (frames as decoded, up to
//   the last decodable one); another count is an InputError naming both
//   files and both counts. Neither check applies when the image size is
//   given (Pose2simTruthOptions::image_width/height: the video is not read).
// - Person height in pixels (PersonHeightPx): the largest image distance
//   from the head to either ankle.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "monocap/camera/camera.h"
#include "monocap/eval/metrics.h"
#include "monocap/io/init_io.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/lifting/lifter.h"

namespace monocap {

struct CalibratedCamera {
  std::string name;  // the table's key ("cam_01")
  int width = 0, height = 0;  // `size` as calibrated
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::array<double, 4> distortion{};  // k1 k2 p1 p2
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();     // Rodrigues, world -> camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // metres

  Eigen::Matrix3d RotationMatrix() const;
  Eigen::Vector3d ToCamera(const Eigen::Vector3d& world) const;
  // Pixels, with distortion (cv::projectPoints).
  std::vector<Eigen::Vector2d> Project(const std::vector<Eigen::Vector3d>& world) const;
};

// Parses a Qualisys/pose2sim calibration; InputError "<source>: <camera>.<key>: ..."
// for TOML syntax errors, missing or malformed keys, no camera at all.
std::vector<CalibratedCamera> ParseQualisysToml(std::string_view text, const std::string& source);
std::vector<CalibratedCamera> ReadQualisysToml(const std::filesystem::path& path);
// The camera named `name`, compared without '_' and case ("cam01" finds
// "cam_01"); InputError listing the names otherwise.
const CalibratedCamera& FindCamera(const std::vector<CalibratedCamera>& cameras,
                                   const std::string& name, const std::string& source);

struct TrcFrame {
  int number = 0;  // Frame# column (from 1 in pose2sim)
  double time = 0.0;
  std::vector<Eigen::Vector3d> markers;  // metres, TRC axes; NaN if missing
};
struct TrcFile {
  double data_rate = 0.0;
  std::string units;  // as written ("m" / "mm")
  std::vector<std::string> marker_names;
  std::vector<TrcFrame> frames;
  int MarkerIndex(std::string_view name) const;  // -1 if absent
};
// InputError "<source>: line N: ..." for a malformed header, a count that
// disagrees with NumMarkers, a bad frame number, unknown units.
TrcFile ParseTrc(std::string_view text, const std::string& source);
TrcFile ReadTrc(const std::filesystem::path& path);

// world = (Z, X, Y) of the TRC.
inline Eigen::Vector3d TrcToWorld(const Eigen::Vector3d& trc) {
  return {trc.z(), trc.x(), trc.y()};
}
// The 16 joints (world axes, metres) of one TRC frame; InputError naming the
// frame and marker when a needed marker is absent or missing in that frame.
JointPositions JointsFromPose2simFrame(const TrcFile& trc, size_t frame,
                                       const std::string& source);

// Largest image distance from the head to either ankle.
double PersonHeightPx(const ImagePoints& joints);

struct Pose2simTruthOptions {
  std::string camera = "cam01";
  // Relative to the data folder; empty: the unfiltered pose-3d/*.trc.
  std::filesystem::path trc;
  // Size of the tracked video; 0: read from videos/<camera>.mp4 (the
  // calibration's name without '_', lower case: cam_01 -> cam01.mp4).
  int image_width = 0, image_height = 0;
  std::string Check() const;
};

struct Pose2simTruth {
  CalibratedCamera calibration;
  std::filesystem::path trc_path, video_path;
  int image_width = 0, image_height = 0;  // the video's
  double fps = 0.0;                       // the TRC's data rate
  std::vector<int> frame_indices;          // video frame of each truth frame
  std::vector<JointPositions> camera_points;  // R X + t, metres
  std::vector<ImagePoints> image_points;      // pixels
  Skeleton skeleton;                          // mean segment lengths, metres
  double height_px_first = 0.0;  // PersonHeightPx of the first frame
  double height_px_max = 0.0;    // its maximum over frames
  std::vector<std::string> notes;  // size mismatch, joints outside the image

  // The first frame as a tracking initialisation (all 16 joints, unclamped).
  InitFile Init() const;
  // poses.json frames: image, camera, scale (Z / fx), dz and the sign of dz.
  LiftResult AsLiftResult() const;
  // The camera of poses.json metadata: video size, K's principal point, k = 1/fx.
  Camera PinholeCamera() const;
};

// Reads calibration/Calib_qualisys.toml and the TRC under `data_dir`
// (.../video/pose2sim) and reprojects every frame into the chosen camera.
Pose2simTruth MakePose2simTruth(const std::filesystem::path& data_dir,
                                const Pose2simTruthOptions& options);

}  // namespace monocap
