#include "monocap/eval/experiments.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <random>
#include <sstream>

#include "monocap/camera/calibration.h"
#include "monocap/eval/metrics.h"
#include "monocap/io/asf_amc.h"
#include "monocap/io/bvh.h"
#include "monocap/lifting/lifter.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/util/error.h"
#include "monocap/util/format.h"

namespace monocap {
namespace {

// The median of the values, 0 for none (ErrorStats).
double MedianOrZero(std::vector<double> v) { return Summarise(std::move(v)).median; }

// Picks, per frame and segment, the root nearest the true dz (an oracle for
// evaluation only; its rule says "truth").
class OracleSignPolicy : public DepthSignPolicy {
 public:
  explicit OracleSignPolicy(const std::vector<JointPositions>* truth) : truth_(truth) {}
  std::string Name() const override { return "truth"; }
  SignDecision Choose(const SignQuery& q) override {
    const JointPositions& t = (*truth_)[q.frame];
    const double dz = t[ChildJoint(q.segment)].z() - t[ParentJointOfSegment(q.segment)].z();
    SignDecision d;
    d.sign = RootClosestTo(q.roots, dz);
    d.rule = "truth";
    d.margin = 2 * q.roots.HalfGap();
    return d;
  }

 private:
  const std::vector<JointPositions>* truth_;
};

std::unique_ptr<DepthSignPolicy> MakePolicy(const std::string& name, const ProjectedMotion& pm) {
  if (name == "truth") return std::make_unique<OracleSignPolicy>(&pm.camera_truth);
  if (name == "nearer")
    return std::make_unique<PaperSignPolicy>(std::array<std::optional<int>, kNumSegments>{}, -1);
  if (name == "paper") return std::make_unique<PaperSignPolicy>();
  if (name == "continuity") {
    // Frame 0's signs are what the user tells (the paper's initialisation).
    std::array<std::optional<int>, kNumSegments> first{};
    for (int s = 0; s < kNumSegments; ++s) first[s] = pm.true_signs[0][s];
    return std::make_unique<ContinuitySignPolicy>(PaperSignPolicy(first));
  }
  MONOCAP_CHECK(false, "unknown sign policy ", name);
  return nullptr;
}

}  // namespace

GroundTruthMotion LoadMocapMotion(const std::filesystem::path& path) {
  GroundTruthMotion m;
  m.source = path.string();
  if (path.extension() == ".amc") {
    // The skeleton: <prefix before '_'>.asf beside it, else the only .asf there.
    const auto folder = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
    const std::string stem = path.stem().string();
    std::filesystem::path asf_path = folder / (stem.substr(0, stem.find('_')) + ".asf");
    if (!std::filesystem::is_regular_file(asf_path)) {
      std::vector<std::filesystem::path> found;
      if (std::filesystem::is_directory(folder))
        for (const auto& e : std::filesystem::directory_iterator(folder))
          if (e.is_regular_file() && e.path().extension() == ".asf") found.push_back(e.path());
      if (found.size() != 1)
        ThrowInputError(path.string(), ": no skeleton ", asf_path.filename().string(),
                        found.empty() ? " and no other .asf" : " and several other .asf files",
                        " in its folder");
      asf_path = found.front();
    }
    const AsfSkeleton asf = ReadAsf(asf_path);
    const AmcMotion amc = ReadAmc(path, asf);
    m.fps = 120.0;  // CMU's AMC rate
    for (const AmcFrame& f : amc.frames) m.world.push_back(AsfMappedJointPositions(asf, f));
    return m;
  }
  const BvhMotion bvh = ReadBvh(path);
  const BvhSkeletonMapping mapping = DetectBvhMapping(bvh);
  m.fps = 1.0 / bvh.frame_time;
  for (int f = 0; f < static_cast<int>(bvh.frames.size()); ++f)
    m.world.push_back(MappedJointPositions(bvh, mapping, f));
  return m;
}

std::vector<std::filesystem::path> FindBvhFiles(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  if (!std::filesystem::exists(folder, ec))
    ThrowInputError(folder.string(), ": no such folder; expected a folder of BVH (or ASF/AMC) "
                    "motions");
  if (!std::filesystem::is_directory(folder))
    ThrowInputError(folder.string(), ": not a folder; expected a folder of BVH (or ASF/AMC) "
                    "motions");
  for (const auto& e : std::filesystem::recursive_directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    const auto& p = e.path();
    if (p.extension() == ".bvh") out.push_back(p);
    // An AMC take only when no BVH of the same take is beside it.
    if (p.extension() == ".amc" &&
        !std::filesystem::exists(std::filesystem::path(p).replace_extension(".bvh")))
      out.push_back(p);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<LiftingConfig> DefaultLiftingConfigs() {
  return {
      {"reference: true signs, true root (upper bound)", "truth", "truth", "perspective", true},
      {"reference: true signs, true root, orthographic", "truth", "truth", "orthographic", true},
      {"true signs, root constant from frame 0 (paper)", "truth", "truth-first", "perspective", true},
      {"continuity, true root", "continuity", "truth", "perspective", false},
      {"continuity, true root, orthographic", "continuity", "truth", "orthographic", false},
      {"always the nearer root, true root", "nearer", "truth", "perspective", false},
      {"most parallel root, true root", "paper", "truth", "perspective", false},
      {"continuity, root constant from frame 0 (paper)", "continuity", "truth-first", "perspective", false},
      {"continuity, root from frame 0 fit", "continuity", "first-frame-all", "perspective", false},
  };
}

std::vector<LiftingConfig> SequenceLiftingConfigs() {
  return {
      {"reference: true signs, true root (upper bound)", "truth", "truth", "perspective", true},
      {"continuity, root estimated per frame", "continuity", "estimated", "perspective", false},
      {"sequence DP, true root", "dp", "truth", "perspective", false},
      {"sequence DP, root estimated per frame", "dp", "estimated", "perspective", false},
      {"sequence DP, root estimated, orthographic", "dp", "estimated", "orthographic", false},
      {"sequence DP, root constant from frame 0", "dp", "estimated-first", "perspective", false},
      {"online DP (lag 16), root estimated per frame", "online", "estimated", "perspective", false},
      {"sequence DP, root estimated, lengths from the video", "dp", "estimated", "perspective",
       false, "estimated"},
  };
}

namespace {

// Lifts one projected motion with a configuration.
LiftResult LiftWithConfig(const LiftingConfig& config, const ProjectedMotion& pm) {
  const ProjectionModel model = config.model == "orthographic"
                                    ? ProjectionModel::kScaledOrthographic
                                    : ProjectionModel::kPerspective;
  const bool sequence = config.signs == "dp" || config.signs == "online" ||
                        config.root == "estimated" || config.root == "estimated-first" ||
                        config.lengths == "estimated";
  if (!sequence) {
    LiftOptions lo;
    lo.model = model;
    if (config.root == "truth") {
      lo.root_scale = RootScaleMode::kGiven;
      lo.root_scales = pm.true_root_scales;
    } else if (config.root == "truth-first") {
      lo.root_scale = RootScaleMode::kGiven;
      lo.root_scales.assign(pm.true_root_scales.size(), pm.true_root_scales.front());
    } else {
      lo.root_scale = RootScaleMode::kFirstFrameAllSegments;
    }
    Lifter lifter(pm.skeleton, pm.camera, lo, MakePolicy(config.signs, pm));
    return lifter.LiftSequence(pm.keypoints);
  }
  SequenceLiftOptions so =
      config.signs == "online" ? SequenceLiftOptions::Online() : SequenceLiftOptions{};
  so.model = model;
  if (config.root == "truth") {
    so.root = RootDepthMode::kGiven;
    so.given_root_scales = pm.true_root_scales;
  } else if (config.root == "estimated-first") {
    so.root = RootDepthMode::kConstantFirstFrame;
  } else {
    MONOCAP_CHECK(config.root == "estimated", "root ", config.root);
    so.root = RootDepthMode::kPerFrame;
  }
  if (config.signs == "dp") so.signs = SequenceSignMode::kSequence;
  else if (config.signs == "online") so.signs = SequenceSignMode::kOnline;
  else if (config.signs == "continuity") so.signs = SequenceSignMode::kContinuity;
  else MONOCAP_CHECK(false, "signs ", config.signs);
  Skeleton sk = pm.skeleton;
  if (config.lengths == "estimated") {
    sk = EstimateLengthsByLifting(pm.keypoints, pm.skeleton, pm.camera, so);  // height known
    so.UseEstimatedLengths();
  }
  return LiftSequenceRobust(pm.keypoints, sk, pm.camera, so);
}

}  // namespace

namespace {

// "" when each value is finite, within [lo, hi] and given once, else what
// is wrong (a level given twice made a table whose rows had more cells than
// its header: the columns are the levels).
std::string CheckLevels(const std::vector<double>& values, const char* what, double lo,
                        double hi, const char* unit) {
  if (values.empty()) return StrCat("no ", what, " given");
  for (size_t i = 0; i < values.size(); ++i) {
    if (!(values[i] >= lo && values[i] <= hi))
      return StrCat(what, " ", values[i], "; expected ", lo, " to ", hi, " ", unit);
    for (size_t j = 0; j < i; ++j)
      if (values[i] == values[j])
        return StrCat(what, " ", values[i], " is given twice; expected each value once");
  }
  return {};
}

}  // namespace

std::string LiftingConfig::Check() const {
  static const std::vector<std::string> kFrameSigns = {"truth", "nearer", "paper", "continuity"};
  const bool frame_signs =
      std::find(kFrameSigns.begin(), kFrameSigns.end(), signs) != kFrameSigns.end();
  const bool sequence_signs = signs == "dp" || signs == "online";
  if (!frame_signs && !sequence_signs)
    return StrCat("row '", name, "': signs '", signs,
                  "'; expected truth, nearer, paper, continuity, dp or online");
  const bool frame_root = root == "truth" || root == "truth-first" || root == "first-frame-all";
  const bool sequence_root = root == "estimated" || root == "estimated-first";
  if (!frame_root && !sequence_root)
    return StrCat("row '", name, "': root '", root,
                  "'; expected truth, truth-first, first-frame-all, estimated or estimated-first");
  if (model != "perspective" && model != "orthographic")
    return StrCat("row '", name, "': model '", model, "'; expected perspective or orthographic");
  if (lengths != "true" && lengths != "estimated")
    return StrCat("row '", name, "': lengths '", lengths, "'; expected true or estimated");
  // The sequence lifter (its signs, its root, or estimated lengths) takes
  // the sequence's sign modes (continuity among them) and its own roots,
  // or the true root per frame.
  const bool sequence = sequence_signs || sequence_root || lengths == "estimated";
  if (sequence && !(sequence_signs || signs == "continuity"))
    return StrCat("row '", name, "': signs '", signs,
                  "' with the sequence lifter; expected dp, online or continuity");
  if (sequence && !(sequence_root || root == "truth"))
    return StrCat("row '", name, "': root '", root,
                  "' with the sequence lifter; expected estimated, estimated-first or truth");
  return {};
}

std::string LiftingExperimentOptions::Check() const {
  if (std::string e = CheckLevels(noise_px, "noise level", 0, 100, "pixels"); !e.empty()) return e;
  if (std::string e = CheckLevels(azimuths_deg, "azimuth", -360, 360, "degrees"); !e.empty())
    return e;
  if (!(target_fps > 0 && target_fps <= 1e5))
    return StrCat("frame rate ", target_fps, "; expected more than 0 and at most 100000");
  if (const std::string e = camera.Check(); !e.empty()) return "camera: " + e;
  if (configs.empty()) return "no configuration (row) given";
  for (const LiftingConfig& c : configs)
    if (std::string e = c.Check(); !e.empty()) return e;
  return {};
}

std::string CalibrationExperimentOptions::Check() const {
  if (std::string e = CheckLevels(noise_px, "noise level", 0, 100, "pixels"); !e.empty()) return e;
  if (trials < 1 || trials > 100000)
    return StrCat("trials ", trials, "; expected 1 to 100000");
  if (sequence_frames < 3 || sequence_frames > 100000)
    return StrCat("sequence frames ", sequence_frames, "; expected 3 to 100000");
  VirtualCameraOptions camera;
  camera.focal_px = focal_px;
  camera.distance_m = distance_m;
  if (const std::string e = camera.Check(); !e.empty()) return "camera: " + e;
  return {};
}

LiftingExperimentResult RunLiftingExperiment(const std::vector<std::filesystem::path>& files,
                                             const LiftingExperimentOptions& o) {
  if (const std::string e = o.Check(); !e.empty())
    ThrowInputError("lifting experiment: ", e);
  LiftingExperimentResult result;
  result.seed = o.seed;
  std::vector<GroundTruthMotion> motions;
  for (const auto& f : files) {
    GroundTruthMotion m = LoadMocapMotion(f);
    const int stride = SubsampleStride(m.fps, o.target_fps);
    motions.push_back(Subsample(m, stride));
    result.motions.push_back(f.filename().string());
  }
  for (double az : o.azimuths_deg) {
    for (double noise : o.noise_px) {
      std::vector<ProjectedMotion> projected;
      for (size_t mi = 0; mi < motions.size(); ++mi) {
        VirtualCameraOptions cam = o.camera;
        cam.azimuth_deg = az;
        cam.noise_px = noise;
        cam.seed = o.seed + static_cast<unsigned>(mi);
        cam.drop_near_frames = true;
        projected.push_back(ProjectMotion(motions[mi], cam));
      }
      for (const LiftingConfig& config : o.configs) {
        LiftingExperimentRow row;
        row.config = config;
        row.azimuth_deg = az;
        row.noise_px = noise;
        std::vector<double> mp, pa, per_motion, root_dz;
        long clamped = 0, segments = 0;
        for (const ProjectedMotion& pm : projected) {
          const LiftResult lifted = LiftWithConfig(config, pm);
          std::vector<JointPositions> est;
          for (const auto& f : lifted.frames) est.push_back(f.Positions());
          const PoseErrorReport rep = Evaluate3D(est, pm.camera_truth);
          double motion_sum = 0;
          for (size_t i = 0; i < est.size(); ++i) {
            const double e = RootAlignedError(est[i], pm.camera_truth[i]) * 1000;
            mp.push_back(e);
            motion_sum += e;
            pa.push_back(ProcrustesAlignedError(est[i], pm.camera_truth[i]) * 1000);
            root_dz.push_back(std::abs(est[i][kPelvis].z() - pm.camera_truth[i][kPelvis].z()) * 1000);
          }
          per_motion.push_back(motion_sum / est.size());
          clamped += lifted.summary.clamped_joints;
          segments += static_cast<long>(lifted.frames.size()) * kNumSegments;
          row.frames += static_cast<int>(est.size());
          row.dropped_frames += pm.dropped_frames;
          (void)rep;
        }
        const ErrorStats m = Summarise(mp), p = Summarise(pa);
        row.mpjpe_median_mm = m.median;
        row.mpjpe_mean_mm = m.mean;
        row.pa_mpjpe_median_mm = p.median;
        row.pa_mpjpe_mean_mm = p.mean;
        row.motion_median_mpjpe_mm = MedianOrZero(per_motion);
        row.clamped_fraction = segments ? double(clamped) / segments : 0;
        row.root_depth_error_median_mm = Summarise(root_dz).median;
        row.motions = static_cast<int>(projected.size());
        result.rows.push_back(row);
      }
    }
  }
  return result;
}

std::string LiftingExperimentResult::ToMarkdown() const {
  std::ostringstream o;
  o << "Motions (" << motions.size() << "): ";
  for (size_t i = 0; i < motions.size(); ++i) o << (i ? ", " : "") << motions[i];
  o << "\n\nNoise seed: " << seed << " (motion i drawn with seed " << seed << " + i).\n\n";
  // One table per azimuth; columns per noise level.
  std::vector<double> azimuths, noises;
  for (const auto& r : rows) {
    if (std::find(azimuths.begin(), azimuths.end(), r.azimuth_deg) == azimuths.end())
      azimuths.push_back(r.azimuth_deg);
    if (std::find(noises.begin(), noises.end(), r.noise_px) == noises.end())
      noises.push_back(r.noise_px);
  }
  for (double az : azimuths) {
    o << "### Azimuth " << Fixed(az, 0) << "°\n\n";
    o << "Cells: median MPJPE / median PA-MPJPE over all frames of all motions, mm (in "
         "brackets: mean MPJPE over all frames; median over the motions of each motion's mean "
         "MPJPE). Clamped: share of segment estimates with no real root, at the largest "
         "noise. Root |dz|: median error of the pelvis depth over all frames, mm, at "
         "σ = 1 px (or the largest noise without it).\n\n";
    o << "| configuration | signs | root depth | model |";
    for (double n : noises) o << " σ = " << Fixed(n, 0) << " px |";
    o << " clamped | root \\|dz\\| |\n|---|---|---|---|";
    for (size_t i = 0; i < noises.size(); ++i) o << "---|";
    o << "---|---|\n";
    std::vector<std::string> names;
    for (const auto& r : rows)
      if (r.azimuth_deg == az &&
          std::find(names.begin(), names.end(), r.config.name) == names.end())
        names.push_back(r.config.name);
    for (const auto& name : names) {
      const LiftingExperimentRow* first = nullptr;
      std::ostringstream cells;
      double clamped = 0, root_dz = 0;
      const bool has_one = std::find(noises.begin(), noises.end(), 1.0) != noises.end();
      for (double n : noises)
        for (const auto& r : rows)
          if (r.azimuth_deg == az && r.noise_px == n && r.config.name == name) {
            if (!first) first = &r;
            cells << " " << Fixed(r.mpjpe_median_mm) << " / " << Fixed(r.pa_mpjpe_median_mm)
                  << " (" << Fixed(r.mpjpe_mean_mm) << "; " << Fixed(r.motion_median_mpjpe_mm)
                  << ") |";
            clamped = r.clamped_fraction;
            if (has_one ? n == 1.0 : n == noises.back()) root_dz = r.root_depth_error_median_mm;
          }
      o << "| " << name << " | " << first->config.signs << " | " << first->config.root << " | "
        << first->config.model << " |" << cells.str() << " " << Fixed(100 * clamped) << "% | "
        << Fixed(root_dz) << " |\n";
    }
    o << "\n";
  }
  return o.str();
}

nlohmann::json LiftingExperimentResult::ToJson() const {
  nlohmann::json j;
  j["motions"] = motions;
  j["seed"] = seed;
  j["rows"] = nlohmann::json::array();
  for (const auto& r : rows)
    j["rows"].push_back({{"configuration", r.config.name},
                         {"signs", r.config.signs},
                         {"root", r.config.root},
                         {"model", r.config.model},
                         {"reference", r.config.reference},
                         {"azimuth_deg", r.azimuth_deg},
                         {"noise_px", r.noise_px},
                         {"mpjpe_median_mm", r.mpjpe_median_mm},
                         {"mpjpe_mean_mm", r.mpjpe_mean_mm},
                         {"pa_mpjpe_median_mm", r.pa_mpjpe_median_mm},
                         {"pa_mpjpe_mean_mm", r.pa_mpjpe_mean_mm},
                         {"motion_median_mpjpe_mm", r.motion_median_mpjpe_mm},
                         {"clamped_fraction", r.clamped_fraction},
                         {"root_depth_error_median_mm", r.root_depth_error_median_mm},
                         {"motions", r.motions},
                         {"frames", r.frames},
                         {"dropped_frames", r.dropped_frames}});
  return j;
}

// --- §6.1 ------------------------------------------------------------------

namespace {

// The calibration gesture on a metric skeleton, in camera axes.
JointPositions GesturePose(const Skeleton& sk, double tilt, double alpha,
                           const Eigen::Vector3d& pelvis) {
  SegmentAngles a{};
  a[kRightUpperArm].gamma = -tilt;
  a[kRightUpperArm].alpha = alpha;
  a[kRightLowerArm].gamma = tilt;  // forearm back parallel to the image
  return ForwardKinematics(pelvis, a, sk);
}

// A random calibration gesture: the upper arm's tilt and turn, the pelvis
// shifted sideways and vertically at `distance_m`. The draws are made in a
// fixed order (the pelvis's y then x, the turn, the tilt: the order GCC gave
// the former nested argument lists, whose evaluation order is unspecified
// and differs under clang), so every compiler makes the same trials.
JointPositions RandomGesture(const Skeleton& sk, double distance_m, std::mt19937& rng) {
  std::uniform_real_distribution<double> tilt(0.4, 1.0), alpha(-0.6, -0.2), shift(-0.3, 0.3);
  const double sy = shift(rng);
  const double sx = shift(rng);
  const double a = alpha(rng);
  const double t = tilt(rng);
  return GesturePose(sk, t, a, Eigen::Vector3d(sx, sy, distance_m));
}

KeypointFrame Mark(const JointPositions& p, const Camera& cam, std::mt19937& rng, double sigma,
                   int index) {
  std::normal_distribution<double> n(0, sigma > 0 ? sigma : 1);
  KeypointFrame f;
  f.index = index;
  for (int j = 0; j < kNumJoints; ++j) {
    Eigen::Vector2d px = cam.Project(p[j]);
    if (sigma > 0) px += DrawPixelNoise(n, rng);
    f.joints[j] = Keypoint{px, 1};
  }
  return f;
}

}  // namespace

CalibrationExperimentResult RunCalibrationExperiment(const GroundTruthMotion& motion,
                                                     const CalibrationExperimentOptions& o) {
  if (const std::string e = o.Check(); !e.empty())
    ThrowInputError("calibration experiment: ", e);
  CalibrationExperimentResult result;
  result.test_motion = motion.source;
  const Camera true_cam = Camera::FromFocalPx(640, 480, o.focal_px);
  result.true_k = true_cam.k;
  VirtualCameraOptions vc;
  vc.focal_px = o.focal_px;
  vc.distance_m = o.distance_m;
  vc.drop_near_frames = true;
  const ProjectedMotion test = ProjectMotion(motion, vc);
  const Skeleton& sk = test.skeleton;
  Camera geometry = true_cam;  // only size and principal point are used by calibration

  auto mpjpe_with_k = [&](double k) {
    Camera cam = true_cam;
    cam.k = k;
    LiftOptions lo;
    lo.root_scale = RootScaleMode::kGiven;
    lo.root_scales = test.true_root_scales;
    Lifter lifter(sk, cam, lo, std::make_unique<OracleSignPolicy>(&test.camera_truth));
    const LiftResult r = lifter.LiftSequence(test.keypoints);
    double sum = 0;
    for (size_t i = 0; i < r.frames.size(); ++i)
      sum += RootAlignedError(r.frames[i].Positions(), test.camera_truth[i]);
    return 1000 * sum / r.frames.size();
  };

  std::mt19937 rng(o.seed);
  for (double sigma : o.noise_px) {
    CalibrationExperimentRow row;
    row.noise_px = sigma;
    std::vector<double> errs, mpjpes;
    int fails = 0;
    for (int t = 0; t < o.trials; ++t) {
      const KeypointFrame f = Mark(RandomGesture(sk, o.distance_m, rng), true_cam, rng, sigma, t);
      try {
        const KCalibration c = CalibrateK(f, geometry, sk, {}, std::max(sigma, 0.5));
        errs.push_back(std::abs(c.k - true_cam.k) / true_cam.k);
        if (t < 40) mpjpes.push_back(mpjpe_with_k(c.k));
      } catch (const InputError&) {
        ++fails;
      }
    }
    std::sort(errs.begin(), errs.end());
    row.single_fail_fraction = double(fails) / o.trials;
    if (!errs.empty()) {
      row.single_k_median_rel_error = MedianOrZero(errs);
      row.single_k_p90_rel_error = errs[std::min(errs.size() - 1, size_t(0.9 * errs.size()))];
      row.single_mpjpe_mm = MedianOrZero(mpjpes);
    }
    std::vector<double> rerrs, rsig, rmp;
    for (int t = 0; t < 20; ++t) {
      std::vector<KeypointFrame> seq;
      for (int i = 0; i < o.sequence_frames; ++i) {
        seq.push_back(Mark(RandomGesture(sk, o.distance_m, rng), true_cam, rng, sigma, i));
      }
      RobustKOptions ro;
      ro.marking_sigma_px = std::max(sigma, 0.5);
      try {
        const RobustKSummary s = EstimateKRobust(seq, geometry, sk, ro);
        rerrs.push_back(std::abs(s.k - true_cam.k) / true_cam.k);
        rsig.push_back(s.k_sigma / true_cam.k);
        if (t < 10) rmp.push_back(mpjpe_with_k(s.k));
      } catch (const InputError&) {
      }
    }
    if (!rerrs.empty()) {
      row.robust_k_rel_error = MedianOrZero(rerrs);
      row.robust_k_sigma_rel = MedianOrZero(rsig);
      row.robust_mpjpe_mm = MedianOrZero(rmp);
    }
    result.rows.push_back(row);
  }
  return result;
}

std::string CalibrationExperimentResult::ToMarkdown() const {
  std::ostringstream o;
  o << "True k = " << true_k << " (f = " << Fixed(1 / true_k, 0) << " px). MPJPE: lifting "
    << std::filesystem::path(test_motion).filename().string()
    << " with true signs and true root depth, so only k differs.\n\n";
  o << "| marking σ (px) | one frame: median error of k | 90th percentile | cannot calibrate | MPJPE (mm) | "
       "robust (100 frames): median error of k | reported σ(k) / k | MPJPE (mm) |\n";
  o << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows)
    o << "| " << Fixed(r.noise_px, 0) << " | " << Fixed(100 * r.single_k_median_rel_error) << "% | "
      << Fixed(100 * r.single_k_p90_rel_error) << "% | " << Fixed(100 * r.single_fail_fraction)
      << "% | " << Fixed(r.single_mpjpe_mm) << " | " << Fixed(100 * r.robust_k_rel_error) << "% | "
      << Fixed(100 * r.robust_k_sigma_rel) << "% | " << Fixed(r.robust_mpjpe_mm) << " |\n";
  return o.str();
}

nlohmann::json CalibrationExperimentResult::ToJson() const {
  nlohmann::json j;
  j["true_k"] = true_k;
  j["test_motion"] = test_motion;
  for (const auto& r : rows)
    j["rows"].push_back({{"noise_px", r.noise_px},
                         {"single_k_median_rel_error", r.single_k_median_rel_error},
                         {"single_k_p90_rel_error", r.single_k_p90_rel_error},
                         {"single_fail_fraction", r.single_fail_fraction},
                         {"single_mpjpe_mm", r.single_mpjpe_mm},
                         {"robust_k_rel_error", r.robust_k_rel_error},
                         {"robust_k_sigma_rel", r.robust_k_sigma_rel},
                         {"robust_mpjpe_mm", r.robust_mpjpe_mm}});
  return j;
}

}  // namespace monocap
