#include "monocap/io/person_choice.h"

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/util/error.h"

namespace monocap {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A standing figure `height` px tall with its feet at (x, y): every joint
// present, its box height x height / 4.
PersonCandidate Figure(double x, double y, double height, int points = 25) {
  PersonCandidate c;
  for (int j = 0; j < kNumJoints; ++j) {
    const double u = (j % 5) / 4.0 - 0.5, v = static_cast<double>(j) / (kNumJoints - 1);
    c.joints[j] = Keypoint{Eigen::Vector2d(x + u * height / 4, y - v * height), 1.0};
  }
  c.prominence = height * height / 4;
  c.points = points;
  return c;
}

std::vector<int> Numbers(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

TEST(PersonChoiceTest, FollowsThePerformerWhereTheLargestSwitches) {
  // The performer (A, 300 px) walks right by 6 px a frame; a passer-by (B)
  // walks left 120 px behind, growing from 200 to 400 px, and is listed first.
  const int n = 40;
  std::vector<std::vector<PersonCandidate>> frames(n);
  for (int t = 0; t < n; ++t) {
    frames[t].push_back(Figure(600 - 6 * t, 300, 200 + 5 * t));  // B
    frames[t].push_back(Figure(100 + 6 * t, 420, 300));          // A
  }
  PersonChoiceOptions largest;
  largest.rule = PersonRule::kLargest;
  PersonChoiceSummary ls;
  const std::vector<int> by_size = ChoosePeople(frames, Numbers(n), largest, &ls);
  // B is larger from frame 21 (305 px) on; at frame 20 the two are equal in
  // size and points, which goes to the first listed, B.
  for (int t = 0; t < n; ++t) EXPECT_EQ(by_size[t], t < 20 ? 1 : 0) << "frame " << t;
  EXPECT_EQ(ls.rule, PersonRule::kLargest);
  EXPECT_EQ(ls.frames_with_several, n);
  EXPECT_EQ(ls.frames_left_empty, 0);

  PersonChoiceSummary fs;
  const std::vector<int> followed = ChoosePeople(frames, Numbers(n), {}, &fs);
  for (int t = 0; t < n; ++t) EXPECT_EQ(followed[t], 1) << "frame " << t;
  EXPECT_EQ(fs.rule, PersonRule::kFollow);
  EXPECT_EQ(fs.frames, n);
  EXPECT_EQ(fs.frames_with_several, n);
  EXPECT_EQ(fs.frames_left_empty, 0);
  EXPECT_EQ(fs.reacquired, 0);
}

TEST(PersonChoiceTest, AMissedFrameIsLeftEmptyNotGivenSomeoneElse) {
  // The performer stands still at x = 300; on frames 5-7 the detector misses
  // it and sees only a bystander 150 px to the side; frame 8 is not in the
  // input at all (a gap in the numbers).
  std::vector<std::vector<PersonCandidate>> frames;
  std::vector<int> numbers;
  for (int t = 0; t < 12; ++t) {
    if (t == 8) continue;
    numbers.push_back(t);
    frames.emplace_back();
    if (t < 5 || t > 7) frames.back().push_back(Figure(300 + (t % 2), 400, 300));
    frames.back().push_back(Figure(450, 400, 280));
  }
  PersonChoiceSummary s;
  const std::vector<int> chosen = ChoosePeople(frames, numbers, {}, &s);
  EXPECT_THAT(chosen, ElementsAre(0, 0, 0, 0, 0, -1, -1, -1, 0, 0, 0));
  EXPECT_EQ(s.frames_left_empty, 3);
  EXPECT_EQ(s.frames_with_several, 8);
  EXPECT_EQ(s.reacquired, 0);
  // The old rule gives those frames the bystander's joints.
  PersonChoiceOptions largest;
  largest.rule = PersonRule::kLargest;
  EXPECT_THAT(ChoosePeople(frames, numbers, largest), ElementsAre(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0));
}

TEST(PersonChoiceTest, APersonGoneLongerThanTheGapIsReacquired) {
  // The performer leaves after frame 2; a second person is seen alone on
  // frames 3-40 at the other side of the image.
  std::vector<std::vector<PersonCandidate>> frames(41);
  for (int t = 0; t <= 2; ++t) frames[t].push_back(Figure(100, 400, 300));
  for (int t = 3; t <= 40; ++t) frames[t].push_back(Figure(500, 400, 300));
  PersonChoiceOptions o;
  o.max_gap_frames = 10;
  PersonChoiceSummary s;
  const std::vector<int> chosen = ChoosePeople(frames, Numbers(41), o, &s);
  for (int t = 0; t <= 40; ++t)
    EXPECT_EQ(chosen[t], t <= 2 || t >= 13 ? 0 : -1) << "frame " << t;
  EXPECT_EQ(s.frames_left_empty, 10);
  EXPECT_EQ(s.reacquired, 1);
}

TEST(PersonChoiceTest, ReachesThroughAShortGapAndFramesWithoutAnyone) {
  // A runner moving 20 px a frame (a 300 px person: 0.07 of its size) is
  // not seen on frames 3 and 4 (no one is): found again on frame 5, 60 px on.
  std::vector<std::vector<PersonCandidate>> frames(8);
  for (int t = 0; t < 8; ++t) {
    if (t != 3 && t != 4) frames[t].push_back(Figure(100 + 20 * t, 400, 300));
    frames[t].push_back(Figure(560, 380, 250));
  }
  PersonChoiceSummary s;
  const std::vector<int> chosen = ChoosePeople(frames, Numbers(8), {}, &s);
  EXPECT_THAT(chosen, ElementsAre(0, 0, 0, -1, -1, 0, 0, 0));
  EXPECT_EQ(s.frames_left_empty, 2);
  EXPECT_EQ(s.frames_without, 0);
  frames[3].clear();
  frames[4].clear();
  EXPECT_THAT(ChoosePeople(frames, Numbers(8), {}, &s), ElementsAre(0, 0, 0, -1, -1, 0, 0, 0));
  EXPECT_EQ(s.frames_without, 2);
  EXPECT_EQ(s.frames_left_empty, 0);
}

TEST(PersonChoiceTest, TwoMissedFramesBesideABystanderDoNotSwitchThePerson) {
  // The bystander stands 0.25 of the performer's size (75 px of 300) to the
  // side; the detector misses the performer on frames 3 and 4, then on 6-9.
  std::vector<std::vector<PersonCandidate>> frames(12);
  for (int t = 0; t < 12; ++t) {
    if (t != 3 && t != 4 && (t < 6 || t > 9)) frames[t].push_back(Figure(300, 400, 300));
    frames[t].push_back(Figure(375, 400, 300));
  }
  frames[0][0].prominence += 1;  // the performer is the larger on frame 0
  PersonChoiceSummary s;
  EXPECT_THAT(ChoosePeople(frames, Numbers(12), {}, &s),
              ElementsAre(0, 0, 0, -1, -1, 0, -1, -1, -1, -1, 0, 0));
  EXPECT_EQ(s.frames_left_empty, 6);
}

TEST(PersonChoiceTest, APartialDetectionDoesNotShrinkTheSize) {
  // A runner moving 15 px a frame (0.05 of its 300 px) is seen as head and
  // shoulders alone (a box of about 0.2 of its size) on frame 4.
  std::vector<std::vector<PersonCandidate>> frames(10);
  for (int t = 0; t < 10; ++t) {
    frames[t].push_back(Figure(100 + 15 * t, 400, 300));
    frames[t].push_back(Figure(560, 380, 250));
    if (t == 4)
      for (int j = 0; j < kNumJoints; ++j)
        if (j < 10) frames[t][0].joints[j].reset();
  }
  // The jitter of a detector: the next frame's points 12 px off.
  for (auto& j : frames[5][0].joints) j->px.y() += 12;
  PersonChoiceSummary s;
  EXPECT_THAT(ChoosePeople(frames, Numbers(10), {}, &s), ::testing::Each(0));
  EXPECT_EQ(s.frames_left_empty, 0);
}

TEST(PersonChoiceTest, APersonWithNoJointIsNoCandidateAndFramesMustIncrease) {
  std::vector<std::vector<PersonCandidate>> frames(2);
  frames[0].push_back(Figure(300, 400, 300));
  frames[1].push_back(Figure(302, 400, 300));
  EXPECT_THAT(ChoosePeople(frames, {0, 1}, {}), ElementsAre(0, 0));
  try {
    ChoosePeople(frames, {5, 5}, {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("frame 5 after frame 5; expected increasing frame numbers"));
  }
  PersonFollower follower({});
  EXPECT_EQ(follower.Choose({}, 0), -1);
  EXPECT_EQ(follower.summary().frames_without, 1);
}

TEST(PersonChoiceTest, TheDetectorsOwnIdentitiesDecideWhereItHasThem) {
  // The performer (id 7) moves 100 px on frame 2 (its id says it is still
  // it; the distance alone would lose it) while a bystander (id 9) stands
  // where it was; on frame 3 only the bystander is seen (its id is not the
  // performer's, and it is too far from where the performer went).
  std::vector<std::vector<PersonCandidate>> frames(5);
  const double x[5] = {300, 302, 402, 0, 404};
  for (int t = 0; t < 5; ++t) {
    frames[t].push_back(Figure(300, 400, 280));
    frames[t].back().track_id = 9;
    if (t == 3) continue;
    frames[t].push_back(Figure(x[t], 400, 300));
    frames[t].back().track_id = 7;
  }
  PersonChoiceSummary s;
  EXPECT_THAT(ChoosePeople(frames, Numbers(5), {}, &s), ElementsAre(1, 1, 1, -1, 1));
  EXPECT_EQ(s.by_track_id, 3);
  EXPECT_EQ(s.frames_left_empty, 1);
  // Without the ids frame 2 has the bystander within reach, the performer not.
  for (auto& f : frames)
    for (auto& c : f) c.track_id.reset();
  EXPECT_THAT(ChoosePeople(frames, Numbers(5), {}, &s), ElementsAre(1, 1, 0, 0, 0));
  EXPECT_EQ(s.by_track_id, 0);
}

TEST(PersonChoiceTest, AnIdPassedToSomeoneElseIsOverruledByTheDistance) {
  // The performer (id 7) walks right at 5 px a frame, a bystander (id 9)
  // stands 250 px to its right; on frame 3 the detector's tracker swaps
  // their ids. The performer's id is now on a candidate farther than any
  // motion goes while a candidate is where the performer should be: the
  // distance decides, the performer's new id (9) is adopted and decides
  // from then on.
  std::vector<std::vector<PersonCandidate>> frames(7);
  for (int t = 0; t < 7; ++t) {
    frames[t].push_back(Figure(550, 400, 290));
    frames[t].back().track_id = t < 3 ? 9 : 7;
    frames[t].push_back(Figure(300 + 5 * t, 400, 300));
    frames[t].back().track_id = t < 3 ? 7 : 9;
  }
  PersonChoiceSummary s;
  EXPECT_THAT(ChoosePeople(frames, Numbers(7), {}, &s), ElementsAre(1, 1, 1, 1, 1, 1, 1));
  EXPECT_EQ(s.track_id_overruled, 1);
  EXPECT_EQ(s.by_track_id, 5);  // frames 1, 2 and 4 to 6
  EXPECT_EQ(s.ToJson()["track_id_overruled"], 1);
  // The performer missed on frame 3, its id given to the bystander: the
  // frame is left empty, not given to the bystander; on frame 4 the
  // performer is back (with id 9) and followed by the distance.
  frames[3].pop_back();
  frames[3].push_back(Figure(100, 400, 300));
  frames[3].back().track_id = 5;
  EXPECT_THAT(ChoosePeople(frames, Numbers(7), {}, &s), ElementsAre(1, 1, 1, -1, 1, 1, 1));
  EXPECT_EQ(s.track_id_overruled, 2);  // frames 3 and 4: id 7 is the bystander's
  EXPECT_EQ(s.frames_left_empty, 1);
  EXPECT_EQ(s.by_track_id, 4);  // frames 1, 2, 5 and 6
  // A lone candidate with the followed id, 1.5 of its size from where the
  // performer was (a camera cut): farther than any motion goes, left empty.
  std::vector<std::vector<PersonCandidate>> cut(3);
  for (int t = 0; t < 3; ++t) {
    cut[t].push_back(Figure(t < 2 ? 100 : 550, 400, 300));
    cut[t].back().track_id = 4;
    if (t == 0) {
      cut[t].push_back(Figure(400, 400, 250));  // a second id once: the ids are trusted
      cut[t].back().track_id = 6;
    }
  }
  EXPECT_THAT(ChoosePeople(cut, Numbers(3), {}, &s), ElementsAre(0, 0, -1));
  EXPECT_EQ(s.track_id_overruled, 1);
  // Options: the id's reach is at least the distance's.
  PersonChoiceOptions o;
  o.max_id_step = 0.1;
  EXPECT_THAT(o.Check(), HasSubstr("max_id_step"));
  o = {};
  o.max_id_total_step = 0.4;
  EXPECT_THAT(o.Check(), HasSubstr("max_id_total_step"));
  o = {};
  o.max_total_step = 2;  // the distance reaching farther than the id
  EXPECT_THAT(o.Check(), HasSubstr("max_id_total_step"));
}

TEST(PersonChoiceTest, IdentitiesThatDoNotTrackAreIgnoredAndANewIdIsAdopted) {
  // AlphaPose without its tracker writes "idx" 0 for everyone: the same id
  // for the performer (listed second, walking right) and the bystander, so
  // the ids never decide and the distance does.
  std::vector<std::vector<PersonCandidate>> frames(6);
  for (int t = 0; t < 6; ++t) {
    frames[t].push_back(Figure(560, 380, 250));
    frames[t].push_back(Figure(100 + 10 * t, 400, 300));
    for (auto& c : frames[t]) c.track_id = 0;
  }
  frames[3].erase(frames[3].begin() + 1);  // the performer missed: the bystander alone, id 0
  PersonChoiceSummary s;
  EXPECT_THAT(ChoosePeople(frames, Numbers(6), {}, &s), ElementsAre(1, 1, 1, -1, 1, 1));
  EXPECT_EQ(s.by_track_id, 0);
  // A tracker that gives the performer a new id (7, then 8 from frame 2):
  // the distance finds it, and its new id decides from then on.
  for (int t = 0; t < 6; ++t) {
    if (t == 3) frames[t].insert(frames[t].begin() + 1, Figure(130, 400, 300));
    frames[t][0].track_id = 9;
    frames[t][1].track_id = t < 2 ? 7 : 8;
  }
  frames[5][1] = Figure(240, 400, 300);  // a jump (0.3 of its size) only the id can follow
  frames[5][1].track_id = 8;
  EXPECT_THAT(ChoosePeople(frames, Numbers(6), {}, &s), ElementsAre(1, 1, 1, 1, 1, 1));
  EXPECT_EQ(s.by_track_id, 4);  // frames 1, 3, 4 and 5 (frame 2: the distance)
}

TEST(PersonChoiceTest, LargestTiesGoToMorePointsThenTheFirstListed) {
  std::vector<std::vector<PersonCandidate>> frames(1);
  frames[0] = {Figure(100, 400, 300, 20), Figure(400, 400, 300, 22), Figure(600, 400, 300, 22)};
  EXPECT_THAT(ChoosePeople(frames, {0}, {}), ElementsAre(1));
  frames[0][0].points = 22;
  EXPECT_THAT(ChoosePeople(frames, {0}, {}), ElementsAre(0));
}

TEST(PersonChoiceTest, OptionsAndNamesAreChecked) {
  EXPECT_EQ(PersonChoiceOptions{}.Check(), "");
  PersonChoiceOptions o;
  o.max_step = 0;
  EXPECT_THAT(o.Check(), HasSubstr("max_step"));
  o = {};
  o.max_gap_frames = -1;
  EXPECT_THAT(o.Check(), HasSubstr("max_gap_frames"));
  o = {};
  o.max_total_step = 0.1;
  EXPECT_THAT(o.Check(), HasSubstr("max_total_step"));
  o = {};
  o.min_size_px = 0;
  EXPECT_THAT(o.Check(), HasSubstr("min_size_px"));
  EXPECT_THROW(PersonFollower{o}, InputError);
  EXPECT_THROW(ChoosePeople({{}}, {0, 1}, {}), InputError);
  EXPECT_EQ(PersonRuleFromName("follow"), PersonRule::kFollow);
  EXPECT_EQ(PersonRuleName(PersonRule::kLargest), "largest");
  try {
    PersonRuleFromName("biggest");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected follow or largest"));
  }
  PersonChoiceSummary s;
  s.frames_left_empty = 2;
  EXPECT_EQ(s.ToJson()["frames_left_empty"], 2);
  EXPECT_EQ(s.ToJson()["rule"], "follow");
}

}  // namespace
}  // namespace monocap
