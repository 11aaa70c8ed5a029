#include "monocap/render/synth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>
#include <system_error>

#include <Eigen/Geometry>

#include "monocap/eval/experiments.h"
#include "monocap/eval/synthetic_motion.h"
#include "monocap/io/atomic_file.h"
#include "monocap/io/init_io.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/render/background.h"
#include "monocap/util/error.h"
#include "monocap/video/video_writer.h"

namespace monocap {
namespace {

using Eigen::Vector3d;

// Spherical interpolation between two directions (any lengths > 0).
Vector3d Slerp(const Vector3d& from, const Vector3d& to, double w) {
  const Vector3d a = from.normalized(), b = to.normalized();
  const double cos_angle = std::clamp(a.dot(b), -1.0, 1.0);
  const double angle = std::acos(cos_angle);
  if (angle < 1e-9) return b;
  Vector3d axis = a.cross(b);
  if (axis.norm() < 1e-9) axis = a.unitOrthogonal();  // opposite: turn about any normal
  return Eigen::AngleAxisd(w * angle, axis.normalized()) * a;
}

}  // namespace

std::string SynthOptions::Check() const {
  if (spiral == !motion_path.empty())
    return "give either a motion file or the spiral (exactly one)";
  if (const std::string e = camera.Check(); !e.empty()) return "camera: " + e;
  // Each frame is drawn in memory, supersampled: 8192 x 8192 is 200 MB a
  // frame before supersampling.
  constexpr int kMaxSide = 8192;
  if (camera.width > kMaxSide || camera.height > kMaxSide)
    return "image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
           ": expected at most " + std::to_string(kMaxSide) + " pixels a side";
  // The video codec (MPEG-4 Part 2) takes even sizes only: an odd one came
  // out a pixel smaller than init.json and truth.json said.
  if (camera.width % 2 != 0 || camera.height % 2 != 0)
    return "image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
           ": expected even width and height (the video codec needs them)";
  // FFmpeg's writer refuses frame rates far from any camera's (1e9, 1e-7).
  if (!(std::isfinite(fps) && fps >= 1 && fps <= 1000))
    return StrCat("fps must be within 1 to 1000 frames per second, got ", fps);
  // A person about 1.7 m tall must be big enough in the image to be drawn
  // and tracked.
  constexpr double kMinPersonPx = 16;
  if (camera.focal_px * 1.7 / camera.distance_m < kMinPersonPx)
    return StrCat("a person 1.7 m tall at ", camera.distance_m,
                            " m with a focal length of ", camera.focal_px, " px is ",
                            camera.focal_px * 1.7 / camera.distance_m, " px tall; expected at "
                            "least ", kMinPersonPx, " px (a nearer camera or a longer focal "
                            "length)");
  if (frames == 0 || frames < -1) return "frames must be positive";
  if (lead_in_frames < 0) return "lead-in frames must be >= 0";
  if (frames > 0 && lead_in_frames >= frames)
    return "the lead-in (" + std::to_string(lead_in_frames) + " frames) must be shorter than the " +
           std::to_string(frames) + " frames asked for";
  if (const std::string e = appearance.Check(); !e.empty()) return "appearance: " + e;
  return {};
}

GroundTruthMotion PrependRestLeadIn(const GroundTruthMotion& motion, int frames) {
  if (motion.world.empty()) ThrowInputError(motion.source, ": motion has no frames");
  if (frames <= 0) return motion;
  const JointPositions& first = motion.world.front();
  const Skeleton mean = MeanSegmentLengths(motion.world, motion.source);

  // The body frame of the first frame: X its left (from the hips), Y up, Z forward.
  const Vector3d up = Vector3d::UnitY();
  Vector3d left = first[kLeftHip] - first[kRightHip];
  left -= left.dot(up) * up;
  if (left.norm() < 1e-9)
    ThrowInputError(motion.source, ": frame 0 hips coincide; cannot tell which way it faces");
  left.normalize();
  Eigen::Matrix3d world_from_base;
  world_from_base.col(0) = left;
  world_from_base.col(1) = up;
  world_from_base.col(2) = left.cross(up);
  // "Facing camera" coordinates for the kinematics: camera axes of a camera
  // in front of the subject (kinematics.h), origin at the first pelvis.
  const Eigen::Matrix3d world_from_ik = world_from_base * CameraFromBase().transpose();
  const Vector3d origin = first[kPelvis];
  auto to_ik = [&](const Vector3d& p) -> Vector3d { return world_from_ik.transpose() * (p - origin); };
  auto from_ik = [&](const Vector3d& c) -> Vector3d { return origin + world_from_ik * c; };

  JointPositions target;
  for (int j = 0; j < kNumJoints; ++j) target[j] = to_ik(first[j]);
  const SegmentAngles target_angles = InverseKinematics(target);
  std::array<double, kNumSegments> target_lengths{};
  for (int s = 0; s < kNumSegments; ++s)
    target_lengths[s] = (target[ChildJoint(s)] - target[ParentJointOfSegment(s)]).norm();

  // The rest pose's segment directions in their parents' frames. The
  // girdles (hip segments, clavicles) are bone, rigid with the pelvis and
  // the chest: they keep the first frame's angle in the image plane (a
  // mocap skeleton's hip joints lie well below its root) and only lose
  // their turn toward the camera, so that the lead-in does not swing them
  // through 50-65 degrees, which no body does.
  std::array<Vector3d, kNumSegments> rest_dirs;
  SegmentAngles rest_angles{};
  for (int s = 0; s < kNumSegments; ++s)
    if (!IsVerticalSegment(s)) rest_angles[s].alpha = target_angles[s].alpha;
  // Their children (thighs, upper arms) still hang straight down.
  for (int s = 0; s < kNumSegments; ++s) {
    const int parent = ParentSegment(s);
    if (parent >= 0 && !IsVerticalSegment(parent)) rest_angles[s].alpha = -rest_angles[parent].alpha;
  }
  for (int s = 0; s < kNumSegments; ++s)
    rest_dirs[s] = RotationFromEulerZYX(rest_angles[s]) * RestDirection(s);
  // The rest pose stands on the first frame's lower ankle (IK Y is down).
  const JointPositions rest_at_origin = ForwardKinematics(Vector3d::Zero(), rest_angles, mean);
  const double rest_leg = std::max(rest_at_origin[kRightAnkle].y(), rest_at_origin[kLeftAnkle].y());
  const double ankle_y = std::min(first[kRightAnkle].y(), first[kLeftAnkle].y());
  Vector3d rest_pelvis_world = first[kPelvis];
  rest_pelvis_world.y() = ankle_y + rest_leg;
  const Vector3d rest_pelvis = to_ik(rest_pelvis_world);

  GroundTruthMotion out;
  out.fps = motion.fps;
  out.source = motion.source;
  out.world.reserve(motion.world.size() + frames);
  for (int i = 0; i < frames; ++i) {
    const double w = 0.5 - 0.5 * std::cos(std::numbers::pi * i / frames);
    SegmentAngles angles{};
    std::array<double, kNumSegments> lengths{};
    for (int s = 0; s < kNumSegments; ++s) {
      const Vector3d& rest_dir = rest_dirs[s];
      const Vector3d target_dir = RotationFromEulerZYX(target_angles[s]) * RestDirection(s);
      angles[s] = SegmentAnglesFromDirection(s, Slerp(rest_dir, target_dir, w));
      lengths[s] = (1 - w) * mean.Length(s) + w * target_lengths[s];
    }
    const Vector3d pelvis = (1 - w) * rest_pelvis + w * target[kPelvis];
    const JointPositions ik = ForwardKinematics(pelvis, angles, Skeleton(lengths, true));
    JointPositions world;
    for (int j = 0; j < kNumJoints; ++j) world[j] = from_ik(ik[j]);
    out.world.push_back(world);
  }
  out.world.insert(out.world.end(), motion.world.begin(), motion.world.end());
  return out;
}

GroundTruthMotion MakeSynthMotion(const SynthOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("synth: ", e);
  if (o.spiral) {
    ArmSpiralOptions so;
    so.frames = o.frames > 0 ? o.frames : 300;
    so.fps = o.fps;
    so.lead_in_frames = o.lead_in_frames;
    if (const std::string e = so.Check(); !e.empty()) ThrowInputError("synth: spiral: ", e);
    return MakeArmSpiralMotion(so);
  }
  GroundTruthMotion m = LoadMocapMotion(o.motion_path);
  if (m.world.empty()) ThrowInputError(o.motion_path, ": the motion has no frames");
  const int stride = SubsampleStride(m.fps, o.fps);
  m = Subsample(m, stride);
  if (o.frames > 0) {
    const size_t keep = static_cast<size_t>(o.frames - o.lead_in_frames);
    if (m.world.size() > keep) m.world.resize(keep);
  }
  return PrependRestLeadIn(m, o.lead_in_frames);
}

std::string SynthResult::Summary() const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << "monocap synth: rendered " << frames << " frames (" << lead_in_frames
      << " lead-in) of " << source << " at " << width << "x" << height << ", " << fps
      << " fps in " << seconds << " s ("
      << (frames > 0 ? 1000.0 * seconds / frames : 0.0)
      << " ms/frame); wrote video.mp4, init.json, truth.json, keypoints.json, skeleton.json in "
      << out_dir.string();
  return out.str();
}

