#include "monocap/tracking/ensemble_tracker.h"

#include <algorithm>
#include <limits>

#include "monocap/util/error.h"
#include "monocap/util/parallel.h"

namespace monocap {

std::string EnsembleOptions::Check() const {
  if (members < 1) return StrCat("ensemble members: ", members, "; expected 1 or more");
  if (members == 2)
    return "ensemble members: 2; two members are always equally far from their median, so the "
           "median cannot choose between them: expected 1, or 3 or more";
  if (static_cast<int>(pixel_budgets.size()) < members)
    return StrCat("ensemble members: ", members, "; at most ", pixel_budgets.size(),
                            " (one coarse pixel budget each)");
  for (int b : pixel_budgets)
    if (b < 1) return StrCat("ensemble pixel budget ", b, "; expected 1 or more");
  if (num_threads == 0 || num_threads < -1) return "ensemble threads must be -1 (every core) or >= 1";
  return {};
}

EnsembleTracker::EnsembleTracker(const cv::Mat& first_frame, const InitFile& init,
                                 const Camera& camera, const TrackerOptions& options,
                                 const InitialBodyOptions& body_options,
                                 const EnsembleOptions& ensemble)
    : ensemble_(ensemble) {
  if (const std::string e = ensemble.Check(); !e.empty()) ThrowInputError(e);
  if (ensemble.members > 1 && options.pixel_budget <= 0)
    ThrowInputError("ensemble of ", ensemble.members, ": the members differ in the fast search's "
                    "pixel budget, so they need the fast search (pixel budget > 0)");
  // Member 0 keeps the options' budget; the others take the listed budgets
  // in order, each budget once (a repeat would only duplicate a member).
  std::vector<int> budgets = {options.pixel_budget};
  for (int b : ensemble.pixel_budgets) {
    if (static_cast<int>(budgets.size()) == ensemble.members) break;
    if (std::find(budgets.begin(), budgets.end(), b) == budgets.end()) budgets.push_back(b);
  }
  if (static_cast<int>(budgets.size()) < ensemble.members)
    ThrowInputError("ensemble of ", ensemble.members, ": only ", budgets.size(),
                    " different pixel budgets with the tracker's own (", options.pixel_budget, ")");
  members_.reserve(ensemble.members);
  for (int k = 0; k < ensemble.members; ++k) {
    TrackerOptions o = options;
    o.pixel_budget = budgets[k];
    members_.emplace_back(first_frame, init, camera, o, body_options);
  }
}

std::vector<int> EnsembleTracker::PixelBudgets() const {
  std::vector<int> out;
  for (const Tracker& m : members_) out.push_back(m.options().pixel_budget);
  return out;
}

TrackedFrame EnsembleTracker::Track(const cv::Mat& frame, int index, EnsembleChoice* choice) {
  const int k = size();
  std::vector<TrackedFrame> tracked(k);
  // Members are independent: each writes only its own result.
  ParallelFor(0, k, ensemble_.num_threads, [&](int b, int e) {
    for (int m = b; m < e; ++m) tracked[m] = members_[m].Track(frame, index);
  }, 1);
  EnsembleChoice c;
  if (k > 1) {
    std::array<Eigen::Vector2d, kNumJoints> median;
    std::vector<double> xs(k), ys(k);
    for (int j = 0; j < kNumJoints; ++j) {
      for (int m = 0; m < k; ++m) {
        xs[m] = tracked[m].lifted.joints[j].image.x();
        ys[m] = tracked[m].lifted.joints[j].image.y();
      }
      // The median of an even count: the mean of the middle two.
      auto mid = [k](std::vector<double>& v) {
        std::sort(v.begin(), v.end());
        return k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
      };
      median[j] = Eigen::Vector2d(mid(xs), mid(ys));
    }
    double best = std::numeric_limits<double>::infinity();
    for (int m = 0; m < k; ++m) {
      double sum = 0;
      for (int j = 0; j < kNumJoints; ++j) {
        const double d = (tracked[m].lifted.joints[j].image - median[j]).norm();
        sum += d;
        c.spread_px[j] += d / k;
      }
      if (sum < best) {
        best = sum;
        c.chosen = m;
      }
    }
  }
  TrackedFrame out = std::move(tracked[c.chosen]);
  ++frames_;
  double sum = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    poor_joints_ += out.tracks[j].poor;
    sum += out.tracks[j].match_distance;
  }
  distance_sum_ += sum / kNumJoints;
  if (choice) *choice = c;
  return out;
}

TrackSummary EnsembleTracker::summary() const {
  TrackSummary s;
  s.frames = frames_;
  s.poor_joints = poor_joints_;
  s.mean_match_distance = frames_ > 0 ? distance_sum_ / frames_ : 0.0;
  s.root_scale_first = members_.front().summary().root_scale_first;
  for (const Tracker& m : members_) s.candidates += m.summary().candidates;
  return s;
}

}  // namespace monocap
