#include "monocap/camera/calibration.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "monocap/util/error.h"
#include "monocap/util/statistics.h"

namespace monocap {
namespace {

struct TriplePoints {
  Eigen::Vector2d a, b, c, d;  // centred
};

// Eq. 3-4 on centred points; nullopt (with the reason) if it cannot calibrate.
std::optional<KCalibration> SolveK(const TriplePoints& p, const Skeleton& sk,
                                   const LinkedSegments& t, std::string* why) {
  const double lab = (p.a - p.b).norm(), lcd = (p.c - p.d).norm();
  if (!(lab > 0) || !(lcd > 0)) {
    if (why) *why = "segment " + std::string(SegmentName(lab > 0 ? t.cd : t.ab)) +
                    " has zero length in the image";
    return std::nullopt;
  }
  KCalibration r;
  r.s_ab = sk.Length(t.ab) / lab;
  r.s_cd = sk.Length(t.cd) / lcd;
  const double du = r.s_cd * p.c.x() - r.s_ab * p.b.x();
  const double dv = r.s_cd * p.c.y() - r.s_ab * p.b.y();
  const double lbc = sk.Length(t.bc);
  const double dz2 = lbc * lbc - du * du - dv * dv;
  if (!(dz2 > 0)) {
    if (why) {
      std::ostringstream o;
      o << "segment " << SegmentName(t.bc) << " looks at least as long as it is (dz^2 = " << dz2
        << " <= 0): it is parallel to the image or the marking or lengths are off";
      *why = o.str();
    }
    return std::nullopt;
  }
  if (r.s_cd == r.s_ab) {
    if (why) *why = "the two parallel segments have the same scale factor (no depth change)";
    return std::nullopt;
  }
  r.dz = std::sqrt(dz2);
  r.k = std::abs(r.s_cd - r.s_ab) / r.dz;
  r.signed_ds = r.s_cd - r.s_ab;
  return r;
}

std::optional<TriplePoints> Points(const KeypointFrame& f, const Camera& cam,
                                   const LinkedSegments& t, std::string* why) {
  const int ja = ParentJointOfSegment(t.ab), jb = ChildJoint(t.ab), jc = ChildJoint(t.bc),
            jd = ChildJoint(t.cd);
  for (int j : {ja, jb, jc, jd})
    if (!f.joints[j]) {
      if (why) *why = "joint " + std::string(JointName(j)) + " is not marked";
      return std::nullopt;
    }
  return TriplePoints{cam.Centre(f.joints[ja]->px), cam.Centre(f.joints[jb]->px),
                      cam.Centre(f.joints[jc]->px), cam.Centre(f.joints[jd]->px)};
}

// First-order propagation of isotropic marking noise through Eq. 3-4.
double KSigma(const TriplePoints& p, const Skeleton& sk, const LinkedSegments& t, double k,
              double sigma_px) {
  if (!(sigma_px > 0)) return 0.0;
  double var = 0.0;
  const double h = 1e-3;
  for (int point = 0; point < 4; ++point) {
    for (int axis = 0; axis < 2; ++axis) {
      TriplePoints plus = p, minus = p;
      Eigen::Vector2d* pp[4] = {&plus.a, &plus.b, &plus.c, &plus.d};
      Eigen::Vector2d* pm[4] = {&minus.a, &minus.b, &minus.c, &minus.d};
      (*pp[point])[axis] += h;
      (*pm[point])[axis] -= h;
      const auto kp = SolveK(plus, sk, t, nullptr);
      const auto km = SolveK(minus, sk, t, nullptr);
      if (!kp || !km) return std::numeric_limits<double>::infinity();
      const double g = (kp->k - km->k) / (2 * h);
      var += g * g;
    }
  }
  (void)k;
  return std::sqrt(var) * sigma_px;
}

}  // namespace

std::string LinkedSegments::Check() const {
  for (int s : {ab, bc, cd})
    if (s < 0 || s >= kNumSegments) return "segment index out of range";
  if (ParentJointOfSegment(bc) != ChildJoint(ab))
    return StrCat(SegmentName(ab), " and ", SegmentName(bc), " are not linked (",
                            SegmentName(bc), " does not start where ", SegmentName(ab), " ends)");
  if (ParentJointOfSegment(cd) != ChildJoint(bc))
    return StrCat(SegmentName(bc), " and ", SegmentName(cd), " are not linked (",
                            SegmentName(cd), " does not start where ", SegmentName(bc), " ends)");
  return {};
}

std::string LinkedSegments::Name() const {
  return StrCat(SegmentName(ab), ",", SegmentName(bc), ",", SegmentName(cd));
}

LinkedSegments ParseLinkedSegments(const std::string& text) {
  std::vector<int> segs;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const int s = SegmentFromName(item);
    if (s < 0) ThrowInputError("calibration segments: unknown segment '", item, "'");
    segs.push_back(s);
  }
  if (segs.size() != 3)
    ThrowInputError("calibration segments: expected three comma-separated segment names, got '",
                    text, "'");
  LinkedSegments t{segs[0], segs[1], segs[2]};
  if (const std::string e = t.Check(); !e.empty()) ThrowInputError("calibration segments: ", e);
  return t;
}

std::vector<LinkedSegments> AllLinkedTriples() {
  std::vector<LinkedSegments> out;
  for (int ab = 0; ab < kNumSegments; ++ab)
    for (int bc = 0; bc < kNumSegments; ++bc)
      for (int cd = 0; cd < kNumSegments; ++cd) {
        LinkedSegments t{ab, bc, cd};
        if (t.Check().empty()) out.push_back(t);
      }
  return out;
}

