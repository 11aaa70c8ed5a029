#include "monocap/lifting/skeleton_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "monocap/lifting/sequence_lifter.h"
#include "monocap/util/error.h"
#include "monocap/util/format.h"

namespace monocap {
namespace {

constexpr int kLimbs[] = {kRightUpperArm, kRightLowerArm, kLeftUpperArm, kLeftLowerArm,
                          kRightThigh,    kRightLeg,      kLeftThigh,    kLeftLeg};

}  // namespace

std::string SkeletonFitOptions::Check() const {
  if (!(low > 0 && low < 1)) return "low must be in (0, 1)";
  if (!(high > 1 && std::isfinite(high))) return "high must be above 1";
  if (min_frames < 1) return "min_frames must be at least 1";
  for (int seg : checked_segments)
    if (seg < 0 || seg >= kNumSegments) return "checked_segments holds an unknown segment";
  return {};
}

std::string SkeletonFit::MisfitList() const {
  std::string out;
  for (int s : misfits)
    out += (out.empty() ? "" : ", ") + std::string(SegmentName(s)) + " " + Fixed(ratio[s], 2);
  return out;
}

nlohmann::json SkeletonFit::ToJson() const {
  if (!checked) return {{"checked", false}, {"why_not", why_not}};
  nlohmann::json ratios = nlohmann::json::object();
  for (int s = 0; s < kNumSegments; ++s)
    ratios[std::string(SegmentName(s))] =
        std::isfinite(ratio[s]) ? nlohmann::json(ratio[s]) : nlohmann::json(nullptr);
  const auto names = [](const std::vector<int>& segments) {
    nlohmann::json out = nlohmann::json::array();
    for (int s : segments) out.push_back(std::string(SegmentName(s)));
    return out;
  };
  return {{"checked", true},          {"ratios", ratios},
          {"checked_segments", names(options.checked_segments)},
          {"misfits", names(misfits)}, {"low", options.low},
          {"high", options.high}};
}

SkeletonFit CompareSkeletonWithVideo(const KeypointSequence& keypoints, const Skeleton& skeleton,
                                     const SkeletonFitOptions& options) {
  if (const std::string e = options.Check(); !e.empty())
    ThrowInputError("skeleton fit options: ", e);
  SkeletonFit fit;
  fit.options = options;
  fit.ratio.fill(std::numeric_limits<double>::quiet_NaN());
  std::array<int, kNumSegments> seen{};
  for (const KeypointFrame& f : keypoints.frames)
    for (int s = 0; s < kNumSegments; ++s)
      seen[s] += f.joints[ParentJointOfSegment(s)] && f.joints[ChildJoint(s)];
  Skeleton video;
  try {
    // A segment never seen (a detector that never reports the nose) keeps a
    // proportion and is not compared (seen[s] below); the others are.
    video = EstimateLengthsFromSequence(keypoints, skeleton, 0.97,
                                        UnseenSegments::kKeepProportion);
  } catch (const InputError& e) {
    fit.why_not = std::string("the video's lengths could not be estimated: ") + e.what();
    return fit;
  }
  std::vector<double> limb_ratios;
  for (int s : kLimbs)
    if (seen[s] >= options.min_frames) limb_ratios.push_back(skeleton.Length(s) / video.Length(s));
  if (limb_ratios.size() < 4) {
    fit.why_not = "fewer than four limb segments are seen in " + std::to_string(options.min_frames) +
                  " frames or more";
    return fit;
  }
  std::nth_element(limb_ratios.begin(), limb_ratios.begin() + limb_ratios.size() / 2,
                   limb_ratios.end());
  const double scale = limb_ratios[limb_ratios.size() / 2];
  if (!(scale > 0 && std::isfinite(scale))) {
    fit.why_not = "the video's limb lengths are degenerate";
    return fit;
  }
  fit.checked = true;
  for (int s = 0; s < kNumSegments; ++s) {
    if (seen[s] < options.min_frames) continue;
    fit.ratio[s] = skeleton.Length(s) / video.Length(s) / scale;
  }
  for (int s = 0; s < kNumSegments; ++s) {
    const bool checked = std::find(options.checked_segments.begin(),
                                   options.checked_segments.end(),
                                   s) != options.checked_segments.end();
    if (checked && std::isfinite(fit.ratio[s]) &&
        !(fit.ratio[s] >= options.low && fit.ratio[s] <= options.high))
      fit.misfits.push_back(s);
  }
  return fit;
}

}  // namespace monocap
