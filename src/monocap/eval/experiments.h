// The paper's experiments (§6.1, §6.2) as reproducible runs over motion
// capture, returned as tables (markdown) and JSON.
//
// Conventions: errors in millimetres; MPJPE after root alignment and
// PA-MPJPE as in metrics.h. Each configuration names its sign policy, root
// depth and projection model; rows that take anything from the ground truth
// say so ("reference", an upper bound, never a policy).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/eval/virtual_camera.h"

namespace monocap {

// A BVH file under ../shared/data/mocap (or any BVH with a known mapping), or
// a CMU Acclaim .amc motion, as our 16 joints in metres, Y up. An .amc's
// skeleton is the .asf in its folder named by the AMC's prefix before '_'
// (11_01.amc -> 11.asf), else the only .asf there; its rate is CMU's 120 fps.
GroundTruthMotion LoadMocapMotion(const std::filesystem::path& bvh_path);
// Every .bvh file below a folder, plus every .amc file without a .bvh of
// the same stem in its folder (the same take is not counted twice), sorted.
std::vector<std::filesystem::path> FindBvhFiles(const std::filesystem::path& folder);

struct LiftingConfig {
  std::string name;        // row label
  // Frame-by-frame lifter: "truth", "nearer", "paper", "continuity";
  // sequence lifter (sequence_lifter.h): "dp", "online".
  std::string signs;
  // "truth" (per frame), "truth-first" (frame 0's held), "first-frame-all";
  // sequence lifter: "estimated" (per frame), "estimated-first".
  std::string root;
  std::string model;       // "perspective" / "orthographic"
  bool reference = false;  // takes signs and root from the truth
  std::string lengths = "true";  // "true" or "estimated" (from the video)
  // "" when the names above make a row RunLiftingExperiment can lift, else
  // what is wrong (an unknown name, or a frame-by-frame policy with the
  // sequence lifter's root).
  std::string Check() const;
};
// The rows for the depth-sign issue: the sequence policies.
std::vector<LiftingConfig> SequenceLiftingConfigs();
std::vector<LiftingConfig> DefaultLiftingConfigs();

struct LiftingExperimentOptions {
  std::vector<double> azimuths_deg = {0.0, 45.0};
  std::vector<double> noise_px = {0.0, 1.0, 2.0};
  VirtualCameraOptions camera;  // 640x480, f = 850 px, 3.5 m, elevation 10 deg
  double target_fps = 30.0;     // mocap is subsampled to this rate
  std::vector<LiftingConfig> configs = DefaultLiftingConfigs();
  // The 2D noise of motion i is drawn with seed `seed + i` (the committed
  // tables: 1000). Other seeds give other draws of the same noise level.
  unsigned seed = 1000;
  // "" or what is wrong: noise levels of 0 to 100 px and azimuths, each
  // finite and given once, the camera, a frame rate, the configurations.
  // RunLiftingExperiment throws InputError with it.
  std::string Check() const;
};

struct LiftingExperimentRow {
  LiftingConfig config;
  double azimuth_deg = 0, noise_px = 0;
  double mpjpe_median_mm = 0, mpjpe_mean_mm = 0;        // over all frames of all motions
  double pa_mpjpe_median_mm = 0, pa_mpjpe_mean_mm = 0;
  double motion_median_mpjpe_mm = 0;  // median over motions of their mean MPJPE
  double clamped_fraction = 0;        // of segment estimates
  double root_depth_error_median_mm = 0;  // |estimated - true pelvis depth|, median over frames
  int motions = 0, frames = 0;
  int dropped_frames = 0;  // nearer the camera than its minimum depth
};

struct LiftingExperimentResult {
  std::vector<std::string> motions;
  unsigned seed = 1000;  // LiftingExperimentOptions::seed
  std::vector<LiftingExperimentRow> rows;
  std::string ToMarkdown() const;
  nlohmann::json ToJson() const;
};

LiftingExperimentResult RunLiftingExperiment(const std::vector<std::filesystem::path>& bvh_files,
                                             const LiftingExperimentOptions& options = {});

// §6.1: the effect of marking error on k. A calibration gesture (right
// clavicle and forearm parallel to the image, upper arm toward the camera)
// is projected and marked with noise; k from one frame and from the robust
// estimator over a sequence, and the MPJPE of lifting a test motion with
// that k (true signs and root, so only k differs).
struct CalibrationExperimentOptions {
  std::vector<double> noise_px = {0.0, 1.0, 2.0, 4.0};
  int trials = 200;             // single-frame trials per noise level
  int sequence_frames = 100;    // frames in the robust estimator's sequence
  double focal_px = 850.0;
  double distance_m = 3.5;
  unsigned seed = 1;
  // "" or what is wrong; RunCalibrationExperiment throws InputError with it.
  std::string Check() const;
};
struct CalibrationExperimentRow {
  double noise_px = 0;
  double single_k_median_rel_error = 0;  // |k - k_true| / k_true, median over trials
  double single_k_p90_rel_error = 0;
  double single_fail_fraction = 0;       // frames that could not calibrate
  double single_mpjpe_mm = 0;            // median over trials
  double robust_k_rel_error = 0;         // median over trials of sequences
  double robust_k_sigma_rel = 0;         // reported uncertainty / k
  double robust_mpjpe_mm = 0;
};
struct CalibrationExperimentResult {
  std::vector<CalibrationExperimentRow> rows;
  double true_k = 0;
  std::string test_motion;
  std::string ToMarkdown() const;
  nlohmann::json ToJson() const;
};
CalibrationExperimentResult RunCalibrationExperiment(const GroundTruthMotion& test_motion,
                                                     const CalibrationExperimentOptions& options = {});

}  // namespace monocap
