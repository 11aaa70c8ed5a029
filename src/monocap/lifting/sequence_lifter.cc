#include "monocap/lifting/sequence_lifter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <string_view>

#include <Eigen/Geometry>

#include <nlohmann/json.hpp>

#include "monocap/util/error.h"
#include "monocap/util/parallel.h"
#include "monocap/util/statistics.h"

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define MONOCAP_GRID_AVX2 1
#else
#define MONOCAP_GRID_AVX2 0
#endif

namespace monocap {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The look-aheads' small helpers, inlined into their lambdas (GCC's size
// heuristics left them as calls); the same operations, so the same bits.
#if defined(__GNUC__) || defined(__clang__)
#define MONOCAP_LOOKAHEAD_INLINE __attribute__((always_inline)) inline
#else
#define MONOCAP_LOOKAHEAD_INLINE inline
#endif

// Parents before children; torso and girdles before limbs so that the
// body's front is known when limbs are decided.
constexpr std::array<int, kNumSegments> kDecisionOrder = {
    kLowerTorso,    kUpperTorso,     kRightHipSegment, kLeftHipSegment, kRightClavicle,
    kLeftClavicle,  kNeck,           kRightThigh,      kRightLeg,       kLeftThigh,
    kLeftLeg,       kRightUpperArm,  kRightLowerArm,   kLeftUpperArm,   kLeftLowerArm};

// Long segments used for the root scale's bounds.
// The refinement's (all but the neck, whose length the head's marking sets).
constexpr std::array<int, 14> kRefineSegments = {
    kLowerTorso, kUpperTorso, kRightThigh, kLeftThigh, kRightLeg, kLeftLeg, kRightUpperArm,
    kLeftUpperArm, kRightLowerArm, kLeftLowerArm, kRightClavicle, kLeftClavicle,
    kRightHipSegment, kLeftHipSegment};
constexpr std::array<int, 10> kRootSegments = {kLowerTorso, kUpperTorso,   kRightThigh,
                                               kLeftThigh,  kRightLeg,     kLeftLeg,
                                               kRightUpperArm, kLeftUpperArm, kRightLowerArm,
                                               kLeftLowerArm};

// Whether a frame can bound the root's scale (FrameRootScale's first
// estimate): a long segment with both joints, apart in the image.
bool HasRootEvidence(const KeypointFrame& frame) {
  for (int seg : kRootSegments) {
    const auto& a = frame.joints[ParentJointOfSegment(seg)];
    const auto& b = frame.joints[ChildJoint(seg)];
    if (a && b && (a->px - b->px).norm() > 2.0) return true;
  }
  return false;
}

// The knee's bend may leave the body's sagittal plane by this much (the
// thigh's rotation at the hip); beyond, sideways bending is penalised with
// this weight relative to bending forward. Tuned on the synthetic
// evaluation (docs/lifting.md): a nearly strict hinge is best, since the
// mirrored leg of a body seen at an angle bends sideways, not forward.
constexpr double kKneeSideDeg = 10;
constexpr double kKneeSideWeight = 0.3;

double Cauchy(double x) { return std::log1p(x * x); }

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

// Soft penalty of an angle beyond a tolerance: 0 at 0, 1 at the tolerance,
// given by its cosine (computed once by the caller: std::cos is not free in
// the look-aheads' inner loops).
double BendPenaltyCos(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cos_tol) {
  const double na = a.norm(), nb = b.norm();
  if (!(na > 0 && nb > 0)) return 0;
  const double c = std::clamp(a.dot(b) / (na * nb), -1.0, 1.0);
  const double p = (1 - c) / (1 - cos_tol);
  return p * p;
}
double BendPenalty(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol_deg) {
  return BendPenaltyCos(a, b, std::cos(tol_deg * std::numbers::pi / 180));
}

// Knee: a hinge bending backward. The shin may not point forward of the
// thigh's line, nor bend far to the side of the body's back (the thigh's
// rotation allows about `kKneeSideDeg`). The thigh's part is computed once
// for the shins under one knee.
class KneeHinge {
 public:
  MONOCAP_LOOKAHEAD_INLINE KneeHinge(const Eigen::Vector3d& thigh, const Eigen::Vector3d& front)
      : u_(thigh.normalized()) {
    back_ = -front + front.dot(u_) * u_;
    ok_ = back_.norm() > 1e-6;
    if (ok_) back_.normalize();
  }
  MONOCAP_LOOKAHEAD_INLINE double Penalty(const Eigen::Vector3d& shin) const {
    if (!ok_) return 0;
    const Eigen::Vector3d f = shin.normalized();
    const Eigen::Vector3d perp = f - f.dot(u_) * u_;  // the bend; |perp| = sin(flexion)
    const double along = perp.dot(back_);
    double p = along < 0 ? std::pow(along / 0.15, 2) : 0.0;
    const double side = (perp - along * back_).norm();
    static const double kTanSide = std::tan(kKneeSideDeg * std::numbers::pi / 180);
    const double excess = side - kTanSide * std::max(along, 0.0);
    if (excess > 0) p += kKneeSideWeight * std::pow(excess / 0.15, 2);
    return p;
  }

 private:
  Eigen::Vector3d u_, back_;
  bool ok_ = false;
};

double KneePenalty(const Eigen::Vector3d& thigh, const Eigen::Vector3d& shin,
                   const Eigen::Vector3d& front) {
  return KneeHinge(thigh, front).Penalty(shin);
}

// Elbow: when the upper arm hangs, the forearm may not bend backward. The
// upper arm's part is computed once for the forearms under one elbow.
class ElbowHinge {
 public:
  ElbowHinge(const Eigen::Vector3d& upper, const Eigen::Vector3d& up)
      : u_(upper.normalized()), down_(std::max(0.0, -u_.dot(up))) {}
  double Penalty(const Eigen::Vector3d& fore, const Eigen::Vector3d& front) const {
    const Eigen::Vector3d f = fore.normalized();
    const Eigen::Vector3d perp = f - f.dot(u_) * u_;
    const double backward = -perp.dot(front);
    return backward > 0 ? down_ * std::pow(backward / 0.2, 2) : 0.0;
  }

 private:
  Eigen::Vector3d u_;
  double down_;
};

double ElbowPenalty(const Eigen::Vector3d& upper, const Eigen::Vector3d& fore,
                    const Eigen::Vector3d& front, const Eigen::Vector3d& up) {
  return ElbowHinge(upper, up).Penalty(fore, front);
}

// A point inside the torso's cylinder (between pelvis and neck base).
double TorsoPenalty(const Eigen::Vector3d& q, const Eigen::Vector3d& pelvis,
                    const Eigen::Vector3d& neck, double radius) {
  const Eigen::Vector3d axis = neck - pelvis;
  const double len2 = axis.squaredNorm();
  if (!(len2 > 0)) return 0;
  const double t = (q - pelvis).dot(axis) / len2;
  if (t < 0.1 || t > 0.9) return 0;
  const double d = (q - (pelvis + t * axis)).norm();
  return d < radius ? std::pow((radius - d) / radius, 2) * 4 : 0.0;
}

// Whether any segment hangs from `seg` (leaves need no frame).
bool HasChildSegment(int seg) {
  for (int s = 0; s < kNumSegments; ++s)
    if (ParentSegment(s) == seg) return true;
  return false;
}

// The torso's lean in a previous lifting, for the lean prior of the next
// (SequenceLiftOptions::torso_lean_weight): per frame the hip line (left
// minus right hip; zero where unknown) and the median lean of each torso
// segment toward the body's front (the cosine between the segment and
// hips x spine) over the frames within `half_window` of it (NaN when none
// is known). Offline and online alike: the window's future half is part of
// the online form's look-ahead (SequenceLiftOptions::LookaheadFrames).
struct TorsoLean {
  std::vector<Eigen::Vector3d> hips;
  std::vector<double> lower, upper;
};

// The running median of `v` over [t - half, t + half] for every t, NaN
// values skipped (a sorted window updated by one insertion and one removal
// per frame).
std::vector<double> WindowedMedian(const std::vector<double>& v, int half) {
  const int n = static_cast<int>(v.size());
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> w;
  auto add = [&](int i) {
    if (i >= 0 && i < n && std::isfinite(v[i]))
      w.insert(std::upper_bound(w.begin(), w.end(), v[i]), v[i]);
  };
  auto remove = [&](int i) {
    if (i >= 0 && i < n && std::isfinite(v[i]))
      w.erase(std::lower_bound(w.begin(), w.end(), v[i]));
  };
  for (int i = 0; i < half; ++i) add(i);
  for (int t = 0; t < n; ++t) {
    add(t + half);
    remove(t - half - 1);
    const size_t m = w.size();
    if (m) out[t] = m % 2 ? w[m / 2] : 0.5 * (w[m / 2 - 1] + w[m / 2]);
  }
  return out;
}

TorsoLean MeasureTorsoLean(const std::vector<LiftedFrame>& frames, int half_window) {
  const size_t n = frames.size();
  TorsoLean out;
  out.hips.assign(n, Eigen::Vector3d::Zero());
  std::vector<double> lower(n, std::numeric_limits<double>::quiet_NaN()), upper = lower;
  for (size_t t = 0; t < n; ++t) {
    const auto& j = frames[t].joints;
    if (!(j[kPelvis].valid && j[kChest].valid && j[kNeckBase].valid && j[kLeftHip].valid &&
          j[kRightHip].valid))
      continue;
    const Eigen::Vector3d hips = j[kLeftHip].camera - j[kRightHip].camera;
    const Eigen::Vector3d f = hips.cross((j[kNeckBase].camera - j[kPelvis].camera).normalized());
    if (!(f.norm() > 0)) continue;
    out.hips[t] = hips;
    const Eigen::Vector3d front = f.normalized();
    lower[t] = (j[kChest].camera - j[kPelvis].camera).normalized().dot(front);
    upper[t] = (j[kNeckBase].camera - j[kChest].camera).normalized().dot(front);
  }
  out.lower = WindowedMedian(lower, half_window);
  out.upper = WindowedMedian(upper, half_window);
  return out;
}

// camera_from_segment of every decided segment of a frame.
using SegmentFrames = std::array<Eigen::Matrix3d, kNumSegments>;

class SequenceSolver {
 public:
  SequenceSolver(const KeypointSequence& kp, const Skeleton& sk, const Camera& cam,
                 const SequenceLiftOptions& o, const std::vector<double>& root_scales,
                 bool leaf_angles, int lag)
      : kp_(kp), sk_(sk), cam_(cam), o_(o), root_(root_scales), state_(kp.frames.size()),
        world_(kp.frames.size()), leaf_angles_(leaf_angles), lag_(lag) {
    const double rate = kp.fps > 0 ? 30.0 / kp.fps : 1.0;
    acc_scale_ = o.acceleration_scale * rate * rate;
    vel_scale_ = o.velocity_scale * rate;
    torso_radius_ = 0.2 * (sk.Length(kLowerTorso) + sk.Length(kUpperTorso));
    hip_spine_weight_ = o.hip_spine_weight;
    spine_cos_ = std::cos(o.spine_tolerance_deg * std::numbers::pi / 180);
    gait_weight_ = o.gait_weight;
  }

