#include "monocap/io/person_choice.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <nlohmann/json.hpp>

#include "monocap/util/error.h"
#include "monocap/util/statistics.h"

namespace monocap {
namespace {

// Index of kLargest's choice among `people`, -1 when there is none.
int LargestPerson(const std::vector<PersonCandidate>& people) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(people.size()); ++i) {
    const PersonCandidate& c = people[i];
    if (best < 0 || std::make_pair(c.prominence, c.points) >
                        std::make_pair(people[best].prominence, people[best].points))
      best = i;
  }
  return best;
}

// The larger side of the bounding box of the present joints (0 with none).
double PersonSize(const Keypoints2D& joints) {
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const auto& j : joints)
    if (j) {
      lo = lo.cwiseMin(j->px);
      hi = hi.cwiseMax(j->px);
    }
  return lo.x() <= hi.x() ? (hi - lo).maxCoeff() : 0.0;
}

// Median image distance over the joints both have; without a common joint,
// the distance between the two sets' centroids (infinite if one is empty).
double PersonDistance(const Keypoints2D& a, const Keypoints2D& b) {
  std::vector<double> d;
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  int na = 0, nb = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (a[j]) ca += a[j]->px, ++na;
    if (b[j]) cb += b[j]->px, ++nb;
    if (a[j] && b[j]) d.push_back((a[j]->px - b[j]->px).norm());
  }
  if (!d.empty()) return MedianInPlace(d);
  if (na == 0 || nb == 0) return std::numeric_limits<double>::infinity();
  return (ca / na - cb / nb).norm();
}

}  // namespace

PersonRule PersonRuleFromName(const std::string& name) {
  if (name == "follow") return PersonRule::kFollow;
  if (name == "largest") return PersonRule::kLargest;
  ThrowInputError("unknown person rule \"", name, "\"; expected follow or largest");
}

std::string PersonRuleName(PersonRule rule) {
  return rule == PersonRule::kFollow ? "follow" : "largest";
}

std::string PersonChoiceOptions::Check() const {
  if (!(max_step > 0 && std::isfinite(max_step)))
    return "max_step must be a positive fraction of the person's size";
  if (max_gap_frames < 0) return "max_gap_frames must be >= 0";
  if (!(min_size_px > 0 && std::isfinite(min_size_px))) return "min_size_px must be positive";
  return "";
}

void PersonChoiceSummary::Add(const PersonChoiceSummary& o) {
  frames += o.frames;
  frames_with_several += o.frames_with_several;
  frames_without += o.frames_without;
  frames_left_empty += o.frames_left_empty;
  reacquired += o.reacquired;
}

nlohmann::json PersonChoiceSummary::ToJson() const {
  return {{"rule", PersonRuleName(rule)},
          {"frames", frames},
          {"frames_with_several_people", frames_with_several},
          {"frames_without_people", frames_without},
          {"frames_left_empty", frames_left_empty},
          {"reacquired", reacquired}};
}

std::vector<int> ChoosePeople(const std::vector<std::vector<PersonCandidate>>& candidates,
                              const std::vector<int>& frame_numbers,
                              const PersonChoiceOptions& o, PersonChoiceSummary* summary) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("person choice: ", e);
  if (candidates.size() != frame_numbers.size())
    ThrowInputError("person choice: ", candidates.size(), " frames of candidates for ",
                    frame_numbers.size(), " frame numbers");
  PersonChoiceSummary s;
  s.rule = o.rule;
  s.frames = static_cast<int>(candidates.size());
  std::vector<int> chosen(candidates.size(), -1);
  // The person followed: its joints, size and the frame it was last seen on.
  const Keypoints2D* followed = nullptr;
  double followed_size = 0;
  int followed_frame = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const std::vector<PersonCandidate>& people = candidates[i];
    s.frames_with_several += people.size() >= 2;
    if (people.empty()) {
      ++s.frames_without;
      continue;
    }
    int pick = -1;
    const long long gap = static_cast<long long>(frame_numbers[i]) - followed_frame;
    if (o.rule == PersonRule::kLargest || followed == nullptr) {
      pick = LargestPerson(people);
    } else if (gap > o.max_gap_frames) {
      pick = LargestPerson(people);
      ++s.reacquired;
    } else {
      // The nearest candidate, if it is within the steps the gap allows
      // (a step per frame, at most four: beyond that anyone near is as
      // likely to be someone else).
      const double allowed =
          o.max_step * static_cast<double>(std::clamp<long long>(gap, 1, 4)) * followed_size;
      double best = std::numeric_limits<double>::infinity();
      for (int c = 0; c < static_cast<int>(people.size()); ++c) {
        const double d = PersonDistance(*followed, people[c].joints);
        if (d < best) best = d, pick = c;
      }
      if (!(best <= allowed)) {
        pick = -1;
        ++s.frames_left_empty;
      }
    }
    chosen[i] = pick;
    if (pick >= 0) {
      followed = &people[pick].joints;
      followed_size = std::max(PersonSize(*followed), o.min_size_px);
      followed_frame = frame_numbers[i];
    }
  }
  if (summary) *summary = s;
  return chosen;
}

}  // namespace monocap
