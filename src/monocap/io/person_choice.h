// Which person of a multi-person detector's output is the performer, frame by
// frame (OpenPose folders, COCO JSON): docs/formats.md, "Several people".
//
// Conventions: pixels, origin top-left; a candidate's joints are already
// mapped to our 16 joints (std::nullopt = absent); frames are given in
// increasing frame number, and the numbers' gaps count as frames.
//
// - kLargest: in every frame on its own, the candidate of largest
//   prominence (bounding-box area of its confident keypoints; COCO results:
//   the detector's score), ties to more keypoints, then to the first listed.
//   OpenPose does not follow identities, so with two people of similar size
//   this can switch between them from one frame to the next.
// - kFollow (the default): the person of the first frame that has anyone is
//   chosen by kLargest; in each later frame, the candidate nearest to where
//   the person followed is predicted (each joint's last position, moved by
//   the person's last velocity: the mean displacement of its joints between
//   its last two sightings), by the median over their common joints of the
//   image distance, is taken when that is within max_step x sqrt(gap) of
//   the followed person's size, at most max_total_step (gap: frames since it
//   was last seen; size: the larger side of its joints' bounding box, never
//   shrinking by more than 5% a frame, so one partial detection does not
//   shrink it). When no candidate is that near, the frame is left without a
//   person rather than given someone else's joints, for up to
//   max_gap_frames frames; after that the followed person is taken as gone
//   and kLargest chooses again (re-acquired). Images whose numbers are far
//   apart (a COCO dataset of unrelated images) are each chosen by kLargest.
//   Where the detector tracks identities itself (a candidate's track_id):
//   once some frame has shown two people with distinct ids (a detector that
//   does not track may give everyone the same id), a frame whose
//   candidates all have distinct ids, one of them the followed person's, is
//   decided by the id (through a crossing, a missed frame or a fast
//   movement), unless that candidate is farther from the prediction than
//   max_id_step x sqrt(gap) of the size (at most max_id_total_step): the
//   tracker has passed the id to someone else (track_id_overruled).
//   Otherwise (the id not there, a new id for the same person, the id
//   overruled) the distance decides as above (leaving the frame empty when
//   no one is near), and the person taken brings its id.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "monocap/skeleton/keypoints.h"

namespace monocap {

enum class PersonRule { kFollow, kLargest };
// "follow", "largest". InputError listing the valid names for anything else.
PersonRule PersonRuleFromName(const std::string& name);
std::string PersonRuleName(PersonRule rule);

struct PersonCandidate {
  Keypoints2D joints;      // mapped to our joints
  double prominence = 0;   // kLargest's criterion: box area or score
  int points = 0;          // confident keypoints in the input (ties)
  // The detector's own identity for the person, when it tracks people
  // (OpenPose's person_id >= 0, COCO results' track_id or idx).
  std::optional<long long> track_id;
};

struct PersonChoiceOptions {
  PersonRule rule = PersonRule::kFollow;
  // Largest distance of the nearest candidate from the prediction, as a
  // fraction of the followed person's size, still taken for the same
  // person: max_step for one frame, growing as sqrt(gap), at most
  // max_total_step (a runner at 30 frames/s moves about 0.06 of its height
  // a frame, mostly predicted by its velocity; two people side by side
  // stand about 0.25 apart).
  double max_step = 0.15;
  double max_total_step = 0.2;
  // Where the detector tracks identities: the farthest from the prediction
  // the candidate of the followed person's id is still taken for it (as
  // above, growing as sqrt(gap), at most max_id_total_step); farther, the id
  // has passed to someone else and the distance decides.
  double max_id_step = 0.5;
  double max_id_total_step = 1.0;
  // The most frames a followed person may be unseen before kLargest
  // chooses again.
  int max_gap_frames = 30;
  // The smallest size used to normalise distances, pixels (a person seen
  // by one or two keypoints has a box of nearly no size).
  double min_size_px = 20;
  std::string Check() const;
};

// What the choice did over a sequence (kFollow's counts are 0 for kLargest).
struct PersonChoiceSummary {
  PersonRule rule = PersonRule::kFollow;
  int frames = 0;
  int frames_with_several = 0;  // frames with two or more candidates
  int frames_without = 0;       // frames with no candidate at all
  int frames_left_empty = 0;    // kFollow: candidates, but none near the person followed
  int reacquired = 0;           // kFollow: times kLargest chose again after a gap
  int by_track_id = 0;          // kFollow: frames decided by the detector's identities
  int track_id_overruled = 0;   // kFollow: frames whose id was someone else's (too far)
  void Add(const PersonChoiceSummary& other);
  nlohmann::json ToJson() const;
};

// kFollow (or kLargest) frame by frame, in increasing frame number: what a
// reader that streams its frames uses.
class PersonFollower {
 public:
  explicit PersonFollower(const PersonChoiceOptions& options);  // InputError if !Check()
  // The candidate taken in frame `frame_number` (an index into `people`,
  // in input order), or -1 for none. InputError if frame numbers do not
  // increase.
  int Choose(const std::vector<PersonCandidate>& people, int frame_number);
  const PersonChoiceSummary& summary() const { return summary_; }

 private:
  PersonChoiceOptions options_;
  PersonChoiceSummary summary_;
  bool following_ = false;
  bool any_frame_ = false;
  int last_frame_number_ = 0;
  // The person followed: each joint's last position and the frame it was
  // seen in, its velocity (pixels a frame), its size and last sighting.
  std::array<std::optional<Eigen::Vector2d>, kNumJoints> position_;
  std::array<int, kNumJoints> seen_frame_{};
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();
  double size_ = 0;
  int followed_frame_ = 0;
  std::optional<long long> track_id_;  // the detector's id of the person followed
  bool ids_trusted_ = false;           // some frame had two people of distinct ids
};

// The candidate taken in each frame (an index into that frame's candidates),
// or -1 for none: PersonFollower over the frames. `candidates[i]` are frame
// `frame_numbers[i]`'s, in input order; frame numbers increase.
std::vector<int> ChoosePeople(const std::vector<std::vector<PersonCandidate>>& candidates,
                              const std::vector<int>& frame_numbers,
                              const PersonChoiceOptions& options,
                              PersonChoiceSummary* summary = nullptr);

}  // namespace monocap