  // The lean prior's reference (a previous lifting's); none: no prior.
  void SetTorsoLean(const TorsoLean* lean) { lean_ = lean; }

  std::vector<LiftedFrame> Solve(SequenceLiftReport* report) {
    const int n = static_cast<int>(kp_.frames.size());
    for (int t = 0; t < n; ++t)
      if (kp_.frames[t].joints[kPelvis])
        state_[t].joints[kPelvis] = PlaceRootJoint(*kp_.frames[t].joints[kPelvis], root_[t], cam_);
    frame_cache_.resize(n);
    for (int seg : kDecisionOrder) {
      DecideSegment(seg, report);
      if (seg == kUpperTorso) CacheUp();
      if (seg == kLeftHipSegment) CacheLegFront();
      if (seg == kLeftClavicle) CacheArmFront();
    }
    if (report) report->path_cost = path_cost_;
    if (o_.direction_smoothing_frames > 0) SmoothDirections();
    // The frames are built in place (no copy: peak memory); the segment
    // frames are no longer needed.
    std::vector<SegmentFrames>().swap(world_);
    for (int t = 0; t < n; ++t) {
      LiftedFrame& f = state_[t];
      f.index = kp_.frames[t].index;
      f.root_scale = root_[t];
      // Without direction smoothing the angles were found as the segments
      // were decided (DecideSegment; zero for missing segments).
      if (o_.direction_smoothing_frames > 0) {
        JointPositions p = f.Positions();
        f.angles = InverseKinematics(p);
        for (int s = 0; s < kNumSegments; ++s)
          if (!f.joints[ChildJoint(s)].valid) f.angles[s] = EulerZYX{};
      }
    }
    return std::move(state_);
  }

 private:
  // A placement of a child joint: PlaceChildJoint's position, scale and dz
  // without the decision record (the look-aheads need no more).
  struct Placed {
    bool valid = false;
    Eigen::Vector3d camera = Eigen::Vector3d::Zero();
    double scale = 0.0;
    double dz = 0.0;
  };

  struct Candidate {
    bool valid = false;
    DepthRoots roots;
    Placed est[2];  // [0] nearer, [1] farther
    double unary[2] = {0, 0};
    double dz_sigma = 0;   // std. dev. of dz from the 2D noise (both roots)
  };

  // How much 2D noise moves dz: dz = mid +- h with h^2 = L^2 - (s |Δuv|)^2
  // (to first order), so sigma_dz = s^2 |Δuv| sigma_l / h; h is floored so
  // that a tangent segment does not get infinite noise.
  double DzSigma(const JointEstimate& parent, int seg, int t, const DepthRoots& r) const {
    const auto& kp = kp_.frames[t].joints[ChildJoint(seg)];
    const double L = sk_.Length(seg);
    const double s = parent.scale;
    const double img = (kp->px - parent.image).norm();
    const double h = std::max(r.HalfGap(), 0.1 * L);
    return s * s * img * std::sqrt(2.0) * o_.noise_px / h;
  }

  // The two placements of a segment's child given a parent estimate (a
  // JointEstimate or a Placed): as ChildDepthRoots and PlaceChildJoint.
  template <typename P>
  bool Place(const P& parent, int seg, int t, Placed out[2], DepthRoots* roots_out = nullptr) const {
    const auto& kp = kp_.frames[t].joints[ChildJoint(seg)];
    if (!parent.valid || !kp) return false;
    const double L = sk_.Length(seg);
    const DepthRoots r = lifting_internal::ChildDepthRoots(parent.camera, parent.scale, kp->px, L,
                                                           cam_, o_.model, root_[t]);
    for (int i = 0; i < 2; ++i) {
      const lifting_internal::ChildPlacement c = lifting_internal::PlaceChild(
          parent.camera, parent.scale, kp->px, r, i == 0 ? -1 : 1, L, cam_, o_.model, root_[t]);
      out[i].valid = true;
      out[i].camera = c.camera;
      out[i].scale = c.scale;
      out[i].dz = c.dz;
    }
    if (roots_out) *roots_out = r;
    return true;
  }

  // Best (lowest) penalty over the two placements of `seg` under `parent`,
  // with `score` evaluating a placement; 0 when the joint is missing.
  template <typename P, typename F>
  double BestOf(const P& parent, int seg, int t, F score) const {
    Placed c[2];
    if (!Place(parent, seg, t, c)) return 0;
    return std::min(score(c[0]), score(c[1]));
  }

  const JointEstimate& J(int t, int joint) const { return state_[t].joints[joint]; }

  // The spine's direction and the body's front from the hips and from the
  // shoulders, per frame, kept once their joints are decided (Solve).
  const Eigen::Vector3d& Up(int t) const { return frame_cache_[t].up; }
  void CacheUp() {
    for (size_t t = 0; t < frame_cache_.size(); ++t)
      frame_cache_[t].up = (J(t, kNeckBase).camera - J(t, kPelvis).camera).normalized();
  }
  void CacheLegFront() {
    for (size_t t = 0; t < frame_cache_.size(); ++t)
      frame_cache_[t].leg_front = Front(J(t, kLeftHip).camera - J(t, kRightHip).camera, Up(t));
  }
  void CacheArmFront() {
    for (size_t t = 0; t < frame_cache_.size(); ++t)
      frame_cache_[t].arm_front =
          Front(J(t, kLeftShoulder).camera - J(t, kRightShoulder).camera, Up(t));
  }

  // Front of the body from a left-to-right vector and the spine.
  static Eigen::Vector3d Front(const Eigen::Vector3d& right_to_left, const Eigen::Vector3d& up) {
    const Eigen::Vector3d f = right_to_left.cross(up);
    return f.norm() > 0 ? Eigen::Vector3d(f.normalized()) : Eigen::Vector3d::Zero();
  }

  // Knee penalty of a leg hanging from `hip`, best over its thigh and shin roots.
  template <typename P>
  double LegLookahead(const P& hip, int thigh, const Eigen::Vector3d& front, int t) const {
    return BestOf(hip, thigh, t, [&](const Placed& knee) {
      const KneeHinge hinge(knee.camera - hip.camera, front);
      return BestOf(knee, thigh + 1, t, [&](const Placed& ankle) {
        return hinge.Penalty(ankle.camera - knee.camera);
      });
    });
  }

  double ArmLookahead(const Placed& shoulder, int upper, const Eigen::Vector3d& front,
                      const Eigen::Vector3d& up, int t) const {
    return BestOf(shoulder, upper, t, [&](const Placed& elbow) {
      const ElbowHinge hinge(elbow.camera - shoulder.camera, up);
      return BestOf(elbow, upper + 1, t, [&](const Placed& wrist) {
        return hinge.Penalty(wrist.camera - elbow.camera, front) +
               TorsoPenalty(wrist.camera, J(t, kPelvis).camera, J(t, kNeckBase).camera,
                            torso_radius_);
      });
    });
  }

  // Penalty for the pelvis moving backward relative to `front` (horizontal
  // speed above 0.3 body lengths per second), from the root's trajectory.
  double GaitPenalty(const Eigen::Vector3d& front, int t) const {
    const int n = static_cast<int>(state_.size());
    const int a = std::max(0, t - 3), b = std::min(n - 1, t + 3);
    if (b <= a || !J(a, kPelvis).valid || !J(b, kPelvis).valid) return 0;
    const double dt = (b - a) / (kp_.fps > 0 ? kp_.fps : 30.0);
    Eigen::Vector3d v = (J(b, kPelvis).camera - J(a, kPelvis).camera) / dt;
    const Eigen::Vector3d& up = Up(t);
    v -= v.dot(up) * up;
    const double body = sk_.Length(kLowerTorso) + sk_.Length(kUpperTorso);
    const double speed = v.norm() / body;  // body lengths per second
    if (speed < 0.6) return 0;
    const double backward = -v.normalized().dot(front);
    return backward > 0 ? std::min(speed, 3.0) * backward : 0.0;
  }

  // Lean prior of a torso segment from `from` to `to`, the spine along
  // `up`: the squared difference between its lean toward the body's front
  // (the previous lifting's hips) and that lifting's median lean.
  double LeanPenalty(int t, bool lower, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                     const Eigen::Vector3d& up) const {
    if (!lean_) return 0;  // set only when UsesTorsoLeanPrior()
    const double median = lower ? lean_->lower[t] : lean_->upper[t];
    const Eigen::Vector3d f = lean_->hips[t].cross(up);
    const Eigen::Vector3d d = to - from;
    if (!std::isfinite(median) || !(f.norm() > 0) || !(d.norm() > 0)) return 0;
    const double lean = d.normalized().dot(f.normalized());
    return o_.torso_lean_weight * (lean - median) * (lean - median);
  }

  double Collinear(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    // a and b are the two halves of one girdle from its joint: a = -b ideally.
    const double na = a.norm(), nb = b.norm();
    if (!(na > 0 && nb > 0)) return 0;
    return (a / na + b / nb).squaredNorm() / (0.3 * 0.3);
  }

