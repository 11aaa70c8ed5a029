#include "monocap/lifting/smoothing.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "monocap/util/error.h"

namespace monocap {

std::string SmoothingMethodName(SmoothingMethod m) {
  switch (m) {
    case SmoothingMethod::kNone: return "none";
    case SmoothingMethod::kGaussian: return "gaussian";
    case SmoothingMethod::kOneEuro: return "one-euro";
  }
  return "?";
}

SmoothingMethod SmoothingMethodFromName(const std::string& name) {
  if (name == "none") return SmoothingMethod::kNone;
  if (name == "gaussian") return SmoothingMethod::kGaussian;
  if (name == "one-euro") return SmoothingMethod::kOneEuro;
  ThrowInputError("unknown smoothing '", name, "'; expected none, gaussian or one-euro");
}

std::string SmoothingOptions::Check() const {
  // Its support, 3 sigma, is counted in frames (an int): at most 100 000.
  if (method == SmoothingMethod::kGaussian &&
      !(gaussian_sigma_frames > 0 && gaussian_sigma_frames <= 100'000))
    return "gaussian sigma must be positive and at most 100000 frames";
  if (method == SmoothingMethod::kOneEuro &&
      !(one_euro_min_cutoff_hz > 0 && one_euro_beta >= 0 && one_euro_derivative_cutoff_hz > 0))
    return "one-euro cutoffs must be positive and beta >= 0";
  return {};
}

std::string SmoothingOptions::Describe() const {
  std::ostringstream o;
  o << SmoothingMethodName(method);
  if (method == SmoothingMethod::kGaussian) o << " sigma=" << gaussian_sigma_frames << " frames";
  if (method == SmoothingMethod::kOneEuro)
    o << " min_cutoff=" << one_euro_min_cutoff_hz << " Hz beta=" << one_euro_beta
      << " d_cutoff=" << one_euro_derivative_cutoff_hz << " Hz";
  return o.str();
}

std::vector<double> GaussianSmooth(const std::vector<double>& x, double sigma) {
  const int n = static_cast<int>(x.size());
  const int half = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<double> w(2 * half + 1);
  for (int i = -half; i <= half; ++i) w[i + half] = std::exp(-0.5 * i * i / (sigma * sigma));
  std::vector<double> y(n);
  for (int t = 0; t < n; ++t) {
    double sum = 0, wsum = 0;
    for (int i = std::max(0, t - half); i <= std::min(n - 1, t + half); ++i) {
      sum += w[i - t + half] * x[i];
      wsum += w[i - t + half];
    }
    y[t] = sum / wsum;
  }
  return y;
}

OneEuroFilter::OneEuroFilter(double min_cutoff_hz, double beta, double d_cutoff_hz)
    : min_cutoff_(min_cutoff_hz), beta_(beta), d_cutoff_(d_cutoff_hz) {}

double OneEuroFilter::Filter(double x, double dt) {
  auto alpha = [dt](double cutoff) {
    const double tau = 1.0 / (2 * std::numbers::pi * cutoff);
    return 1.0 / (1.0 + tau / dt);
  };
  if (!initialised_) {
    initialised_ = true;
    x_prev_ = x;
    dx_prev_ = 0;
    return x;
  }
  const double dx = (x - x_prev_) / dt;
  const double ad = alpha(d_cutoff_);
  const double dx_hat = ad * dx + (1 - ad) * dx_prev_;
  const double a = alpha(min_cutoff_ + beta_ * std::abs(dx_hat));
  const double x_hat = a * x + (1 - a) * x_prev_;
  x_prev_ = x_hat;
  dx_prev_ = dx_hat;
  return x_hat;
}

KeypointSequence SmoothKeypoints(const KeypointSequence& seq, const SmoothingOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("smoothing: ", e);
  KeypointSequence out = seq;
  if (o.method == SmoothingMethod::kNone) return out;
  const double dt = 1.0 / (seq.fps > 0 ? seq.fps : 30.0);
  const int n = static_cast<int>(seq.frames.size());
  for (int j = 0; j < kNumJoints; ++j) {
    int t = 0;
    while (t < n) {
      // A run: consecutive frames with the joint present.
      if (!seq.frames[t].joints[j]) {
        ++t;
        continue;
      }
      int end = t + 1;
      while (end < n && seq.frames[end].joints[j] &&
             seq.frames[end].index == seq.frames[end - 1].index + 1)
        ++end;
      for (int axis = 0; axis < 2; ++axis) {
        std::vector<double> x;
        for (int i = t; i < end; ++i) x.push_back(seq.frames[i].joints[j]->px[axis]);
        std::vector<double> y;
        if (o.method == SmoothingMethod::kGaussian) {
          y = GaussianSmooth(x, o.gaussian_sigma_frames);
        } else {
          OneEuroFilter f(o.one_euro_min_cutoff_hz, o.one_euro_beta,
                          o.one_euro_derivative_cutoff_hz);
          for (double v : x) y.push_back(f.Filter(v, dt));
        }
        for (int i = t; i < end; ++i) out.frames[i].joints[j]->px[axis] = y[i - t];
      }
      t = end;
    }
  }
  return out;
}

}  // namespace monocap
