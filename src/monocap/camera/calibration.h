// Calibrating k = T(dz)/dz = 1/f from three linked segments (paper §3.3.2).
//
// Conventions (METHOD.md §2.1): in a calibration frame the segments ab and
// cd are parallel to the image plane and bc is not. With centred image
// points and s_ab = L_ab / |a'b'|, s_cd = L_cd / |c'd'| (Eq. 3):
//   dz^2 = L_bc^2 - (s_cd c'_u - s_ab b'_u)^2 - (s_cd c'_v - s_ab b'_v)^2,
//   k = |s_cd - s_ab| / |dz|                                      (Eq. 4).
// A frame with dz^2 <= 0, or s_cd == s_ab, cannot calibrate: CalibrateK
// throws InputError saying why (never returns a number for it).
// Lengths are in skeleton units; k is in 1/pixels (unit-free lengths).
#pragma once

#include <string>
#include <vector>

#include "monocap/camera/camera.h"
#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

// Three linked segments a-b, b-c, c-d: ab's child joint is bc's parent and
// bc's child joint is cd's parent.
struct LinkedSegments {
  int ab = kRightClavicle;  // the paper's §6 choice: right clavicle,
  int bc = kRightUpperArm;  // right upper arm,
  int cd = kRightLowerArm;  // right lower arm
  std::string Check() const;  // empty if the three are linked
  std::string Name() const;   // "right_clavicle,right_upper_arm,right_lower_arm"
};
LinkedSegments ParseLinkedSegments(const std::string& comma_separated);
// Every linked triple of the skeleton (the arms, the legs, the spine).
std::vector<LinkedSegments> AllLinkedTriples();

struct KCalibration {
  double k = 0.0;
  double dz = 0.0;    // |dz| of bc, skeleton units
  double s_ab = 0.0;
  double s_cd = 0.0;
  double signed_ds = 0.0;  // s_cd - s_ab (negative: c nearer than b)
  // 1-sigma error of k from per-joint marking noise `marking_sigma_px`
  // (first-order propagation through Eq. 3-4).
  double k_sigma = 0.0;
};

// One frame, one triple (the paper). Throws InputError naming the frame
// and the segments when the frame cannot calibrate.
KCalibration CalibrateK(const KeypointFrame& frame, const Camera& camera_geometry,
                        const Skeleton& skeleton, const LinkedSegments& segments = {},
                        double marking_sigma_px = 1.0);

struct RobustKOptions {
  std::vector<LinkedSegments> triples = {LinkedSegments{}};
  double marking_sigma_px = 1.0;
  // Observations whose predicted k error exceeds this fraction of k are
  // ill-conditioned (bc nearly parallel to the image) and left out.
  double max_relative_sigma = 3.0;
  // Combine signed depth changes (the majority's direction) rather than
  // Eq. 4's absolute values, which are biased upward under noise. Assumes
  // the observations show one consistent gesture (c nearer than b, or
  // farther, in most of them).
  bool signed_combination = true;
  // Outliers: further than this many robust standard deviations from the median.
  double outlier_threshold = 3.0;
  std::string Check() const;
};

struct RobustKSummary {
  double k = 0.0;          // inverse-variance weighted mean of the inliers
  double k_median = 0.0;
  double k_sigma = 0.0;    // standard error of k (from the inliers' spread
                           // and their propagated marking error, the larger)
  double spread_sigma = 0.0;  // 1.4826 * MAD of the usable observations
  int observations = 0;    // frame x triple pairs tried
  int cannot_calibrate = 0;  // dz^2 <= 0 or equal scales
  int ill_conditioned = 0;
  int outliers = 0;
  int inliers = 0;
  std::string BriefReport() const;
};

// Many frames and triples: each (frame, triple) gives a k by Eq. 3-4; those
// that cannot calibrate or are ill-conditioned are counted and dropped, the
// rest are combined robustly (median, MAD outlier rejection, then weighted
// mean). Throws InputError when no observation is usable.
RobustKSummary EstimateKRobust(const std::vector<KeypointFrame>& frames,
                               const Camera& camera_geometry, const Skeleton& skeleton,
                               const RobustKOptions& options = {});

}  // namespace monocap