  // Unary cost of a placement (anatomy and prior), all weights applied.
  double Unary(int seg, int t, const Placed& c) const {
    const Eigen::Vector3d P = J(t, kPelvis).camera;
    const double L = sk_.Length(seg);
    double anatomy = 0, prior = 0;
    switch (seg) {
      case kLowerTorso:
        prior = std::pow((c.camera.z() - P.z()) / L, 2);
        anatomy = BestOf(c, kUpperTorso, t, [&](const Placed& n) {
          return BendPenaltyCos(c.camera - P, n.camera - c.camera, spine_cos_) +
                 LeanPenalty(t, true, P, c.camera, (n.camera - P).normalized());
        });
        break;
      case kUpperTorso: {
        const JointEstimate& chest = J(t, kChest);
        prior = std::pow((c.camera.z() - chest.camera.z()) / L, 2);
        anatomy = BendPenaltyCos(chest.camera - P, c.camera - chest.camera, spine_cos_) +
                  LeanPenalty(t, false, chest.camera, c.camera, (c.camera - P).normalized());
        break;
      }
      case kNeck: {
        const JointEstimate& n = J(t, kNeckBase);
        anatomy = BendPenalty(n.camera - J(t, kChest).camera, c.camera - n.camera, 35);
        prior = std::pow((c.camera.z() - n.camera.z()) / L, 2);
        break;
      }
      case kRightHipSegment:
      case kLeftHipSegment: {
        const bool right = seg == kRightHipSegment;
        const Eigen::Vector3d half = c.camera - P;
        const Eigen::Vector3d& up = Up(t);
        // Girdle: the other hip opposite (decided, or its best root).
        if (right) {
          anatomy += BestOf(J(t, kPelvis), kLeftHipSegment, t, [&](const Placed& l) {
            return Collinear(half, l.camera - P);
          });
        } else if (J(t, kRightHip).valid) {
          anatomy += Collinear(half, J(t, kRightHip).camera - P);
        }
        // The hip line is across the spine.
        const double cs = half.normalized().dot(up);
        anatomy += hip_spine_weight_ * cs * cs / (0.3 * 0.3);
        const Eigen::Vector3d right_to_left =
            right ? Eigen::Vector3d(-half)
                  : (J(t, kRightHip).valid ? Eigen::Vector3d(c.camera - J(t, kRightHip).camera)
                                           : Eigen::Vector3d(half));
        const Eigen::Vector3d front = Front(right_to_left, up);
        anatomy += LegLookahead(c, right ? kRightThigh : kLeftThigh, front, t);
        // People walk forward: the pelvis moves along the body's front.
        anatomy += gait_weight_ * GaitPenalty(front, t);
        if (right) {
          // The other leg's knee under the mirrored hip.
          // (Its position and scale are all a placement under it uses.)
          Placed mirror = c;
          mirror.camera = P - half;
          mirror.scale = cam_.ScaleAtDepth(mirror.camera.z());
          anatomy += LegLookahead(mirror, kLeftThigh, front, t);
        }
        prior = std::pow((c.camera.z() - P.z()) / L, 2);
        break;
      }
      case kRightClavicle:
      case kLeftClavicle: {
        const bool right = seg == kRightClavicle;
        const JointEstimate& n = J(t, kNeckBase);
        const Eigen::Vector3d half = c.camera - n.camera;
        const Eigen::Vector3d& up = Up(t);
        if (right) {
          anatomy += BestOf(n, kLeftClavicle, t, [&](const Placed& l) {
            return Collinear(half, l.camera - n.camera);
          });
        } else if (J(t, kRightShoulder).valid) {
          anatomy += Collinear(half, J(t, kRightShoulder).camera - n.camera);
        }
        const Eigen::Vector3d shoulders = right ? Eigen::Vector3d(-half)
                                                : Eigen::Vector3d(c.camera - J(t, kRightShoulder).camera);
        // Shoulders not twisted far from the hips (about the spine).
        if (J(t, kRightHip).valid && J(t, kLeftHip).valid) {
          Eigen::Vector3d hips = J(t, kLeftHip).camera - J(t, kRightHip).camera;
          Eigen::Vector3d s = shoulders;
          hips -= hips.dot(up) * up;
          s -= s.dot(up) * up;
          anatomy += BendPenalty(s, hips, 45);
        }
        const Eigen::Vector3d front = Front(shoulders, up);
        anatomy += ArmLookahead(c, right ? kRightUpperArm : kLeftUpperArm, front, up, t);
        prior = std::pow((c.camera.z() - n.camera.z()) / L, 2);
        break;
      }
      case kRightThigh:
      case kLeftThigh:
      case kRightLeg:
      case kLeftLeg: {
        const bool thigh = seg == kRightThigh || seg == kLeftThigh;
        const Eigen::Vector3d& front = frame_cache_[t].leg_front;
        const int hip_joint = (seg == kRightThigh || seg == kRightLeg) ? kRightHip : kLeftHip;
        const JointEstimate& hip = J(t, hip_joint);
        if (thigh) {
          const KneeHinge hinge(c.camera - hip.camera, front);
          anatomy += BestOf(c, seg + 1, t, [&](const Placed& ankle) {
            return hinge.Penalty(ankle.camera - c.camera);
          });
          // Hip extension: the knee not far behind the body.
          const double back = -(c.camera - hip.camera).normalized().dot(front);
          if (back > 0.5) anatomy += std::pow((back - 0.5) / 0.2, 2);
          prior = std::max(0.0, back);
        } else {
          const JointEstimate& knee = J(t, hip_joint + 1);
          anatomy += KneePenalty(knee.camera - hip.camera, c.camera - knee.camera, front);
        }
        break;
      }
      case kRightUpperArm:
      case kLeftUpperArm:
      case kRightLowerArm:
      case kLeftLowerArm: {
        const bool upper = seg == kRightUpperArm || seg == kLeftUpperArm;
        const Eigen::Vector3d& up = Up(t);
        const Eigen::Vector3d& front = frame_cache_[t].arm_front;
        const int shoulder_joint =
            (seg == kRightUpperArm || seg == kRightLowerArm) ? kRightShoulder : kLeftShoulder;
        const JointEstimate& sh = J(t, shoulder_joint);
        anatomy += TorsoPenalty(c.camera, P, J(t, kNeckBase).camera, torso_radius_);
        if (upper) {
          const ElbowHinge hinge(c.camera - sh.camera, up);
          anatomy += BestOf(c, seg + 1, t, [&](const Placed& w) {
            return hinge.Penalty(w.camera - c.camera, front) +
                   TorsoPenalty(w.camera, P, J(t, kNeckBase).camera, torso_radius_);
          });
          prior = std::max(0.0, -(c.camera - sh.camera).normalized().dot(front));
        } else {
          const JointEstimate& elbow = J(t, shoulder_joint + 1);
          anatomy += ElbowPenalty(elbow.camera - sh.camera, c.camera - elbow.camera, front, up);
          prior = std::max(0.0, -(c.camera - elbow.camera).normalized().dot(front));
        }
        break;
      }
      default:
        break;
    }
    // `prior` here: limbs prefer the front of the body (shoulders and hips
    // flex forward far more than they extend backward).
    const bool limb_prior = seg == kRightUpperArm || seg == kLeftUpperArm;
    return o_.anatomy_weight * anatomy + o_.rest_prior_weight * RestPrior(seg, t, c) +
           (limb_prior ? o_.front_weight * prior : 0.0);
  }

  // 1 - cos of the angle between the segment and its rest direction in its
  // parent segment's frame (the base frame for segments from the pelvis).
  double RestPrior(int seg, int t, const Placed& c) const {
    const int parent_seg = ParentSegment(seg);
    const Eigen::Matrix3d& frame = parent_seg < 0 ? CameraFromBase() : world_[t][parent_seg];
    const Eigen::Vector3d d = c.camera - J(t, ParentJointOfSegment(seg)).camera;
    const double n = d.norm();
    if (!(n > 0)) return 0;
    return 1.0 - (frame.transpose() * d / n).dot(RestDirection(seg));
  }

  // Velocity and acceleration of dz, each against its natural scale plus
  // the noise of the dz values involved. The costs of a run of frames are
  // computed once per segment (PrecomputeTemporal): tv_[t][2 s + p] is the
  // velocity cost of states (s, p) at frames (t, t - 1), ta_[t][4 s + 2 p + q]
  // the velocity plus acceleration cost of states (s, p, q) at frames
  // (t, t - 1, t - 2). The denominators depend on the frames only.
  void PrecomputeTemporal(const std::vector<Candidate>& cand, double L, int start, int end) {
    const double vel2 = std::pow(vel_scale_ * L, 2);
    const double acc2 = std::pow(acc_scale_ * L, 2);
    const double vw = o_.velocity_weight, aw = o_.acceleration_weight;
    // A frame whose two roots have the same dz (clamped) gives the same
    // costs for both its states: computed once (the same operands, so the
    // same value; a zero's sign is lost in the square).
    auto one = [&](int t) { return cand[t].est[0].dz == cand[t].est[1].dz; };
    ParallelFor(start + 1, end, o_.num_threads, [&](int b, int e) {
      for (int t = b; t < e; ++t) {
        const double n2 = cand[t].dz_sigma, n1 = cand[t - 1].dz_sigma;
        const double vden = std::sqrt(vel2 + n2 * n2 + n1 * n1);
        const int ns = one(t) ? 1 : 2, np = one(t - 1) ? 1 : 2;
        for (int s = 0; s < ns; ++s)
          for (int p = 0; p < np; ++p)
            tv_[t][2 * s + p] = vw * Cauchy((cand[t].est[s].dz - cand[t - 1].est[p].dz) / vden);
        if (np == 1) tv_[t][1] = tv_[t][0], tv_[t][3] = tv_[t][2];
        if (ns == 1) tv_[t][2] = tv_[t][0], tv_[t][3] = tv_[t][1];
        if (t < start + 2) continue;
        const double n0 = cand[t - 2].dz_sigma;
        const double aden = std::sqrt(acc2 + n2 * n2 + 4 * n1 * n1 + n0 * n0);
        const int nq = one(t - 2) ? 1 : 2;
        auto& ta = ta_[t];
        for (int s = 0; s < ns; ++s)
          for (int p = 0; p < np; ++p)
            for (int q = 0; q < nq; ++q) {
              double c = tv_[t][2 * s + p];
              c += aw * Cauchy((cand[t].est[s].dz - 2 * cand[t - 1].est[p].dz +
                                cand[t - 2].est[q].dz) / aden);
              ta[4 * s + 2 * p + q] = c;
            }
        if (nq == 1)
          for (int k = 0; k < 8; k += 2) ta[k + 1] = ta[k];
        if (np == 1)
          for (int k : {0, 1, 4, 5}) ta[k + 2] = ta[k];
        if (ns == 1)
          for (int k = 0; k < 4; ++k) ta[k + 4] = ta[k];
      }
    }, 128);
  }

  void DecideSegment(int seg, SequenceLiftReport* report) {
    const int n = static_cast<int>(kp_.frames.size());
    const int parent_joint = ParentJointOfSegment(seg), child = ChildJoint(seg);
    const double L = sk_.Length(seg);
    cand_.resize(n);
    std::vector<Candidate>& cand = cand_;
    // Frames are independent here and in the record below (each reads its
    // own frame's decided joints and writes its own candidate and state).
    ParallelFor(0, n, o_.num_threads, [&](int b, int e) {
      for (int t = b; t < e; ++t) {
        Candidate& c = cand[t];
        c.valid = Place(J(t, parent_joint), seg, t, c.est, &c.roots);
        c.unary[0] = c.unary[1] = 0;
        if (!c.valid) continue;
        c.dz_sigma = DzSigma(J(t, parent_joint), seg, t, c.roots);
        if (o_.signs == SequenceSignMode::kSequence || o_.signs == SequenceSignMode::kOnline) {
          if (!c.roots.clamped) {
            c.unary[0] = Unary(seg, t, c.est[0]);
            c.unary[1] = Unary(seg, t, c.est[1]);
          }
        }
      }
    });
    std::vector<int> choice(n, 0);
    std::vector<double> margin(n, 0);
    std::vector<const char*> rule(n, "");
    switch (o_.signs) {
      case SequenceSignMode::kGiven:
        for (int t = 0; t < n; ++t) {
          choice[t] = o_.given_signs[t][seg] < 0 ? 0 : 1;
          rule[t] = "given";
        }
        break;
      case SequenceSignMode::kContinuity:
        for (int t = 0; t < n; ++t) {
          if (!cand[t].valid) continue;
          const DepthRoots& r = cand[t].roots;
          if (t > 0 && cand[t - 1].valid && kp_.frames[t].index == kp_.frames[t - 1].index + 1) {
            const double last = cand[t - 1].est[choice[t - 1]].dz;
            choice[t] = std::abs(r.nearer - last) <= std::abs(r.farther - last) ? 0 : 1;
            rule[t] = "continuity";
          } else {
            choice[t] = std::abs(r.nearer) <= std::abs(r.farther) ? 0 : 1;
            rule[t] = "paper:most-parallel";
          }
        }
        break;
      case SequenceSignMode::kSequence:
      case SequenceSignMode::kOnline:
        Viterbi(cand, L, &choice, &margin, &rule);
        break;
    }
    if (report)
      for (int t = 0; t < n; ++t) {
        if (!cand[t].valid) continue;
        if (cand[t].roots.clamped) {
          ++report->clamped;
        } else {
          ++report->decisions;
          report->decided_by_anatomy += std::string_view(rule[t]) == "dp:anatomy";
        }
      }
    const int parent_seg = ParentSegment(seg);
    const bool has_children = HasChildSegment(seg);
    ParallelFor(0, n, o_.num_threads, [&](int b, int end) {
      for (int t = b; t < end; ++t) {
        if (!cand[t].valid) continue;
        // The record PlaceChildJoint makes, with the decision.
        JointEstimate& e = state_[t].joints[child];
        const Placed& pl = cand[t].est[choice[t]];
        const Keypoint& kp = *kp_.frames[t].joints[child];
        e.valid = true;
        e.image = kp.px;
        e.confidence = kp.confidence;
        e.clamped = cand[t].roots.clamped;
        e.sign = e.clamped ? 0 : (choice[t] == 0 ? -1 : 1);
        e.camera = pl.camera;
        e.scale = pl.scale;
        e.dz = pl.dz;
        if (cand[t].roots.clamped) {
          e.rule = "clamped";
          e.margin = 0;
        } else {
          e.rule = rule[t];
          e.margin = margin[t];
        }
        // The segment's frame (for its children's rest prior) and its angles:
        // the same computation as InverseKinematics of the final joints (the
        // joints do not move afterwards unless the directions are smoothed),
        // so Solve need not repeat it.
        const Eigen::Matrix3d& pf = parent_seg < 0 ? CameraFromBase() : world_[t][parent_seg];
        if (!has_children && !leaf_angles_) continue;
        const Eigen::Vector3d d = e.camera - J(t, parent_joint).camera;
        const EulerZYX a = SegmentAnglesFromDirection(seg, pf.transpose() * d);
        state_[t].angles[seg] = a;
        if (has_children) world_[t][seg] = pf * RotationFromEulerZYX(a);
      }
    });
  }

