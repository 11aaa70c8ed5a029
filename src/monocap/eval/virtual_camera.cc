#include "monocap/eval/virtual_camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "monocap/lifting/depth.h"
#include "monocap/util/error.h"

namespace monocap {

std::string VirtualCameraOptions::Check() const {
  // A detector or a tracker needs a few dozen pixels; the focal length and
  // distance bounds are those of any real camera and room (1e308
  // overflowed, 1e9 m put the whole body on one pixel), and a person about
  // 1.7 m tall must cover some pixels.
  if (width < kMinSidePx || height < kMinSidePx)
    return StrCat("image size ", width, "x", height, "; expected at least ", kMinSidePx, "x",
                  kMinSidePx, " pixels");
  if (!(std::isfinite(focal_px) && focal_px >= 1 && focal_px <= kMaxFocalPx))
    return StrCat("focal length ", focal_px, " px; expected 1 to ", kMaxFocalPx, " pixels");
  if (!(std::isfinite(distance_m) && distance_m > 0 && distance_m <= kMaxDistanceM))
    return StrCat("distance ", distance_m, " m; expected more than 0 and at most ", kMaxDistanceM,
                  " metres");
  if (focal_px * 1.7 / distance_m < kMinPersonPx)
    return StrCat("a person 1.7 m tall would be ", focal_px * 1.7 / distance_m,
                  " px tall at ", distance_m, " m with a focal length of ", focal_px,
                  " px; expected at least ", kMinPersonPx, " px");
  if (!(std::abs(azimuth_deg) <= 360)) return "azimuth must be within [-360, 360] degrees";
  if (!std::isfinite(azimuth_deg) || !std::isfinite(elevation_deg) ||
      std::abs(elevation_deg) >= 90)
    return "azimuth must be finite and elevation within (-90, 90) degrees";
  // Detectors err by a few pixels; 1e6 px of noise put every joint outside
  // the image and wrote empty frames as a success.
  if (!(noise_px >= 0 && noise_px <= kMaxNoisePx))
    return StrCat("noise ", noise_px, " px; expected 0 to ", kMaxNoisePx, " pixels");
  if (!(min_depth_m > 0 && std::isfinite(min_depth_m)))
    return "minimum depth must be positive and finite";
  return {};
}

nlohmann::json VirtualCameraOptions::ToJson() const {
  return {{"focal_px", focal_px},           {"distance_m", distance_m},
          {"azimuth_deg", azimuth_deg},     {"elevation_deg", elevation_deg},
          {"noise_px", noise_px},           {"seed", seed}};
}

Skeleton MeanSegmentLengths(const std::vector<JointPositions>& frames, const std::string& source) {
  if (frames.empty()) ThrowInputError(source, ": cannot measure segment lengths of an empty motion");
  std::array<double, kNumSegments> lengths{};
  for (const auto& f : frames)
    for (int s = 0; s < kNumSegments; ++s)
      lengths[s] += (f[ChildJoint(s)] - f[ParentJointOfSegment(s)]).norm() / frames.size();
  Skeleton sk(lengths, true);
  if (const std::string e = sk.Validate(); !e.empty())
    ThrowInputError(source, ": ", e, " (the mean over its ", frames.size(),
                    " frames: joints that coincide, e.g. BVH offsets of 0 0 0)");
  return sk;
}

int SubsampleStride(double from_fps, double to_fps) {
  const double ratio = from_fps / to_fps;
  if (!(ratio >= 1)) return 1;
  return static_cast<int>(std::lround(std::min(ratio, 1e9)));
}

GroundTruthMotion Subsample(const GroundTruthMotion& m, int stride) {
  MONOCAP_CHECK(stride >= 1);
  GroundTruthMotion out;
  out.fps = m.fps / stride;
  out.source = m.source;
  for (size_t i = 0; i < m.world.size(); i += stride) out.world.push_back(m.world[i]);
  return out;
}

std::vector<LiftedFrame> ProjectedMotion::TruthFrames() const {
  std::vector<LiftedFrame> out;
  for (size_t i = 0; i < camera_truth.size(); ++i) {
    LiftedFrame f;
    f.index = keypoints.frames[i].index;
    f.root_scale = true_root_scales[i];
    for (int j = 0; j < kNumJoints; ++j) {
      JointEstimate& e = f.joints[j];
      e.valid = true;
      e.image = image_truth[i][j];
      e.camera = camera_truth[i][j];
      e.scale = camera.ScaleAtDepth(e.camera.z());
      const int p = ParentJoint(j);
      e.dz = p < 0 ? 0.0 : e.camera.z() - camera_truth[i][p].z();
      e.sign = p < 0 ? 0 : true_signs[i][SegmentEndingAt(j)];
      e.rule = p < 0 ? "root" : "truth";
    }
    f.angles = InverseKinematics(f.Positions());
    out.push_back(f);
  }
  return out;
}

KeypointSequence ProjectedMotion::VisibleKeypoints(int* left_out) const {
  KeypointSequence seen = keypoints;
  int outside = 0;
  for (KeypointFrame& frame : seen.frames)
    for (auto& j : frame.joints)
      if (j && !(j->px.x() >= 0 && j->px.y() >= 0 && j->px.x() <= seen.width &&
                 j->px.y() <= seen.height)) {
        j.reset();
        ++outside;
      }
  if (left_out) *left_out = outside;
  return seen;
}

LiftResult ProjectedMotion::TruthResult() const {
  LiftResult result;
  result.frames = TruthFrames();
  result.summary.frames = static_cast<int>(result.frames.size());
  if (!result.frames.empty()) result.summary.root_scale_first = result.frames.front().root_scale;
  return result;
}

Eigen::Vector2d DrawPixelNoise(std::normal_distribution<double>& noise, std::mt19937& rng) {
  const double dy = noise(rng);
  const double dx = noise(rng);
  return {dx, dy};
}

ProjectedMotion ProjectMotion(const GroundTruthMotion& motion, const VirtualCameraOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("virtual camera: ", e);
  if (motion.world.empty()) ThrowInputError(motion.source, ": motion has no frames");
  ProjectedMotion out;
  out.camera = Camera::FromFocalPx(o.width, o.height, o.focal_px);
  out.skeleton = MeanSegmentLengths(motion.world, motion.source);

  const JointPositions& first = motion.world.front();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Vector3d left = first[kLeftHip] - first[kRightHip];
  left -= left.dot(up) * up;
  if (left.norm() < 1e-9) ThrowInputError(motion.source, ": frame 0 hips coincide; cannot tell facing");
  left.normalize();
  const Eigen::Vector3d forward = left.cross(up);
  const double az = o.azimuth_deg * std::numbers::pi / 180, el = o.elevation_deg * std::numbers::pi / 180;
  const Eigen::Vector3d dir =
      std::cos(el) * (std::cos(az) * forward + std::sin(az) * left) + std::sin(el) * up;
  const Eigen::Vector3d target =
      o.aim_at_hip_centre ? Eigen::Vector3d(0.5 * (first[kLeftHip] + first[kRightHip])) : first[kPelvis];
  out.camera_centre = target + o.distance_m * dir;
  const Eigen::Vector3d z = (target - out.camera_centre).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  out.camera_from_world.row(0) = x;
  out.camera_from_world.row(1) = y;
  out.camera_from_world.row(2) = z;

  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, o.noise_px > 0 ? o.noise_px : 1.0);
  out.keypoints.width = o.width;
  out.keypoints.height = o.height;
  out.keypoints.fps = motion.fps;
  out.keypoints.source = motion.source;
  for (size_t i = 0; i < motion.world.size(); ++i) {
    JointPositions cam;
    std::array<Eigen::Vector2d, kNumJoints> image;
    KeypointFrame kf;
    kf.index = static_cast<int>(i);
    bool too_near = false;
    for (int j = 0; j < kNumJoints; ++j) {
      cam[j] = out.camera_from_world * (motion.world[i][j] - out.camera_centre);
      if (!(cam[j].z() >= o.min_depth_m)) {
        if (!o.drop_near_frames)
          ThrowInputError(motion.source, ": frame ", i, ": joint ", JointName(j), " is ",
                          cam[j].z(), " m in front of the virtual camera (less than ",
                          o.min_depth_m, " m): the motion passes the camera; move it back");
        too_near = true;
      }
    }
    if (too_near) {
      ++out.dropped_frames;
      continue;
    }
    for (int j = 0; j < kNumJoints; ++j) {
      image[j] = out.camera.Project(cam[j]);
      Keypoint kp;
      kp.px = image[j];
      if (o.noise_px > 0) kp.px += DrawPixelNoise(noise, rng);
      kf.joints[j] = kp;
    }
    std::array<int, kNumSegments> signs{};
    for (int s = 0; s < kNumSegments; ++s)
      signs[s] = TrueRootSign(cam[ParentJointOfSegment(s)], cam[ChildJoint(s)], out.camera.k);
    out.camera_truth.push_back(cam);
    out.image_truth.push_back(image);
    out.true_signs.push_back(signs);
    out.true_root_scales.push_back(out.camera.ScaleAtDepth(cam[kPelvis].z()));
    out.keypoints.frames.push_back(std::move(kf));
  }
  if (out.keypoints.frames.empty())
    ThrowInputError(motion.source, ": every frame is nearer the virtual camera than ",
                    o.min_depth_m, " m");
  return out;
}

}  // namespace monocap
