// Does a skeleton file fit the video? Its segment lengths against the
// lengths the video itself shows (EstimateLengthsFromSequence).
//
// Conventions: a segment's `ratio` is the file's length over the video's
// estimate, both after scaling so that the median ratio of the eight limb
// segments (upper and lower arms, thighs, shins) is 1: the check is of
// proportions, not of units or of the performer's size. A checked segment
// (the torso's two and the hips: those between the joints detectors derive)
// whose ratio is outside [low, high] does not fit; every ratio is reported.
// The neck and the clavicles are not checked: short, their estimates
// scatter by 30% with the motions' own lengths (xia's 1.44 and 0.70 over the
// lifting table's motions, session 22), as do their detectors' points (a
// head from the ears or the nose). The typical misfit is a
// skeleton measured between other points than the input's: a detector's
// pelvis is the midpoint of its hips and its neck base the midpoint of its
// shoulders (docs/formats.md), where motion capture's (CMU's) pelvis lies
// about 10 cm above the hips: the hip segments then come out about 1.7
// times too long and the upper torso less than half as long as the file's.
// The estimate only ever under-estimates a length seen foreshortened in
// every frame, so a segment never seen across the image shows a ratio
// above 1: over the lifting table's 13 motions at 0 and 45 deg with their
// own lengths the checked segments stayed within 0.80-1.35, where CMU's
// lengths against a detector's points give 0.52 (both torso segments) and
// 1.65-1.68 (the hips).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

struct SkeletonFitOptions {
  double low = 0.6;    // a checked segment's ratio below this does not fit
  double high = 1.5;   // nor one above this
  int min_frames = 20;  // fewer frames with the segment's two joints: not measured
  std::vector<int> checked_segments = {kLowerTorso, kUpperTorso, kRightHipSegment,
                                       kLeftHipSegment};
  std::string Check() const;
};

struct SkeletonFit {
  bool checked = false;        // false: why_not says why nothing was compared
  std::string why_not;
  std::array<double, kNumSegments> ratio{};  // NaN where not measured
  std::vector<int> misfits;    // checked segments whose ratio is outside [low, high]
  SkeletonFitOptions options;

  bool Fits() const { return checked && misfits.empty(); }
  // "right_hip 1.69, upper_torso 0.43" (the misfits, in segment order).
  std::string MisfitList() const;
  // {"checked", "ratios": {segment: ratio or null}, "checked_segments",
  // "misfits": [...], "low", "high"} or {"checked": false, "why_not"}.
  nlohmann::json ToJson() const;
};

// The file's proportions against the video's (`keypoints`: the 2D input,
// `skeleton`: the lengths to be used). Never throws for the keypoints' sake:
// a sequence too short or too degenerate to estimate from gives checked =
// false and the reason.
SkeletonFit CompareSkeletonWithVideo(const KeypointSequence& keypoints, const Skeleton& skeleton,
                                     const SkeletonFitOptions& options = {});

}  // namespace monocap