  // Second-order Viterbi over runs of consecutive valid frames.
  void Viterbi(const std::vector<Candidate>& cand, double L, std::vector<int>* choice,
               std::vector<double>* margin, std::vector<const char*>* rule) {
    const int n = static_cast<int>(cand.size());
    if (static_cast<int>(tv_.size()) < n) {
      tv_.resize(n);
      ta_.resize(n);
    }
    int start = 0;
    while (start < n) {
      if (!cand[start].valid) {
        ++start;
        continue;
      }
      int end = start + 1;
      while (end < n && cand[end].valid && kp_.frames[end].index == kp_.frames[end - 1].index + 1)
        ++end;
      PrecomputeTemporal(cand, L, start, end);
      // The forward costs are causal (frame t's depend on frames <= t
      // only): computed once over the run, offline and online alike.
      ViterbiForward(cand, start, end);
      if (o_.signs == SequenceSignMode::kOnline) {
        // Fixed-lag smoothing: frame t is decided with the backward costs
        // from its horizon t + lag only, so the decisions differ from the
        // offline ones only by the future beyond the lag.
        for (int t = start; t < end; ++t) {
          ViterbiBackward(cand, start, std::min(end, t + lag_ + 1), t - start);
          ViterbiDecide(cand, start, t - start, choice, margin, rule);
        }
      } else {
        ViterbiBackward(cand, start, end, 0);
        for (int i = 0; i < end - start; ++i) ViterbiDecide(cand, start, i, choice, margin, rule);
        double best = kInf;
        for (const auto& row : F_[end - start - 1])
          for (double v : row) best = std::min(best, v);
        if (std::isfinite(best)) path_cost_ += best;
      }
      start = end;
    }
  }

  // The second-order Viterbi on a run of frames starting at `a`, index i
  // for frame a + i. Temporal cost of states (s, p, q) = k at frames
  // (a+i, a+i-1, a+i-2), from PrecomputeTemporal (velocity only at i = 1,
  // where q is ignored).
  double Temporal(int a, int i, int k) const {
    return i == 1 ? tv_[a + 1][k >> 1] : ta_[a + i][k];
  }

  // F_[i][s][p]: best cost of frames a..a+i with state s at a+i, p before;
  // for the frames [a, b).
  void ViterbiForward(const std::vector<Candidate>& cand, int a, int b) {
    const int m = b - a;
    if (static_cast<int>(F_.size()) < m) {
      F_.resize(m);
      B_.resize(m);
    }
    auto& F = F_;
    for (int i = 0; i < m; ++i) {
      const int t = a + i;
      for (int s = 0; s < 2; ++s)
        for (int p = 0; p < 2; ++p) {
          const double u = cand[t].unary[s];
          if (i == 0) {
            F[i][s][p] = p == 0 ? u : kInf;  // p is a dummy at the start
          } else if (i == 1) {
            F[i][s][p] = std::min(F[0][p][0], F[0][p][1]) + Temporal(a, 1, 4 * s + 2 * p) + u;
          } else {
            F[i][s][p] = std::min(F[i - 1][p][0] + Temporal(a, i, 4 * s + 2 * p),
                                  F[i - 1][p][1] + Temporal(a, i, 4 * s + 2 * p + 1)) + u;
          }
        }
    }
  }

  // B_[i][s][p]: best cost of frames a+i+1 .. b-1 given states s at a+i
  // and p before; for i from b - a - 1 down to `first`.
  void ViterbiBackward(const std::vector<Candidate>& cand, int a, int b, int first) {
    auto& B = B_;
    const int m = b - a;
    B[m - 1] = {{{0, 0}, {0, 0}}};
    for (int i = m - 2; i >= first; --i) {
      const int t = a + i;
      for (int s = 0; s < 2; ++s)
        for (int p = 0; p < 2; ++p) {
          double best = kInf;
          for (int r = 0; r < 2; ++r)
            best = std::min(best, Temporal(a, i + 1, 4 * r + 2 * s + p) + cand[t + 1].unary[r] +
                                      B[i + 1][r][s]);
          B[i][s][p] = best;
        }
    }
  }

  // The decision of frame a + i from F_ and B_, with its margin and rule.
  void ViterbiDecide(const std::vector<Candidate>& cand, int a, int i, std::vector<int>* choice,
                     std::vector<double>* margin, std::vector<const char*>* rule) const {
    const int t = a + i;
    double tot[2];
    for (int s = 0; s < 2; ++s) {
      tot[s] = kInf;
      for (int p = 0; p < 2; ++p) tot[s] = std::min(tot[s], F_[i][s][p] + B_[i][s][p]);
    }
    const int s = tot[0] <= tot[1] ? 0 : 1;
    (*choice)[t] = s;
    (*margin)[t] = std::abs(tot[1] - tot[0]);
    const double unary_gap = cand[t].unary[1 - s] - cand[t].unary[s];
    const bool online = o_.signs == SequenceSignMode::kOnline;
    (*rule)[t] = unary_gap > 0.5 * (*margin)[t] && unary_gap > 0.1
                     ? (online ? "online:anatomy" : "dp:anatomy")
                     : (online ? "online:velocity" : "dp:velocity");
  }

  void SmoothDirections() {
    const int n = static_cast<int>(state_.size());
    for (int seg : DepthFirstSegments()) {
      const int pj = ParentJointOfSegment(seg), cj = ChildJoint(seg);
      int t = 0;
      while (t < n) {
        if (!J(t, cj).valid || !J(t, pj).valid) {
          ++t;
          continue;
        }
        int end = t + 1;
        while (end < n && J(end, cj).valid && J(end, pj).valid) ++end;
        std::array<std::vector<double>, 3> d;
        for (int i = t; i < end; ++i) {
          const Eigen::Vector3d v = (J(i, cj).camera - J(i, pj).camera).normalized();
          for (int k = 0; k < 3; ++k) d[k].push_back(v[k]);
        }
        for (int k = 0; k < 3; ++k) d[k] = GaussianSmooth(d[k], o_.direction_smoothing_frames);
        for (int i = t; i < end; ++i) {
          Eigen::Vector3d v(d[0][i - t], d[1][i - t], d[2][i - t]);
          JointEstimate& c = state_[i].joints[cj];
          c.camera = J(i, pj).camera + sk_.Length(seg) * v.normalized();
          c.dz = c.camera.z() - J(i, pj).camera.z();
          if (o_.model == ProjectionModel::kPerspective) c.scale = cam_.ScaleAtDepth(c.camera.z());
        }
        t = end;
      }
    }
  }

  const KeypointSequence& kp_;
  const Skeleton& sk_;
  const Camera& cam_;
  const SequenceLiftOptions& o_;
  const std::vector<double>& root_;
  std::vector<LiftedFrame> state_;  // the result, decided segment by segment
  std::vector<SegmentFrames> world_;
  // Angles of the leaf segments (no child needs their frame): off for a
  // lifting only used to refine the root.
  bool leaf_angles_ = true;
  int lag_ = 0;  // online: frames of look-ahead of each decision
  std::vector<Candidate> cand_;  // DecideSegment's, reused over segments
  struct FrameCache {
    Eigen::Vector3d up, leg_front, arm_front;
  };
  std::vector<FrameCache> frame_cache_;
  double path_cost_ = 0;  // sum of the best paths' costs (offline)
  // Scratch of the sign paths, reused over segments (see PrecomputeTemporal).
  std::vector<std::array<double, 4>> tv_;
  std::vector<std::array<double, 8>> ta_;
  std::vector<std::array<std::array<double, 2>, 2>> F_, B_;
  double acc_scale_ = 0, vel_scale_ = 0, torso_radius_ = 0;
  double hip_spine_weight_ = 1.0, gait_weight_ = 1.0;
  double spine_cos_ = 1.0;  // cos of SequenceLiftOptions::spine_tolerance_deg
  const TorsoLean* lean_ = nullptr;
};

}  // namespace

std::string RootDepthModeName(RootDepthMode m) {
  switch (m) {
    case RootDepthMode::kPerFrame: return "per-frame";
    case RootDepthMode::kConstantFirstFrame: return "constant-first-frame";
    case RootDepthMode::kGiven: return "given";
  }
  return "?";
}

std::string RootRefinementName(RootRefinement r) {
  return r == RootRefinement::kEnvelope ? "envelope" : "likelihood";
}

std::string SequenceSignModeName(SequenceSignMode m) {
  switch (m) {
    case SequenceSignMode::kSequence: return "sequence";
    case SequenceSignMode::kOnline: return "online";
    case SequenceSignMode::kContinuity: return "continuity";
    case SequenceSignMode::kGiven: return "given";
  }
  return "?";
}