SynthResult Synthesize(const SynthOptions& o, const std::filesystem::path& out_dir,
                       const std::function<void(int done, int total)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  const GroundTruthMotion motion = MakeSynthMotion(o);
  VirtualCameraOptions vc = o.camera;
  vc.noise_px = 0.0;
  vc.drop_near_frames = false;
  vc.aim_at_hip_centre = true;  // the rest pose framed as with level hips
  const ProjectedMotion pm = ProjectMotion(motion, vc);
  const Camera& camera = pm.camera;

  // Frame 0 is the initialisation: every joint must be in the picture.
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d& p = pm.image_truth.front()[j];
    if (!(p.x() >= 0 && p.y() >= 0 && p.x() <= camera.width && p.y() <= camera.height))
      ThrowInputError("synth: ", motion.source, ": frame 0: joint ", JointName(j),
                      " projects to (", p.x(), ", ", p.y(), "), outside the ", camera.width, "x",
                      camera.height,
                      " image; move the camera back (--distance-m) or shorten the focal length "
                      "(--focal-px)");
  }

  const BodyRenderer renderer(pm.skeleton, o.appearance);
  // The room: the floor under the lowest sole, the wall behind every joint.
  double floor_y = 1e300, max_depth = 0;
  const Vector3d view = pm.camera_from_world.row(2).transpose();
  Vector3d forward(view.x(), 0, view.z());
  if (forward.norm() < 1e-9) forward = Vector3d::UnitZ();
  forward.normalize();
  for (const JointPositions& f : motion.world) {
    floor_y = std::min({floor_y, f[kRightAnkle].y(), f[kLeftAnkle].y()});
    for (const Vector3d& p : f) max_depth = std::max(max_depth, (p - pm.camera_centre).dot(forward));
  }
  floor_y -= renderer.AnkleToSole();
  RoomOptions room;
  room.camera_from_world = pm.camera_from_world;
  room.camera_centre = pm.camera_centre;
  room.floor_y = floor_y;
  room.wall_distance_m = std::max(max_depth + 0.9, o.camera.distance_m + 1.5);
  room.seed = o.seed;
  const cv::Mat background = RenderRoomBackground(camera, room);
  // The floor in camera axes: normal up, offset of its points along it.
  const Vector3d floor_normal = pm.camera_from_world * Vector3d::UnitY();
  const double floor_offset = floor_y - pm.camera_centre.y();

  MakeOutputFolder(out_dir);

  {
    VideoWriter writer(out_dir / "video.mp4", camera.width, camera.height, motion.fps);
    cv::Mat frame_background;
    for (size_t i = 0; i < pm.camera_truth.size(); ++i) {
      const JointPositions& joints = pm.camera_truth[i];
      if (o.contact_shadow) {
        background.copyTo(frame_background);
        renderer.DrawContactShadow(frame_background, joints, camera, floor_normal, floor_offset);
        writer.Write(renderer.Render(joints, camera, frame_background));
      } else {
        writer.Write(renderer.Render(joints, camera, background));
      }
      if (progress) progress(static_cast<int>(i) + 1, static_cast<int>(pm.camera_truth.size()));
    }
    writer.Close();
  }

  InitFile init;
  init.width = camera.width;
  init.height = camera.height;
  init.frame = pm.keypoints.frames.front().index;
  init.joints = pm.image_truth.front();
  const auto widths = renderer.SegmentWidthsPx(pm.camera_truth.front(), camera);
  for (int s = 0; s < kNumSegments; ++s) init.widths[s] = widths[s];
  WriteInitFile(out_dir / "init.json", init);

  const LiftResult truth = pm.TruthResult();
  PosesMetadata meta = PosesMetadata::GroundTruth(motion.source, camera, pm.skeleton, motion.fps);
  meta.extra["virtual_camera"] = vc.ToJson();
  meta.extra["virtual_camera"]["seed"] = o.seed;  // the render's (its background), as before
  meta.extra["synth"] = {{"lead_in_frames", o.lead_in_frames},
                         {"video", "video.mp4"},
                         {"renderer", "monocap body renderer"}};
  WritePosesJson(out_dir / "truth.json", truth, meta);
  // As a detector, and `monocap project`, report them: joints outside the
  // image left out (truth.json keeps them), so that `monocap lift` reads the
  // file as it is (it refuses points outside the image).
  const KeypointSequence seen = pm.VisibleKeypoints();
  WriteKeypointsJson(out_dir / "keypoints.json", seen);
  WriteSkeletonFile(out_dir / "skeleton.json", pm.skeleton);

  SynthResult r;
  r.frames = static_cast<int>(pm.camera_truth.size());
  r.lead_in_frames = o.lead_in_frames;
  r.fps = motion.fps;
  r.width = camera.width;
  r.height = camera.height;
  r.source = motion.source;
  r.out_dir = out_dir;
  r.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace monocap
