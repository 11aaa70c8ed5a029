// Temporal filtering of 2D keypoints (and of any per-frame signal).
//
// Conventions: a signal is a sequence of samples at a fixed frame rate;
// missing samples (std::nullopt joints) split it into runs that are filtered
// separately. Units are those of the input (pixels for keypoints).
// - Gaussian: zero-phase, offline; sigma in frames; window +-3 sigma,
//   truncated (renormalised) at run ends.
// - One-Euro (Casiez et al. 2012): causal, for streaming; cutoff in Hz.
#pragma once

#include <string>
#include <vector>

#include "monocap/skeleton/keypoints.h"

namespace monocap {

enum class SmoothingMethod { kNone, kGaussian, kOneEuro };
std::string SmoothingMethodName(SmoothingMethod m);
SmoothingMethod SmoothingMethodFromName(const std::string& name);  // InputError if unknown

struct SmoothingOptions {
  SmoothingMethod method = SmoothingMethod::kNone;
  double gaussian_sigma_frames = 1.0;
  double one_euro_min_cutoff_hz = 1.5;
  double one_euro_beta = 0.05;
  double one_euro_derivative_cutoff_hz = 1.0;
  std::string Check() const;
  std::string Describe() const;  // for metadata
};

// Zero-phase Gaussian smoothing of one run of samples.
std::vector<double> GaussianSmooth(const std::vector<double>& x, double sigma);

class OneEuroFilter {
 public:
  OneEuroFilter(double min_cutoff_hz, double beta, double derivative_cutoff_hz);
  double Filter(double x, double dt);
  void Reset() { initialised_ = false; }

 private:
  double min_cutoff_, beta_, d_cutoff_;
  bool initialised_ = false;
  double x_prev_ = 0, dx_prev_ = 0;
};

// Filters every joint's x and y over the sequence (frames assumed
// consecutive at sequence.fps; a gap in `index` starts a new run).
KeypointSequence SmoothKeypoints(const KeypointSequence& sequence, const SmoothingOptions& options);

}  // namespace monocap