std::string SequenceLiftOptions::Check() const {
  // Frame counts (windows, lags, chunks) up to a million frames, 9 hours at
  // 30 fps: longer ones are typing errors, and the look-ahead and chunk
  // context sums (LookaheadFrames, ChunkContextFrames) stay within an int.
  constexpr int kMaxFrames = 1'000'000;
  for (const auto& [value, name] :
       {std::pair{online_lag, "online lag"}, {online_refinement_lag, "online refinement lag"},
        {torso_lean_half_window, "torso lean half window"}, {chunk_frames, "chunk frames"},
        {chunk_margin_frames, "chunk margin"}})
    if (value > kMaxFrames)
      return StrCat(name, " must be at most ", kMaxFrames, " frames, got ", value);
  if (!(direction_smoothing_frames <= kMaxFrames))
    return StrCat("direction smoothing must be at most ", kMaxFrames, " frames");
  if (root == RootDepthMode::kGiven && given_root_scales.empty())
    return "root mode 'given' needs given_root_scales";
  if (signs == SequenceSignMode::kGiven && given_signs.empty())
    return "sign mode 'given' needs given_signs";
  if (signs == SequenceSignMode::kOnline && online_lag < 0) return "online lag must be >= 0";
  if (online_refinement_lag < -1)
    return "online refinement lag must be >= 0 (or -1: the online lag)";
  if (!(acceleration_scale > 0 && velocity_scale > 0 && std::isfinite(acceleration_scale) &&
        std::isfinite(velocity_scale)))
    return "temporal scales must be positive and finite";
  const std::pair<const char*, double> weights[] = {
      {"velocity", velocity_weight},   {"anatomy", anatomy_weight},
      {"rest prior", rest_prior_weight}, {"acceleration", acceleration_weight},
      {"hip-spine", hip_spine_weight}, {"gait", gait_weight},
      {"front", front_weight},         {"torso lean", torso_lean_weight}};
  for (const auto& [name, weight] : weights)
    if (!(weight >= 0 && std::isfinite(weight)))
      return StrCat(name, " weight must be finite and >= 0, got ", weight);
  if (!(std::isfinite(noise_px) && noise_px >= 0))
    return "noise_px (the 2D noise the sign paths assume, pixels) must be finite and >= 0";
  if (torso_lean_half_window < 0) return "torso lean half window must be >= 0 frames";
  if (!(spine_tolerance_deg > 0 && spine_tolerance_deg < 90))
    return "spine tolerance must be within (0, 90) degrees";
  if (const std::string e = root_estimate.Check(); !e.empty()) return e;
  if (!(direction_smoothing_frames >= 0)) return "direction smoothing must be >= 0";
  if (chunk_frames < 0) return "chunk frames must be >= 0 (0 = the whole sequence at once)";
  if (chunk_margin_frames < 0) return "chunk margin must be >= 0 frames";
  if (num_threads == 0 || num_threads < -1) return "threads must be -1 (every core) or >= 1";
  return smoothing_2d.Check();
}

int SequenceLiftOptions::LookaheadFrames() const {
  if (signs == SequenceSignMode::kSequence) return -1;
  constexpr int kTreeDepth = 5;  // pelvis -> hip -> thigh -> shin; neck base -> clavicle -> arm
  int smooth = 0;
  if (smoothing_2d.method == SmoothingMethod::kGaussian)
    smooth = static_cast<int>(std::ceil(3 * smoothing_2d.gaussian_sigma_frames));
  const int lag = signs == SequenceSignMode::kOnline ? online_lag : 0;
  const int refine_lag = signs == SequenceSignMode::kOnline ? RefinementLag() : 0;
  const int half = root == RootDepthMode::kGiven ? 0 : root_estimate.window / 2;
  const int refine_half =
      root == RootDepthMode::kGiven
          ? 0
          : (root_estimate.refinement == RootRefinement::kEnvelope ? root_estimate.window
                                                                    : root_estimate.refine_window) /
                2;
  const int refinements = root == RootDepthMode::kGiven ? 0 : root_estimate.refinements;
  const int lean = UsesTorsoLeanPrior() ? torso_lean_half_window : 0;
  return smooth + half + kTreeDepth * (lag + refinements * refine_lag) +
         refinements * (refine_half + lean);
}

SequenceLiftOptions SequenceLiftOptions::Online(int lag) {
  SequenceLiftOptions o;
  o.signs = SequenceSignMode::kOnline;
  o.online_lag = lag;
  return o;
}

nlohmann::json SequenceLiftOptions::ToJson() const {
  return {{"model", ProjectionModelName(model)},
          {"root_depth", RootDepthModeName(root)},
          {"signs", SequenceSignModeName(signs)},
          {"online_lag", online_lag},
          {"online_refinement_lag", RefinementLag()},
          {"acceleration_scale", acceleration_scale},
          {"acceleration_weight", acceleration_weight},
          {"noise_px", noise_px},
          {"velocity_scale", velocity_scale},
          {"velocity_weight", velocity_weight},
          {"anatomy_weight", anatomy_weight},
          {"rest_prior_weight", rest_prior_weight},
          {"hip_spine_weight", hip_spine_weight},
          {"gait_weight", gait_weight},
          {"front_weight", front_weight},
          {"spine_tolerance_deg", spine_tolerance_deg},
          {"torso_lean_weight", UsesTorsoLeanPrior() ? torso_lean_weight : 0.0},
          {"torso_lean_half_window", torso_lean_half_window},
          {"root_window", root_estimate.window},
          {"root_refinement", RootRefinementName(root_estimate.refinement)},
          {"root_refine_window", root_estimate.refine_window},
          {"root_bias", root_estimate.bias},
          {"root_noise_px", root_estimate.noise_px},
          {"root_length_sd", root_estimate.length_sd},
          {"root_refinements", root_estimate.refinements},
          {"smoothing_2d", smoothing_2d.Describe()},
          {"direction_smoothing_frames", direction_smoothing_frames},
          {"chunk_frames", chunk_frames},
          {"chunk_margin_frames", chunk_margin_frames},
          {"chunk_context_frames", ChunkContextFrames()},
          {"lookahead_frames", LookaheadFrames()}};
}

namespace {

// Likelihood of a segment's bound ratio x = (L / |Δuv|) / s for a root scale
// s: x = g (1 + noise), where g = 1 / cos(theta) >= 1 for the segment's angle
// theta out of the image plane. With directions uniform on the sphere theta
// has density cos(theta) on [0, pi/2), so
//   p(x | sigma) = integral cos(theta) N(x - 1/cos(theta); 0, sigma) dtheta,
// mixed with a small uniform outlier term. Tabulated over x and log sigma.
class BoundLikelihood {
 public:
  static const BoundLikelihood& Get() {
    static const BoundLikelihood table;
    return table;
  }
  // A row of the table for one sigma (relative, a fraction of x): log of
  // the density of the image length, log p(x | sigma) + log x (the Jacobian
  // |dx/dl| = x / l, l fixed), as a function of x.
  struct Row {
    const double* lo;
    const double* hi;
    double w;  // weight of hi
  };
  Row RowFor(double sigma) const {
    const double ls = std::clamp(std::log(sigma), kLogSigmaMin, kLogSigmaMax);
    const double fs = (ls - kLogSigmaMin) / kLogSigmaStep;
    const int is = std::min(static_cast<int>(fs), kNs - 2);
    return {&table_[static_cast<size_t>(is) * kNx], &table_[static_cast<size_t>(is + 1) * kNx],
            fs - is};
  }
  static double At(const Row& r, double x) {
    const double fx = std::clamp((x - kXMin) * (1.0 / kXStep), 0.0, kNx - 1.001);
    const int ix = static_cast<int>(fx);
    const double ax = fx - ix;
    const double a = r.lo[ix] + ax * (r.lo[ix + 1] - r.lo[ix]);
    const double b = r.hi[ix] + ax * (r.hi[ix + 1] - r.hi[ix]);
    return a + r.w * (b - a);
  }
  // curve[g] += At(r, L / sqrt(lateral2)), or -20 where lateral2 <= 0, for
  // g < n, with lateral2 = sc^2 aa + 2 sc ab + bb and sc = s0 rel[g] (rel
  // has n rounded up to a multiple of 4 finite entries): one
  // segment's term of the refinement's grid. Four grid points at a time
  // with AVX2 where the processor has it; the same operations in the same
  // order (no fused multiply-add), so the same bits as the scalar loop.
  static void AddToCurve(const Row& r, double s0, double aa, double ab, double bb, double L,
                         const double* rel, int n, double* curve) {
    int g = 0;
#if MONOCAP_GRID_AVX2
    static const bool avx2 = [] {
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx2") != 0;
    }();
    if (avx2) g = AddToCurveAvx2(r, s0, aa, ab, bb, L, rel, n, curve);
#endif
    for (; g < n; ++g) {
      const double sc = s0 * rel[g];
      const double lateral2 = sc * sc * aa + 2 * sc * ab + bb;
      curve[g] += lateral2 > 0 ? At(r, L / std::sqrt(lateral2)) : -20.0;
    }
  }

 private:
  static constexpr double kXMin = 0.5, kXStep = 0.004;
  static constexpr int kNx = 1000;  // x up to 4.5
  static constexpr double kLogSigmaMin = -6.2, kLogSigmaMax = -1.6;  // 0.002 .. 0.2
  static constexpr int kNs = 24;
  static constexpr double kLogSigmaStep = (kLogSigmaMax - kLogSigmaMin) / (kNs - 1);
  static constexpr double kOutlier = 0.02;  // uniform density over x in [0.5, 4.5]

#if MONOCAP_GRID_AVX2
  // (t[i[k]]) and (t[i[k] + 1]) for k = 0..3.
  __attribute__((target("avx2"))) static void Pairs(const double* t, const int* i, __m256d* v0,
                                                    __m256d* v1) {
    const __m128d p0 = _mm_loadu_pd(t + i[0]), p1 = _mm_loadu_pd(t + i[1]);
    const __m128d p2 = _mm_loadu_pd(t + i[2]), p3 = _mm_loadu_pd(t + i[3]);
    *v0 = _mm256_set_m128d(_mm_unpacklo_pd(p2, p3), _mm_unpacklo_pd(p0, p1));
    *v1 = _mm256_set_m128d(_mm_unpackhi_pd(p2, p3), _mm_unpackhi_pd(p0, p1));
  }
  // AddToCurve's loop over whole groups of four; returns the points done.
  __attribute__((target("avx2"))) static int AddToCurveAvx2(const Row& r, double s0, double aa,
                                                            double ab, double bb, double L,
                                                            const double* rel, int n,
                                                            double* curve) {
    const __m256d vs0 = _mm256_set1_pd(s0), vaa = _mm256_set1_pd(aa), vab = _mm256_set1_pd(ab),
                  vbb = _mm256_set1_pd(bb), vL = _mm256_set1_pd(L), two = _mm256_set1_pd(2.0),
                  zero = _mm256_setzero_pd(), xmin = _mm256_set1_pd(kXMin),
                  inv_step = _mm256_set1_pd(1.0 / kXStep), fx_max = _mm256_set1_pd(kNx - 1.001),
                  w = _mm256_set1_pd(r.w), outside = _mm256_set1_pd(-20.0);
    // Two passes over the grid, each with a short chain of dependent
    // operations per group (the square root and division, then the
    // look-ups), so that several groups are in flight at once.
    constexpr int kMaxGroups = 32;
    const int groups = std::min((n + 3) / 4, kMaxGroups);
    __m256d fxs[kMaxGroups], oks[kMaxGroups];
    for (int k = 0; k < groups; ++k) {
      const __m256d sc = _mm256_mul_pd(vs0, _mm256_loadu_pd(rel + 4 * k));
      const __m256d lateral2 =
          _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(sc, sc), vaa),
                                      _mm256_mul_pd(_mm256_mul_pd(two, sc), vab)),
                        vbb);
      const __m256d ok = _mm256_cmp_pd(lateral2, zero, _CMP_GT_OQ);
      // Where lateral2 <= 0 the lookup is of x = 0 (in range) and discarded.
      const __m256d x = _mm256_blendv_pd(zero, _mm256_div_pd(vL, _mm256_sqrt_pd(lateral2)), ok);
      // std::clamp(v, 0, kNx - 1.001) for non-NaN v.
      fxs[k] =
          _mm256_min_pd(_mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(x, xmin), inv_step), zero), fx_max);
      oks[k] = ok;
    }
    for (int k = 0; k < groups; ++k) {
      const __m256d fx = fxs[k];
      const __m128i ix = _mm256_cvttpd_epi32(fx);
      const __m256d ax = _mm256_sub_pd(fx, _mm256_cvtepi32_pd(ix));
      // The table's neighbours (t[i], t[i + 1]) of each point as pairs, then
      // transposed (plain loads: gathers are slow on many processors).
      alignas(16) int i4[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(i4), ix);
      __m256d lo0, lo1, hi0, hi1;
      Pairs(r.lo, i4, &lo0, &lo1);
      Pairs(r.hi, i4, &hi0, &hi1);
      const __m256d a = _mm256_add_pd(lo0, _mm256_mul_pd(ax, _mm256_sub_pd(lo1, lo0)));
      const __m256d b = _mm256_add_pd(hi0, _mm256_mul_pd(ax, _mm256_sub_pd(hi1, hi0)));
      const __m256d v = _mm256_blendv_pd(outside, _mm256_add_pd(a, _mm256_mul_pd(w, _mm256_sub_pd(b, a))), oks[k]);
      if (4 * k + 4 <= n) {
        _mm256_storeu_pd(curve + 4 * k, _mm256_add_pd(_mm256_loadu_pd(curve + 4 * k), v));
      } else {
        // The last, partial group: the points past n are discarded.
        const __m256i lanes = _mm256_cmpgt_epi64(_mm256_set1_epi64x(n - 4 * k),
                                                 _mm256_setr_epi64x(0, 1, 2, 3));
        _mm256_maskstore_pd(curve + 4 * k, lanes,
                            _mm256_add_pd(_mm256_maskload_pd(curve + 4 * k, lanes), v));
      }
    }
    const int g = std::min(n, 4 * groups);
    return g;
  }
