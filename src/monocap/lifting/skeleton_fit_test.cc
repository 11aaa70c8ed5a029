#include "monocap/lifting/skeleton_fit.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "monocap/eval/synthetic_motion.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

using ::testing::ElementsAre;

// The spiral seen by the virtual camera at 1 px of noise, and the lengths
// it was made with.
struct Projected {
  KeypointSequence keypoints;
  Skeleton truth;
};

Projected SpiralAt1Px() {
  const GroundTruthMotion motion = MakeArmSpiralMotion();
  VirtualCameraOptions camera;
  camera.noise_px = 1.0;
  Projected p;
  p.keypoints = ProjectMotion(motion, camera).keypoints;
  p.truth = MeanSegmentLengths(motion.world);
  return p;
}

TEST(SkeletonFit, TheMotionsOwnLengthsFit) {
  const Projected p = SpiralAt1Px();
  const SkeletonFit fit = CompareSkeletonWithVideo(p.keypoints, p.truth);
  ASSERT_TRUE(fit.checked) << fit.why_not;
  EXPECT_TRUE(fit.Fits()) << fit.MisfitList();
  for (int s = 0; s < kNumSegments; ++s) EXPECT_NEAR(fit.ratio[s], 1.0, 0.12) << SegmentName(s);
  EXPECT_EQ(fit.ToJson()["checked_segments"],
            nlohmann::json({"lower_torso", "upper_torso", "right_hip", "left_hip"}));
}

TEST(SkeletonFit, HipsAndUpperTorsoMeasuredBetweenOtherPointsDoNotFit) {
  // Motion capture's proportions against a detector's points: hips 1.7
  // times, the upper torso 0.45 times what the video shows.
  const Projected p = SpiralAt1Px();
  std::array<double, kNumSegments> lengths = p.truth.Lengths();
  lengths[kRightHipSegment] *= 1.7;
  lengths[kLeftHipSegment] *= 1.7;
  lengths[kUpperTorso] *= 0.45;
  const SkeletonFit fit = CompareSkeletonWithVideo(p.keypoints, Skeleton(lengths, true));
  ASSERT_TRUE(fit.checked) << fit.why_not;
  EXPECT_FALSE(fit.Fits());
  EXPECT_THAT(fit.misfits, ElementsAre(kUpperTorso, kRightHipSegment, kLeftHipSegment));
  EXPECT_NEAR(fit.ratio[kRightHipSegment], 1.7, 0.2);
  EXPECT_NEAR(fit.ratio[kUpperTorso], 0.45, 0.06);
  EXPECT_THAT(fit.MisfitList(), ::testing::StartsWith("upper_torso 0.4"));
  const nlohmann::json j = fit.ToJson();
  EXPECT_EQ(j["misfits"], nlohmann::json({"upper_torso", "right_hip", "left_hip"}));
  EXPECT_NEAR(j["ratios"]["left_hip"].get<double>(), fit.ratio[kLeftHipSegment], 1e-12);
}

TEST(SkeletonFit, ProportionsNotUnits) {
  // The same proportions in other units (or another performer's size) fit.
  const Projected p = SpiralAt1Px();
  std::array<double, kNumSegments> lengths = p.truth.Lengths();
  for (double& l : lengths) l *= 57.0;
  EXPECT_TRUE(CompareSkeletonWithVideo(p.keypoints, Skeleton(lengths, false)).Fits());
}

TEST(SkeletonFit, TooLittleVideoIsNotChecked) {
  Projected p = SpiralAt1Px();
  p.keypoints.frames.resize(15);
  const SkeletonFit fit = CompareSkeletonWithVideo(p.keypoints, p.truth);
  EXPECT_FALSE(fit.checked);
  EXPECT_THAT(fit.why_not, ::testing::HasSubstr("fewer than four limb segments"));
  EXPECT_EQ(fit.ToJson()["checked"], false);
  EXPECT_FALSE(fit.Fits());
}

}  // namespace
}  // namespace monocap

namespace monocap {
namespace {

TEST(SkeletonFit, TheNeckAndClaviclesAreReportedNotChecked) {
  const Projected p = SpiralAt1Px();
  std::array<double, kNumSegments> lengths = p.truth.Lengths();
  lengths[kNeck] *= 2.0;
  lengths[kRightClavicle] *= 0.4;
  const SkeletonFit fit = CompareSkeletonWithVideo(p.keypoints, Skeleton(lengths, true));
  EXPECT_TRUE(fit.Fits()) << fit.MisfitList();
  EXPECT_NEAR(fit.ratio[kNeck], 2.0, 0.25);
  EXPECT_NEAR(fit.ratio[kRightClavicle], 0.4, 0.06);
}

}  // namespace
}  // namespace monocap

namespace monocap {
namespace {

TEST(SkeletonFit, ASegmentNeverSeenIsLeftOutNotTheWholeCheck) {
  // A detector that never reports the head (the nose): the neck is never
  // seen; the torso and hips are still compared.
  Projected p = SpiralAt1Px();
  for (KeypointFrame& f : p.keypoints.frames) f.joints[kHead].reset();
  std::array<double, kNumSegments> lengths = p.truth.Lengths();
  lengths[kRightHipSegment] *= 1.7;
  lengths[kLeftHipSegment] *= 1.7;
  const SkeletonFit fit = CompareSkeletonWithVideo(p.keypoints, Skeleton(lengths, true));
  ASSERT_TRUE(fit.checked) << fit.why_not;
  EXPECT_TRUE(std::isnan(fit.ratio[kNeck]));
  EXPECT_TRUE(fit.ToJson()["ratios"]["neck"].is_null());
  EXPECT_THAT(fit.misfits, ElementsAre(kRightHipSegment, kLeftHipSegment));
  // The lifting's own estimate still refuses such a sequence.
  EXPECT_THROW(EstimateLengthsFromSequence(p.keypoints, p.truth), InputError);
}

}  // namespace
}  // namespace monocap