KCalibration CalibrateK(const KeypointFrame& frame, const Camera& cam, const Skeleton& sk,
                        const LinkedSegments& t, double sigma_px) {
  if (const std::string e = t.Check(); !e.empty()) ThrowInputError("calibration segments: ", e);
  std::string why;
  const auto pts = Points(frame, cam, t, &why);
  if (!pts) ThrowInputError("frame ", frame.index, " cannot calibrate with ", t.Name(), ": ", why);
  auto r = SolveK(*pts, sk, t, &why);
  if (!r) ThrowInputError("frame ", frame.index, " cannot calibrate with ", t.Name(), ": ", why);
  r->k_sigma = KSigma(*pts, sk, t, r->k, sigma_px);
  return *r;
}

std::string RobustKOptions::Check() const {
  if (triples.empty()) return "no segment triples given";
  for (const auto& t : triples)
    if (const std::string e = t.Check(); !e.empty()) return e;
  // The ill-conditioning test is relative to this noise: with none, every
  // frame passed (a frame parallel to the image "calibrated" f = 6e9 px).
  if (!(marking_sigma_px >= 0.01 && marking_sigma_px <= 100))
    return "marking sigma must be within 0.01 to 100 pixels";
  if (!(max_relative_sigma > 0)) return "max relative sigma must be > 0";
  if (!(outlier_threshold > 0)) return "outlier threshold must be > 0";
  return {};
}

std::string RobustKSummary::BriefReport() const {
  std::ostringstream o;
  o << "k = " << k << " +- " << k_sigma << " (f = " << 1.0 / k << " px; median " << k_median
    << "); " << inliers << " of " << observations << " observations used, " << cannot_calibrate
    << " cannot calibrate, " << ill_conditioned << " ill-conditioned, " << outliers
    << " outliers";
  return o.str();
}

RobustKSummary EstimateKRobust(const std::vector<KeypointFrame>& frames, const Camera& cam,
                               const Skeleton& sk, const RobustKOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("robust k: ", e);
  RobustKSummary s;
  struct Obs { double k, sigma, signed_ds; };
  std::vector<Obs> obs;
  for (const auto& f : frames) {
    for (const auto& t : options.triples) {
      ++s.observations;
      const auto pts = Points(f, cam, t, nullptr);
      const auto r = pts ? SolveK(*pts, sk, t, nullptr) : std::nullopt;
      if (!r) {
        ++s.cannot_calibrate;
        continue;
      }
      const double sigma = KSigma(*pts, sk, t, r->k, options.marking_sigma_px);
      if (!(sigma <= options.max_relative_sigma * r->k)) {
        ++s.ill_conditioned;
        continue;
      }
      obs.push_back({r->k, sigma, r->signed_ds});
    }
  }
  if (obs.empty())
    ThrowInputError("no frame could calibrate k: ", s.observations, " frame/triple pairs, ",
                    s.cannot_calibrate, " cannot calibrate, ", s.ill_conditioned,
                    " too ill-conditioned (the middle segment must point clearly toward or "
                    "away from the camera while the outer two are parallel to the image)");
  // Eq. 4 takes |ds|, which biases k upward when noise is comparable to ds.
  // Over many observations of one gesture the direction of the depth change
  // is the majority's; signed values then average without that bias.
  if (options.signed_combination) {
    double sum_sign = 0;
    for (const auto& o : obs) sum_sign += o.signed_ds > 0 ? 1 : -1;
    const double majority = sum_sign >= 0 ? 1.0 : -1.0;
    for (auto& o : obs) o.k = o.k * ((o.signed_ds > 0 ? 1.0 : -1.0) * majority);
  }
  std::vector<double> ks;
  for (const auto& o : obs) ks.push_back(o.k);
  MONOCAP_CHECK(!ks.empty());
  s.k_median = Median(ks);
  std::vector<double> dev;
  for (double k : ks) dev.push_back(std::abs(k - s.k_median));
  s.spread_sigma = 1.4826 * Median(dev);
  double wsum = 0, wk = 0;
  std::vector<double> inlier_k;
  for (const auto& o : obs) {
    const double scale = std::max(s.spread_sigma, o.sigma);
    if (scale > 0 && std::abs(o.k - s.k_median) > options.outlier_threshold * scale) {
      ++s.outliers;
      continue;
    }
    const double w = 1.0 / std::max(o.sigma * o.sigma, 1e-30);
    wsum += w;
    wk += w * o.k;
    inlier_k.push_back(o.k);
  }
  s.inliers = static_cast<int>(inlier_k.size());
  MONOCAP_CHECK(s.inliers > 0);
  s.k = wk / wsum;
  if (!(s.k > 0))
    ThrowInputError("k could not be estimated: the observations' depth changes cancel out (",
                    s.inliers, " usable); mark frames where the middle segment clearly points "
                    "toward or away from the camera");
  // Standard error: the propagated one, or the inliers' own scatter, whichever is larger.
  double scatter = 0;
  for (double k : inlier_k) scatter += (k - s.k) * (k - s.k);
  const double n = s.inliers;
  const double scatter_se = n > 1 ? std::sqrt(scatter / (n - 1) / n) : 0.0;
  s.k_sigma = std::max(std::sqrt(1.0 / wsum), scatter_se);
  return s;
}

}  // namespace monocap