#endif

  BoundLikelihood() : table_(static_cast<size_t>(kNx) * kNs) {
    constexpr int kSteps = 400;
    for (int j = 0; j < kNs; ++j) {
      const double sigma = std::exp(kLogSigmaMin + j * kLogSigmaStep);
      for (int i = 0; i < kNx; ++i) {
        const double x = kXMin + i * kXStep;
        // Midpoint rule in u = sin(theta) (density uniform in u on [0, 1)):
        // g = 1 / sqrt(1 - u^2).
        double sum = 0;
        for (int q = 0; q < kSteps; ++q) {
          const double u = (q + 0.5) / kSteps;
          const double g = 1.0 / std::sqrt(1.0 - u * u);
          const double z = (x - g) / sigma;
          sum += std::exp(-0.5 * z * z);
        }
        const double pdf = sum / kSteps / (sigma * std::sqrt(2 * std::numbers::pi));
        table_[static_cast<size_t>(j) * kNx + i] =
            std::log((1 - kOutlier) * pdf + kOutlier / (kNx * kXStep)) + std::log(x);
      }
    }
  }
  std::vector<double> table_;
};

// Lateral extent of a segment for a root scale s, its joints at depths dzp,
// dzc relative to the root (perspective: a joint at dz has scale s + k dz):
// |s (uv_c - uv_p) + k (dz_c uv_c - dz_p uv_p)| squared = s^2 aa + 2 s ab + bb.
struct ExtentQuadratic {
  double aa, ab, bb;
};
ExtentQuadratic SegmentExtent(const Eigen::Vector2d& parent_px, const Eigen::Vector2d& child_px,
                              double dzp, double dzc, const Camera& cam) {
  const Eigen::Vector2d centre(cam.cx, cam.cy);
  const Eigen::Vector2d up = parent_px - centre, uc = child_px - centre;
  const Eigen::Vector2d d_uv = uc - up;
  const Eigen::Vector2d d_k = cam.k * (dzc * uc - dzp * up);
  return {d_uv.squaredNorm(), d_uv.dot(d_k), d_k.squaredNorm()};
}

// Refinement with a first lifting: each long segment's bound, moved to the
// root's depth, is scored by BoundLikelihood on a grid of scales relative to
// the first lifting's (log steps); the curves of the frames within the window
// are summed (the first lifting gives the trajectory's shape, the window its
// level) and the best scale taken, with parabolic interpolation.
std::vector<double> RefineRootScales(const KeypointSequence& kp, const Skeleton& sk,
                                     const RootScaleOptions& o,
                                     const std::vector<LiftedFrame>& lifted, const Camera& cam,
                                     int num_threads) {
  const int n = static_cast<int>(kp.frames.size());
  constexpr int kGrid = 61;
  constexpr double kStep = 0.005;  // +-15%
  const BoundLikelihood& like = BoundLikelihood::Get();
  std::vector<std::array<double, kGrid>> curve(n);
  std::vector<char> has(n, 0);
  // Padded to a multiple of 4 for BoundLikelihood::AddToCurve.
  std::array<double, (kGrid + 3) / 4 * 4> rel;
  for (int g = 0; g < static_cast<int>(rel.size()); ++g) rel[g] = std::exp((g - kGrid / 2) * kStep);
  ParallelFor(0, n, num_threads, [&](int begin, int end) {
    for (int t = begin; t < end; ++t) {
      curve[t].fill(0.0);
      const LiftedFrame& f = lifted[t];
      const double s0 = f.root_scale;
      if (!(s0 > 0) || !f.joints[kPelvis].valid) continue;
      const double z0 = f.joints[kPelvis].camera.z();
      for (int seg : kRefineSegments) {
        const int pj = ParentJointOfSegment(seg), cj = ChildJoint(seg);
        const auto& a = kp.frames[t].joints[pj];
        const auto& b = kp.frames[t].joints[cj];
        if (!a || !b || !f.joints[pj].valid || !f.joints[cj].valid) continue;
        const double l = (a->px - b->px).norm();
        if (!(l > 2.0)) continue;
        // Lateral extent of the segment for a root scale s, its joints at
        // their lifted depths relative to the root (perspective: a joint at
        // dz has scale s + k dz): |s (uv_c - uv_p) + k (dz_c uv_c - dz_p uv_p)|,
        // never more than L.
        const double dzp = f.joints[pj].camera.z() - z0, dzc = f.joints[cj].camera.z() - z0;
        const ExtentQuadratic e = SegmentExtent(a->px, b->px, dzp, dzc, cam);
        const double L = sk.Length(seg);
        const double sigma = std::hypot(std::sqrt(2.0) * o.noise_px / l, o.length_sd);
        const BoundLikelihood::Row row = like.RowFor(sigma);
        BoundLikelihood::AddToCurve(row, s0, e.aa, e.ab, e.bb, L, rel.data(), kGrid,
                                    curve[t].data());
        has[t] = 1;
      }
    }
  });
  const int half = o.refine_window / 2;
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
  std::array<double, kGrid> sum;
  // Running sum of the curves over the window [t - half, t + half].
  sum.fill(0.0);
  int used = 0;
  auto add = [&](int i, double sign) {
    if (i < 0 || i >= n || !has[i]) return;
    used += sign > 0 ? 1 : -1;
    for (int g = 0; g < kGrid; ++g) sum[g] += sign * curve[i][g];
  };
  for (int i = 0; i < half; ++i) add(i, 1);
  for (int t = 0; t < n; ++t) {
    add(t + half, 1);
    add(t - half - 1, -1);
    if (!used) {
      out[t] = lifted[t].root_scale;
      continue;
    }
    // std::max_element: the first of the largest (the maximum found with
    // four independent chains, then its first index; the sums are finite).
    double m4[4] = {sum[0], sum[0], sum[0], sum[0]};
    for (int g = 0; g < kGrid; ++g) m4[g & 3] = std::max(m4[g & 3], sum[g]);
    const double top = std::max(std::max(m4[0], m4[1]), std::max(m4[2], m4[3]));
    int best = 0;
    if (top == top)  // (NaN only if sum[0] is: max_element gives 0 too)
      while (!(sum[best] == top)) ++best;
    double off = 0;
    if (best > 0 && best < kGrid - 1) {
      const double d = sum[best - 1] - 2 * sum[best] + sum[best + 1];
      if (d < 0) off = 0.5 * (sum[best - 1] - sum[best + 1]) / d;
    }
    out[t] = lifted[t].root_scale * std::exp((best - kGrid / 2 + off) * kStep);
  }
  for (double& v : out) v *= (1.0 - o.bias);
  return out;
}

