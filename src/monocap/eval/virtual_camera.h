// Synthetic 2D input with exact 3D truth: 3D motion seen through a virtual
// perspective camera (`monocap project`, the evaluation, the tests).
//
// Conventions:
// - World: the motion's own axes, Y up, metres (BVH through its mapping).
// - The subject's facing direction is taken from the first frame: left =
//   left_hip - right_hip (horizontal part), forward = left x up.
// - The camera is `distance_m` from the first frame's pelvis and aimed at it;
//   azimuth 0 is in front of the subject, positive toward the subject's left;
//   elevation positive above. Camera axes as camera.h (X right, Y down, Z
//   forward), principal point at the image centre, focal length in pixels.
// - Noise: independent Gaussian, `noise_px` standard deviation, per
//   coordinate, added to the projected pixels (the truth keeps the exact
//   projection).
#pragma once

#include <array>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "monocap/camera/camera.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/lifting/lifter.h"
#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct GroundTruthMotion {
  std::vector<JointPositions> world;  // metres, Y up
  double fps = 30.0;
  std::string source;
};

struct VirtualCameraOptions {
  int width = 640;
  int height = 480;
  double focal_px = 850.0;
  double distance_m = 3.5;
  double azimuth_deg = 0.0;
  double elevation_deg = 10.0;
  // Aim at the midpoint of the first frame's hip joints instead of its
  // pelvis (monocap synth: its rest pose keeps a mocap skeleton's hip
  // joints below the root, and is framed as a body with level hips is).
  bool aim_at_hip_centre = false;
  double noise_px = 0.0;
  unsigned seed = 1;
  // Frames with a joint nearer than this to the camera (or behind it): an
  // error naming the frame, or, with drop_near_frames, left out and counted.
  double min_depth_m = 0.5;
  bool drop_near_frames = false;
  // Bounds Check() holds the options to ("" or what is wrong).
  static constexpr int kMinSidePx = 32;
  static constexpr double kMaxFocalPx = 1e6, kMaxDistanceM = 1e4, kMinPersonPx = 16,
                          kMaxNoisePx = 100;
  std::string Check() const;
  // The camera as truth files record it (metadata.virtual_camera).
  nlohmann::json ToJson() const;
};

struct ProjectedMotion {
  KeypointSequence keypoints;                 // noisy pixels
  std::vector<JointPositions> camera_truth;   // metres, camera axes
  std::vector<std::array<Eigen::Vector2d, kNumJoints>> image_truth;  // noise-free pixels
  std::vector<std::array<int, kNumSegments>> true_signs;  // the root (-1/+1) that gives the true dz
  std::vector<double> true_root_scales;       // s of the pelvis, metres per pixel
  Camera camera;
  Skeleton skeleton;                          // mean segment lengths, metres
  Eigen::Matrix3d camera_from_world = Eigen::Matrix3d::Identity();
  Eigen::Vector3d camera_centre = Eigen::Vector3d::Zero();  // in world
  int dropped_frames = 0;  // with drop_near_frames
  // The truth as lifted frames (image = noise-free pixels, exact dz, signs,
  // angles by IK), for writing truth.json in the poses.json format.
  std::vector<LiftedFrame> TruthFrames() const;
  // The same with its summary (frames, the first frame's root scale; no
  // joint clamped or missing), as truth.json's metadata.summary says.
  LiftResult TruthResult() const;
  // The keypoints as a camera (and a detector) reports them: joints outside
  // the image left out (the truth keeps them), as `monocap lift` refuses
  // points outside the image. `left_out`, when given, counts them.
  KeypointSequence VisibleKeypoints(int* left_out = nullptr) const;
};

// Mean length of every segment over the frames (mocap segments stretch a
// little from frame to frame).
// Mean length of each segment over the frames; an InputError naming
// `source` when a segment has no positive length.
Skeleton MeanSegmentLengths(const std::vector<JointPositions>& frames,
                            const std::string& source = "motion");

ProjectedMotion ProjectMotion(const GroundTruthMotion& motion, const VirtualCameraOptions& options);

// One point's 2D marking noise (x, y) from `noise`. The draws are made in a
// fixed order, y then x: a constructor's argument order is unspecified, and
// GCC and clang evaluated a former Vector2d(noise(rng), noise(rng))
// differently, so the two builds lifted different noise (this order keeps
// the GCC builds' tables).
Eigen::Vector2d DrawPixelNoise(std::normal_distribution<double>& noise, std::mt19937& rng);

// Keep every `stride`-th frame (e.g. 120 fps mocap to 30 fps).
// The stride that takes a motion at `from_fps` to about `to_fps` (>= 1;
// a ratio beyond 1e9 -- to_fps near 0 -- is 1e9: every frame but the first
// dropped, never an int overflow).
int SubsampleStride(double from_fps, double to_fps);
GroundTruthMotion Subsample(const GroundTruthMotion& motion, int stride);

}  // namespace monocap
