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

// Every candidate has an identity and no two share one.
bool UniqueIds(const std::vector<PersonCandidate>& people) {
  std::vector<long long> ids;
  for (const PersonCandidate& c : people) {
    if (!c.track_id) return false;
    ids.push_back(*c.track_id);
  }
  std::sort(ids.begin(), ids.end());
  return std::adjacent_find(ids.begin(), ids.end()) == ids.end();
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
  if (!(max_total_step >= max_step && std::isfinite(max_total_step)))
    return "max_total_step must be a fraction of the person's size >= max_step";
  if (!(max_id_step >= max_step && std::isfinite(max_id_step)))
    return "max_id_step must be a fraction of the person's size >= max_step";
  if (!(max_id_total_step >= std::max(max_id_step, max_total_step) &&
        std::isfinite(max_id_total_step)))
    return "max_id_total_step must be a fraction of the person's size >= max_id_step and "
           ">= max_total_step";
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
  by_track_id += o.by_track_id;
  track_id_overruled += o.track_id_overruled;
}

nlohmann::json PersonChoiceSummary::ToJson() const {
  return {{"rule", PersonRuleName(rule)},
          {"frames", frames},
          {"frames_with_several_people", frames_with_several},
          {"frames_without_people", frames_without},
          {"frames_left_empty", frames_left_empty},
          {"reacquired", reacquired},
          {"frames_by_track_id", by_track_id},
          {"track_id_overruled", track_id_overruled}};
}

PersonFollower::PersonFollower(const PersonChoiceOptions& options) : options_(options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("person choice: ", e);
  summary_.rule = options.rule;
}

int PersonFollower::Choose(const std::vector<PersonCandidate>& people, int frame_number) {
  // A detector's identities are trusted once a frame has shown two people
  // with distinct ones (AlphaPose writes "idx" 0 for everyone when it does
  // not track).
  if (people.size() >= 2 && UniqueIds(people)) ids_trusted_ = true;
  if (any_frame_ && frame_number <= last_frame_number_)
    ThrowInputError("person choice: frame ", frame_number, " after frame ", last_frame_number_,
                    "; expected increasing frame numbers");
  any_frame_ = true;
  last_frame_number_ = frame_number;
  ++summary_.frames;
  summary_.frames_with_several += people.size() >= 2;
  if (people.empty()) {
    ++summary_.frames_without;
    return -1;
  }
  const long long gap = static_cast<long long>(frame_number) - followed_frame_;
  int pick = -1;
  bool fresh = true;  // a new person followed (no history to keep)
  if (options_.rule == PersonRule::kLargest || !following_) {
    pick = LargestPerson(people);
  } else if (gap > options_.max_gap_frames) {
    pick = LargestPerson(people);
    ++summary_.reacquired;
  } else {
    // Where the person followed should be now: each joint seen lately
    // (within four frames of the last sighting) moved by the velocity; the
    // nearest candidate and its distance.
    Keypoints2D predicted;
    for (int j = 0; j < kNumJoints; ++j)
      if (position_[j] && followed_frame_ - seen_frame_[j] <= 4)
        predicted[j] = Keypoint{*position_[j] + velocity_ * (frame_number - seen_frame_[j]), 1.0};
    const double root_gap = std::sqrt(static_cast<double>(gap));
    const double allowed =
        std::min(options_.max_step * root_gap, options_.max_total_step) * size_;
    int nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    std::vector<double> distance(people.size());
    for (int c = 0; c < static_cast<int>(people.size()); ++c) {
      distance[c] = PersonDistance(predicted, people[c].joints);
      if (distance[c] < best) best = distance[c], nearest = c;
    }
    // The detector's identity decides where it has one for the person
    // followed, unless that candidate is farther than any motion goes: the
    // tracker gave the id to someone else (while the performer was missed,
    // or swapping two people's ids).
    int by_id = -1;
    if (ids_trusted_ && track_id_ && UniqueIds(people))
      for (int c = 0; c < static_cast<int>(people.size()) && by_id < 0; ++c)
        if (people[c].track_id == track_id_) by_id = c;
    if (by_id >= 0 && !(distance[by_id] <= std::min(options_.max_id_step * root_gap,
                                                    options_.max_id_total_step) *
                                               size_)) {
      ++summary_.track_id_overruled;
      by_id = -1;
    }
    if (by_id >= 0) {
      pick = by_id;
      ++summary_.by_track_id;
    } else if (best <= allowed) {
      pick = nearest;
    } else {
      ++summary_.frames_left_empty;
      return -1;
    }
    fresh = false;
  }
  const Keypoints2D& seen = people[pick].joints;
  if (fresh) {
    position_.fill(std::nullopt);
    velocity_.setZero();
    size_ = std::max(PersonSize(seen), options_.min_size_px);
  } else {
    // The velocity from the joints seen at both sightings.
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
    for (int j = 0; j < kNumJoints; ++j)
      if (seen[j] && position_[j] && seen_frame_[j] == followed_frame_) {
        sum += seen[j]->px - *position_[j];
        ++n;
      }
    if (n > 0) velocity_ = sum / (n * static_cast<double>(gap));
    // A partial detection does not shrink the size at once.
    size_ = std::max({PersonSize(seen), size_ * std::pow(0.95, static_cast<double>(gap)),
                      options_.min_size_px});
  }
  for (int j = 0; j < kNumJoints; ++j)
    if (seen[j]) {
      position_[j] = seen[j]->px;
      seen_frame_[j] = frame_number;
    }
  followed_frame_ = frame_number;
  following_ = true;
  if (fresh || people[pick].track_id) track_id_ = people[pick].track_id;
  return pick;
}

std::vector<int> ChoosePeople(const std::vector<std::vector<PersonCandidate>>& candidates,
                              const std::vector<int>& frame_numbers,
                              const PersonChoiceOptions& o, PersonChoiceSummary* summary) {
  if (candidates.size() != frame_numbers.size())
    ThrowInputError("person choice: ", candidates.size(), " frames of candidates for ",
                    frame_numbers.size(), " frame numbers");
  PersonFollower follower(o);
  std::vector<int> chosen(candidates.size(), -1);
  for (size_t i = 0; i < candidates.size(); ++i)
    chosen[i] = follower.Choose(candidates[i], frame_numbers[i]);
  if (summary) *summary = follower.summary();
  return chosen;
}

}  // namespace monocap