// One frame's root scale before the running median (EstimateRootScales):
// from the bounds of its long segments, moved by `lifted` (the frame in a
// previous lifting) when given; NaN when no segment bounds it. `bounds` is
// scratch (bound, sigma) pairs, reused over frames.
double FrameRootScale(const KeypointFrame& frame, const LiftedFrame* lifted, const Skeleton& sk,
                      const RootScaleOptions& o, const Camera* camera,
                      std::vector<std::pair<double, double>>& bounds) {
  const double k = camera ? camera->k : 0.0;
  bounds.clear();
  const std::span<const int> segs =
      lifted ? std::span<const int>(kRefineSegments) : std::span<const int>(kRootSegments);
  for (int seg : segs) {
    const int pj = ParentJointOfSegment(seg), cj = ChildJoint(seg);
    const auto& a = frame.joints[pj];
    const auto& b = frame.joints[cj];
    if (!a || !b) continue;
    const double l = (a->px - b->px).norm();
    if (!(l > 2.0)) continue;
    double bound = sk.Length(seg) / l;
    if (lifted) {
      // The bound is on the segment's own scale; move it to the root's
      // with the segment's depth relative to the root (perspective).
      const LiftedFrame& f = *lifted;
      if (!f.joints[pj].valid || !f.joints[cj].valid || !f.joints[kPelvis].valid) continue;
      if (camera) {
        // Exactly: the largest root scale s whose lateral extent
        // |s d_uv + k (dz_c uv_c - dz_p uv_p)| (joints at their lifted
        // depths) stays within L (RefineRootScales' extent).
        const double z0 = f.joints[kPelvis].camera.z();
        const ExtentQuadratic e = SegmentExtent(a->px, b->px, f.joints[pj].camera.z() - z0,
                                                f.joints[cj].camera.z() - z0, *camera);
        const double L = sk.Length(seg);
        bound = (-e.ab + std::sqrt(std::max(0.0, e.ab * e.ab - e.aa * (e.bb - L * L)))) / e.aa;
      } else {
        const double dz = 0.5 * (f.joints[pj].camera.z() + f.joints[cj].camera.z()) -
                          f.joints[kPelvis].camera.z();
        bound -= k * dz;
      }
    }
    const double sigma = bound * std::sqrt(2.0) * o.noise_px / l;
    bounds.emplace_back(bound, sigma);
  }
  if (bounds.empty()) return std::numeric_limits<double>::quiet_NaN();
  // The largest s whose violations of the bounds (s > bound) stay within
  // the marking noise: sum ((s - b) / sigma)^2 over violated bounds <= 1.
  // The `outliers` most violated bounds are not counted: under
  // perspective a segment nearer the camera than the root (an arm
  // reaching forward, a close performer) bounds its own, smaller scale.
  std::sort(bounds.begin(), bounds.end());
  if (lifted && camera) return bounds.front().first;  // kEnvelope: the tightest exact bound
  const size_t skip = std::min<size_t>(lifted ? 0 : o.outliers, bounds.size() - 1);
  double lo = bounds[skip].first - 3 * bounds[skip].second;
  double hi = bounds[skip].first + 3 * bounds[skip].second + 1e-12;
  // The bounds are sorted: those violated by `mid` are a prefix. Each
  // bisection step sums the violations in decreasing order, the `skip`
  // largest left out (an insertion sort into a small array).
  const size_t nb = bounds.size();
  std::array<double, kRefineSegments.size()> sd, violation;
  for (size_t i = 0; i < nb; ++i) sd[i] = std::max(bounds[i].second, 1e-12);
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    size_t nv = 0;
    for (; nv < nb && mid > bounds[nv].first; ++nv) {
      const double v = std::pow((mid - bounds[nv].first) / sd[nv], 2);
      size_t j = nv;
      for (; j > 0 && violation[j - 1] < v; --j) violation[j] = violation[j - 1];
      violation[j] = v;
    }
    double g = 0;
    for (size_t i = std::min(skip, nv); i < nv; ++i) g += violation[i];
    (g <= o.tolerance ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

std::vector<double> EstimateRootScales(const KeypointSequence& kp, const Skeleton& sk,
                                       const RootScaleOptions& o,
                                       const std::vector<LiftedFrame>* lifted,
                                       const Camera* camera, int num_threads) {
  const int n = static_cast<int>(kp.frames.size());
  if (lifted && camera && o.refinement == RootRefinement::kLikelihood)
    return RefineRootScales(kp, sk, o, *lifted, *camera, num_threads);
  std::vector<double> estimate(n, std::numeric_limits<double>::quiet_NaN());
  ParallelFor(0, n, num_threads, [&](int begin, int end) {
    std::vector<std::pair<double, double>> bounds;
    for (int t = begin; t < end; ++t)
      estimate[t] = FrameRootScale(kp.frames[t], lifted ? &(*lifted)[t] : nullptr, sk, o, camera,
                                   bounds);
  });
  std::vector<double> out(n);
  const int half = o.window / 2;
  bool any = false;
  std::vector<double> w;
  w.reserve(2 * half + 1);
  for (int t = 0; t < n; ++t) {
    w.clear();
    for (int i = std::max(0, t - half); i <= std::min(n - 1, t + half); ++i)
      if (std::isfinite(estimate[i])) w.push_back(estimate[i]);
    out[t] = MedianInPlace(w);
    any |= std::isfinite(out[t]);
  }
  if (!any)
    ThrowInputError(kp.source, ": cannot estimate the root depth: no frame has a long segment "
                               "(torso, thigh, shin, upper arm, forearm) with both joints marked");
  for (int t = 0; t < n; ++t)
    if (!std::isfinite(out[t])) {
      for (int d = 1; d < n; ++d) {
        if (t - d >= 0 && std::isfinite(out[t - d])) { out[t] = out[t - d]; break; }
        if (t + d < n && std::isfinite(out[t + d])) { out[t] = out[t + d]; break; }
      }
    }
  for (double& v : out) v *= (1.0 - o.bias);
  return out;
}

namespace {

// Lengths from per-segment samples: the quantile of each, mirrored
// segments averaged, rescaled to the reference's standing height.
// `unseen`, when given, lends its length to a segment never seen (or seen
// with zero length only) instead of the error.
Skeleton LengthsFromSamples(const std::array<std::vector<double>, kNumSegments>& seen,
                            const Skeleton& reference, double quantile, const std::string& source,
                            const Skeleton* unseen = nullptr) {
  std::array<double, kNumSegments> lengths{};
  for (int s = 0; s < kNumSegments; ++s) {
    if (unseen && (seen[s].empty() || !(Quantile(seen[s], quantile) > 0))) {
      lengths[s] = unseen->Length(s);
      continue;
    }
    if (seen[s].empty())
      ThrowInputError(source, ": cannot estimate the length of segment ", SegmentName(s),
                      ": its joints (", JointName(ParentJointOfSegment(s)), ", ",
                      JointName(ChildJoint(s)), ") are never marked together; expected both in some frame "
                      "to estimate it from the video");
    lengths[s] = Quantile(seen[s], quantile);
    // Checked before the mirrored segments are averaged, which would halve
    // the other side's length instead.
    if (!(lengths[s] > 0))
      ThrowInputError(source, ": segment ", SegmentName(s), " has zero length in every frame "
                      "(joints ", JointName(ParentJointOfSegment(s)), " and ",
                      JointName(ChildJoint(s)), " at one point); expected them apart");
  }
  for (int s = 0; s < kNumSegments; ++s) {
    const int m = MirrorSegment(s);
    if (m > s) lengths[s] = lengths[m] = 0.5 * (lengths[s] + lengths[m]);
  }
  Skeleton next(lengths, reference.IsMetric());
  const double h = reference.StandingHeight() / next.StandingHeight();
  for (int s = 0; s < kNumSegments; ++s) next.SetLength(s, lengths[s] * h);
  return next;
}

}  // namespace

Skeleton EstimateLengthsFromSequence(const KeypointSequence& kp, const Skeleton& reference,
                                     double quantile, UnseenSegments unseen) {
  // Start from the anthropometric proportions (Table 2) at the reference's
  // height; then alternate: each frame's scale factor from the current
  // lengths (the root estimator's bounds, robust over time), and each
  // length as the upper quantile over the frames of its image length times
  // that scale (a projected length only ever under-estimates the true one).
  Skeleton est = Skeleton();
  {
    const double h = reference.StandingHeight() / est.StandingHeight();
    std::array<double, kNumSegments> l0{};
    for (int s = 0; s < kNumSegments; ++s) l0[s] = est.Length(s) * h;
    est = Skeleton(l0, reference.IsMetric());
  }
  RootScaleOptions ro;
  ro.window = 21;
  ro.noise_px = 2.0;
  ro.outliers = 0;
  constexpr int kIterations = 8;
  for (int it = 0; it < kIterations; ++it) {
    const std::vector<double> scale = EstimateRootScales(kp, est, ro);
    std::array<std::vector<double>, kNumSegments> lengths_seen;
    for (size_t t = 0; t < kp.frames.size(); ++t) {
      const auto& f = kp.frames[t];
      for (int s = 0; s < kNumSegments; ++s) {
        const auto& a = f.joints[ParentJointOfSegment(s)];
        const auto& b = f.joints[ChildJoint(s)];
        if (a && b) lengths_seen[s].push_back((a->px - b->px).norm() * scale[t]);
      }
    }
    const Skeleton current = est;
    est = LengthsFromSamples(lengths_seen, reference, quantile, kp.source,
                             unseen == UnseenSegments::kKeepProportion ? &current : nullptr);
  }
  return est;
}

Skeleton RefineLengthsByLifting(const KeypointSequence& kp, const Skeleton& estimate,
                                const Skeleton& reference, const Camera& camera,
                                const SequenceLiftOptions& options, double quantile) {
  std::array<std::vector<double>, kNumSegments> seen;
  size_t t = 0;
  LiftSequenceInChunks(kp, estimate, camera, options, [&](LiftedFrame&& l) {
    MONOCAP_CHECK(t < kp.frames.size(), "lifted frame ", t, " of ", kp.frames.size());
    const KeypointFrame& f = kp.frames[t++];
    for (int s = 0; s < kNumSegments; ++s) {
      const int pj = ParentJointOfSegment(s), cj = ChildJoint(s);
      const auto& a = f.joints[pj];
      const auto& b = f.joints[cj];
      if (!a || !b || !l.joints[pj].valid || !l.joints[cj].valid) continue;
      // Each joint on its own image ray at its lifted depth (scale factor):
      // the segment's extent across the image plane.
      const Eigen::Vector3d pa = camera.Backproject(a->px, l.joints[pj].scale);
      const Eigen::Vector3d pb = camera.Backproject(b->px, l.joints[cj].scale);
      seen[s].push_back((pa - pb).head<2>().norm());
    }
  });
  return LengthsFromSamples(seen, reference, quantile, kp.source);
}

Skeleton EstimateLengthsByLifting(const KeypointSequence& kp, const Skeleton& reference,
                                  const Camera& camera, const SequenceLiftOptions& options) {
  const Skeleton first = EstimateLengthsFromSequence(kp, reference);
  SequenceLiftOptions o = options;
  o.UseEstimatedLengths();
  return RefineLengthsByLifting(kp, first, reference, camera, o);
}

LiftResult LiftSequenceRobust(const KeypointSequence& input, const Skeleton& skeleton,
                              const Camera& camera, const SequenceLiftOptions& o,
                              SequenceLiftReport* report) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("lift options: ", e);
  if (const std::string e = skeleton.Validate(); !e.empty()) ThrowInputError("skeleton: ", e);
  if (const std::string e = camera.Validate(); !e.empty()) ThrowInputError("camera: ", e);
  RequireSomeoneToLift(input);
  const KeypointSequence kp = SmoothKeypoints(input, o.smoothing_2d);
  const int n = static_cast<int>(kp.frames.size());
  if (o.signs == SequenceSignMode::kGiven && static_cast<int>(o.given_signs.size()) != n)
    ThrowInputError("given signs: ", o.given_signs.size(), " frames for ", n);
  std::vector<double> root;
  switch (o.root) {
    case RootDepthMode::kGiven:
      if (static_cast<int>(o.given_root_scales.size()) != n)
        ThrowInputError("given root scales: ", o.given_root_scales.size(), " values for ", n,
                        " frames");
      root = o.given_root_scales;
      break;
    case RootDepthMode::kPerFrame:
    case RootDepthMode::kConstantFirstFrame:
      root = EstimateRootScales(kp, skeleton, o.root_estimate, nullptr, nullptr, o.num_threads);
      break;
  }
  for (int t = 0; t < n; ++t)
    if (!(std::isfinite(root[t]) && root[t] > 0))
      ThrowInputError("frame ", kp.frames[t].index, ": root scale factor is ", root[t],
                      "; expected a positive number");
  SequenceLiftReport local;
  SequenceLiftReport* rep = report ? report : &local;
  rep->root_scales = root;
  LiftResult result;
  // The liftings before the last only refine the root (their joints).
  const int passes = o.root != RootDepthMode::kGiven ? o.root_estimate.refinements : 0;
  // The liftings before the last decide with the online form's refinement lag.
  {
    SequenceSolver solver(kp, skeleton, camera, o, root, passes == 0,
                          passes == 0 ? o.online_lag : o.RefinementLag());
    result.frames = solver.Solve(rep);
  }
  if (o.root != RootDepthMode::kGiven) {
    // Refine: correct each segment's bound by its depth in the first lifting
    // (perspective), then lift again.
    for (int pass = 0; pass < o.root_estimate.refinements; ++pass) {
      // Scaled orthography puts every joint at the root's scale: the
      // extents without the perspective term (k = 0).
      Camera extent_camera = camera;
      if (o.model == ProjectionModel::kScaledOrthographic) extent_camera.k = 0;
      root = EstimateRootScales(kp, skeleton, o.root_estimate, &result.frames, &extent_camera,
                                o.num_threads);
      if (o.root == RootDepthMode::kConstantFirstFrame) root.assign(n, root.front());
      *rep = SequenceLiftReport{};
      // The lean prior's reference from the previous lifting.
      const bool lean_prior = o.UsesTorsoLeanPrior();
      const TorsoLean lean =
          lean_prior ? MeasureTorsoLean(result.frames, o.torso_lean_half_window) : TorsoLean{};
      // The previous lifting is not needed once the bounds are moved and
      // its lean measured: free it before the next one is built (peak memory).
      std::vector<LiftedFrame>().swap(result.frames);
      const bool last = pass == passes - 1;
      SequenceSolver solver(kp, skeleton, camera, o, root, last,
                            last ? o.online_lag : o.RefinementLag());
      if (lean_prior) solver.SetTorsoLean(&lean);
      result.frames = solver.Solve(rep);
    }
    if (o.root == RootDepthMode::kConstantFirstFrame) root.assign(n, root.front());
  }
  rep->root_scales = root;
  for (const auto& f : result.frames) {
    result.summary.clamped_joints += f.NumClamped();
    for (const auto& j : f.joints) result.summary.missing_joints += !j.valid;
  }
  result.summary.frames = n;
  result.summary.root_scale_first = root.front();
  return result;
}

LiftSummary LiftSequenceInChunks(const KeypointSequence& input, const Skeleton& skeleton,
                                 const Camera& camera, const SequenceLiftOptions& o,
                                 const std::function<void(LiftedFrame&&)>& sink,
                                 SequenceLiftReport* report) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("lift options: ", e);
  const int n = static_cast<int>(input.frames.size());
  const int chunk = o.chunk_frames, margin = o.ChunkContextFrames();
  SequenceLiftReport local;
  SequenceLiftReport* rep = report ? report : &local;
  if (chunk == 0 || n <= chunk + 2 * margin || o.signs == SequenceSignMode::kContinuity) {
    LiftResult whole = LiftSequenceRobust(input, skeleton, camera, o, rep);
    for (LiftedFrame& f : whole.frames) sink(std::move(f));
    return whole.summary;
  }
  if (o.root == RootDepthMode::kGiven && static_cast<int>(o.given_root_scales.size()) != n)
    ThrowInputError("given root scales: ", o.given_root_scales.size(), " values for ", n,
                    " frames");
  if (o.signs == SequenceSignMode::kGiven && static_cast<int>(o.given_signs.size()) != n)
    ThrowInputError("given signs: ", o.given_signs.size(), " frames for ", n);
  RequireSomeoneToLift(input);
  StreamingLifter lifter(StreamingLifter::Batch{}, skeleton, camera, o, input.width, input.height,
                         input.fps, input.source, sink, rep);
  for (const KeypointFrame& f : input.frames) lifter.Add(f);
  return lifter.Finish();
}

std::string StreamingLifter::Check(const SequenceLiftOptions& o) {
  if (std::string e = o.Check(); !e.empty()) return e;
  if (o.chunk_frames < 1)
    return StrCat("chunk_frames is ", o.chunk_frames, "; a stream is lifted in chunks of at "
                  "least 1 frame");
  if (o.signs == SequenceSignMode::kContinuity)
    return "continuity signs carry their choice through the whole sequence; a stream needs dp "
           "or online";
  if (o.signs == SequenceSignMode::kGiven) return "given signs cannot be streamed";
  if (o.root == RootDepthMode::kGiven) return "given root scales cannot be streamed";
  return "";
}

StreamingLifter::StreamingLifter(const Skeleton& skeleton, const Camera& camera,
                                 const SequenceLiftOptions& options, int width, int height,
                                 double fps, std::string source, Sink sink,
                                 SequenceLiftReport* report)
    : StreamingLifter(Batch{}, skeleton, camera, options, width, height, fps, std::move(source),
                      std::move(sink), report) {
  if (const std::string e = Check(options); !e.empty()) ThrowInputError("stream options: ", e);
  streaming_ = true;
}

StreamingLifter::StreamingLifter(Batch, const Skeleton& skeleton, const Camera& camera,
                                 const SequenceLiftOptions& options, int width, int height,
                                 double fps, std::string source, Sink sink,
                                 SequenceLiftReport* report)
    : skeleton_(skeleton),
      camera_(camera),
      options_(options),
      sink_(std::move(sink)),
      report_(report ? report : &local_report_),
      chunk_(options.chunk_frames),
      margin_(options.ChunkContextFrames()) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("lift options: ", e);
  if (chunk_ < 1) ThrowInputError("lift options: chunk_frames must be at least 1 for chunks");
  if (const std::string e = skeleton.Validate(); !e.empty()) ThrowInputError("skeleton: ", e);
  if (const std::string e = camera.Validate(); !e.empty()) ThrowInputError("camera: ", e);
  part_.width = width;
  part_.height = height;
  part_.fps = fps;
  part_.source = std::move(source);
  *report_ = SequenceLiftReport{};
}

void StreamingLifter::Add(KeypointFrame frame) {
  MONOCAP_CHECK(!finished_, "StreamingLifter::Add after Finish");
  if (streaming_ && !frames_.empty() && frame.index <= frames_.back().index)
    ThrowInputError(part_.source, ": frame ", added_, " (index ", frame.index,
                    ") does not come after the frame before it (index ", frames_.back().index,
                    "); a stream's frames must come in increasing order");
  any_joint_ = any_joint_ || HasAnyJoint(frame);
  frames_.push_back(std::move(frame));
  ++added_;
  // Chunk [a, a + chunk) is lifted once its context after it has come.
  while (added_ >= next_chunk_ + chunk_ + margin_) {
    LiftChunk(next_chunk_, next_chunk_ + chunk_, next_chunk_ + chunk_ + margin_);
    next_chunk_ += chunk_;
    // Keep the context before the next chunk.
    while (first_ < next_chunk_ - margin_) {
      frames_.pop_front();
      ++first_;
    }
  }
}

LiftSummary StreamingLifter::Finish() {
  MONOCAP_CHECK(!finished_, "StreamingLifter::Finish twice");
  finished_ = true;
  const int n = added_;
  for (int a = next_chunk_; a < n; a += chunk_) LiftChunk(a, std::min(n, a + chunk_), n);
  next_chunk_ = n;
  if (report_->root_scales.empty()) {
    // No chunk could set the root.
    RequireSomeoneToLift(part_.source, static_cast<size_t>(n), any_joint_);
    ThrowInputError(part_.source, ": nobody to lift: none of its ", n,
                    n == 1 ? " frame has" : " frames has",
                    " a segment that can set the root's depth (two joints of a long segment)");
  }
  summary_.frames = n;
  return summary_;
}

void StreamingLifter::Hand(LiftedFrame&& f) {
  ++handed_;
  sink_(std::move(f));
}

// The frames of chunks where nothing can set the root's depth (the
// performer away for longer than a chunk and its margins, or seen by a
// stray point): no joint, the root scale of the last lifted frame (given:
// its own); those before the first lifted chunk wait for its first frame
// with someone in it.
void StreamingLifter::LiftChunk(int a, int b, int hi) {
  const SequenceLiftOptions& o = options_;
  const int lo = std::max(0, a - margin_);
  const bool given = o.root == RootDepthMode::kGiven;
  const auto empty_frame = [&](int t, double root_scale) {
    LiftedFrame f;
    f.index = Frame(t).index;
    f.root_scale = root_scale;
    summary_.missing_joints += kNumJoints;
    return f;
  };
  bool evidence = false;
  for (int t = lo; t < hi && !evidence; ++t)
    evidence = given ? HasAnyJoint(Frame(t)) : HasRootEvidence(Frame(t));
  if (!evidence) {
    for (int t = a; t < b; ++t) {
      if (given) {
        if (t == 0) summary_.root_scale_first = o.given_root_scales[0];
        report_->root_scales.push_back(o.given_root_scales[t]);
        Hand(empty_frame(t, o.given_root_scales[t]));
      } else if (report_->root_scales.empty()) {
        waiting_.push_back(empty_frame(t, 0.0));
      } else {
        report_->root_scales.push_back(report_->root_scales.back());
        Hand(empty_frame(t, report_->root_scales.back()));
      }
    }
    return;
  }
  part_.frames.assign(frames_.begin() + (lo - first_), frames_.begin() + (hi - first_));
  SequenceLiftOptions co = o;
  if (given)
    co.given_root_scales.assign(o.given_root_scales.begin() + lo, o.given_root_scales.begin() + hi);
  if (o.root == RootDepthMode::kConstantFirstFrame && !report_->root_scales.empty()) {
    // The first chunk's constant for every later chunk.
    co.root = RootDepthMode::kGiven;
    co.given_root_scales.assign(hi - lo, summary_.root_scale_first);
  }
  if (o.signs == SequenceSignMode::kGiven)
    co.given_signs.assign(o.given_signs.begin() + lo, o.given_signs.begin() + hi);
  SequenceLiftReport part_report;
  LiftResult r = LiftSequenceRobust(part_, skeleton_, camera_, co, &part_report);
  std::vector<KeypointFrame>().swap(part_.frames);
  if (report_->root_scales.empty()) {
    summary_.root_scale_first = r.summary.root_scale_first;
    int seen = a;  // the first frame with someone in it from a on (in the context)
    while (seen < hi - 1 && !HasAnyJoint(Frame(seen))) ++seen;
    if (!waiting_.empty()) summary_.root_scale_first = part_report.root_scales[seen - lo];
    for (LiftedFrame& f : waiting_) {
      f.root_scale = part_report.root_scales[seen - lo];
      report_->root_scales.push_back(f.root_scale);
      Hand(std::move(f));
    }
    waiting_.clear();
  }
  report_->path_cost += part_report.path_cost;
  for (int t = a; t < b; ++t) {
    LiftedFrame& f = r.frames[t - lo];
    report_->root_scales.push_back(part_report.root_scales[t - lo]);
    summary_.clamped_joints += f.NumClamped();
    for (const JointEstimate& j : f.joints) {
      summary_.missing_joints += !j.valid;
      if (!j.valid || j.rule == "root") continue;
      if (j.rule == "clamped") {
        ++report_->clamped;
      } else {
        ++report_->decisions;
        report_->decided_by_anatomy += j.rule == "dp:anatomy";
      }
    }
    Hand(std::move(f));
  }
}

#undef MONOCAP_LOOKAHEAD_INLINE

}  // namespace monocap
