#include "monocap/eval/pose_evaluation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "monocap/util/error.h"
#include "monocap/util/format.h"

namespace monocap {

namespace {

// A pose with every joint at one point has no scale or orientation to align
// (PA-MPJPE, the unit scaling below), and a joint at Z <= 0 is behind the
// camera, where no joint seen in the image can be: a file in another axis
// convention, whose errors would be scored as they stand. Input errors, not
// NaNs or silent nonsense.
void CheckScorable(const JointPositions& pose, int frame, const char* which) {
  double spread = 0;
  for (int j = 1; j < kNumJoints; ++j) spread = std::max(spread, (pose[j] - pose[0]).norm());
  if (!(spread > 0))
    ThrowInputError("evaluation: frame ", frame, " of the ", which, " has every joint at one "
                    "point; expected a pose with nonzero segment lengths");
  for (int j = 0; j < kNumJoints; ++j)
    if (!(pose[j].z() > 0))
      ThrowInputError("evaluation: frame ", frame, " of the ", which, ": ", JointName(j),
                      " is at Z = ", pose[j].z(), ", not in front of the camera; expected "
                      "camera axes X right, Y down, Z forward (docs/formats.md), so a file "
                      "whose camera looks down -Z must be converted first");
}

}  // namespace

PoseEvaluation EvaluatePoses(const PosesFile& est, const PosesFile& truth) {
  PoseEvaluation r;
  r.estimate_complete = est.complete;
  r.estimate_fps = est.fps;
  r.truth_fps = truth.fps;
  std::map<int, const LiftedFrame*> by_index;
  for (const auto& f : truth.frames) by_index[f.index] = &f;
  std::vector<JointPositions> e3, t3;
  std::vector<ImagePoints> e2, t2;
  int common = 0;
  // Per joint, the common frames where the estimate / the truth lacks it.
  std::array<int, kNumJoints> est_invalid{}, truth_invalid{};
  for (const auto& f : est.frames) {
    const auto it = by_index.find(f.index);
    if (it == by_index.end()) continue;
    ++common;
    const LiftedFrame& t = *it->second;
    bool all_valid = true;
    for (int j = 0; j < kNumJoints; ++j) {
      est_invalid[j] += !f.joints[j].valid;
      truth_invalid[j] += !t.joints[j].valid;
      all_valid &= f.joints[j].valid && t.joints[j].valid;
    }
    if (!all_valid) continue;
    // A pose with every joint at one point has no scale or orientation to
    // align (PA-MPJPE, the unit scaling below): an input error, not a NaN.
    const JointPositions pe = f.Positions(), pt = t.Positions();
    CheckScorable(pe, f.index, "estimate");
    CheckScorable(pt, t.index, "truth");
    e3.push_back(pe);
    t3.push_back(pt);
    ImagePoints ei, ti;
    for (int j = 0; j < kNumJoints; ++j) {
      ei[j] = f.joints[j].image;
      ti[j] = t.joints[j].image;
    }
    e2.push_back(ei);
    t2.push_back(ti);
  }
  if (e3.empty()) {
    if (common == 0)
      ThrowInputError("evaluation: no frame index is in both files (the estimate has ",
                      est.frames.size(), " frames, the truth ", truth.frames.size(),
                      "); expected the truth of the same frames");
    // Name the joints that keep every common frame out.
    std::string lacking;
    for (int j = 0; j < kNumJoints; ++j) {
      if (est_invalid[j] == common) lacking += StrCat(lacking.empty() ? "" : ", ",
                                                                JointName(j), " (the estimate)");
      if (truth_invalid[j] == common) lacking += StrCat(lacking.empty() ? "" : ", ",
                                                                  JointName(j), " (the truth)");
    }
    ThrowInputError("evaluation: none of the ", common, " frames in both files has every joint "
                    "valid in both", lacking.empty() ? "" : "; never valid: " + lacking);
  }
  r.frames = static_cast<int>(e3.size());
  r.estimate_frames = static_cast<int>(est.frames.size());
  r.common_frames = common;
  r.metric = truth.metric;
  if (est.metric != truth.metric) {
    double le = 0, lt = 0;
    for (size_t i = 0; i < e3.size(); ++i)
      for (int s = 0; s < kNumSegments; ++s) {
        le += (e3[i][ChildJoint(s)] - e3[i][ParentJointOfSegment(s)]).norm();
        lt += (t3[i][ChildJoint(s)] - t3[i][ParentJointOfSegment(s)]).norm();
      }
    const double scale = lt / le;
    for (auto& f : e3)
      for (auto& p : f) p *= scale;
    r.scale_aligned = true;
  }
  r.error3d = Evaluate3D(e3, t3);
  r.pixels = EvaluatePixels(e2, t2);
  return r;
}

std::optional<std::string> FrameRateMismatch(const std::string& estimate_name,
                                             const std::optional<double>& estimate_fps,
                                             const std::string& truth_name,
                                             const std::optional<double>& truth_fps) {
  if (!estimate_fps || !truth_fps ||
      std::abs(*estimate_fps - *truth_fps) <= 1e-4 * std::max(*estimate_fps, *truth_fps))
    return std::nullopt;
  return estimate_name + " is at " + Fixed(*estimate_fps, 3) + " frames/s, " + truth_name +
         " at " + Fixed(*truth_fps, 3) +
         "; frames are matched by index, so this compares the same instants only if both "
         "number the same video's frames (give the lifting --input-fps to record the right "
         "rate)";
}

PoseEvaluation EvaluatePoses(const PosesFile& estimate, const std::string& estimate_name,
                             const PosesFile& truth, const std::string& truth_name) {
  if (const auto a = estimate.ImageSize(), b = truth.ImageSize(); a && b && *a != *b)
    ThrowInputError(truth_name, ": metadata.camera.image_size is ", b->first, "x", b->second,
                    ", ", estimate_name, "'s ", a->first, "x", a->second,
                    "; expected the ground truth of the same video");
  PoseEvaluation ev = EvaluatePoses(estimate, truth);
  // A run stopped early (Ctrl-C) is scored on what it has, and says so.
  if (!estimate.complete)
    ev.notes.push_back({"Incomplete run", estimate_name + " is marked `metadata.complete = "
                                          "false` (stopped early); these figures cover its " +
                                          std::to_string(estimate.frames.size()) +
                                          " frames only"});
  if (const auto note = FrameRateMismatch(estimate_name, estimate.fps, truth_name, truth.fps))
    ev.notes.push_back({"Frame rates differ", *note});
  return ev;
}

std::string PoseEvaluation::ToMarkdown() const {
  const double unit = metric ? 1000.0 : 1.0;
  const std::string u = metric ? "mm" : "units";
  std::ostringstream o;
  for (const Note& note : notes) o << "**" << note.title << ":** " << note.text << ".\n\n";
  o << std::fixed << std::setprecision(1);
  if (frames == estimate_frames) {
    o << frames << " frames.";
  } else {
    // Say what was left out: a truth of part of the run scored "10 frames."
    o << frames << " of the run's " << estimate_frames << " frames scored ("
      << estimate_frames - common_frames << " without truth, " << common_frames - frames
      << " with a joint invalid in either file).";
  }
  o << " MPJPE " << error3d.mpjpe.mean * unit << " " << u << " (median "
    << error3d.mpjpe.median * unit << "), PA-MPJPE " << error3d.pa_mpjpe.mean * unit << " " << u
    << " (median " << error3d.pa_mpjpe.median * unit << ")"
    << (scale_aligned ? ", estimate scaled to the truth's segment lengths" : "") << ".\n\n";
  o << "| joint | average pixel error (Eq. 19) | max pixel error | 3D error (" << u << ") |\n";
  o << "|---|---|---|---|\n";
  for (int j = 0; j < kNumJoints; ++j)
    o << "| " << JointName(j) << " | " << std::setprecision(2) << pixels.average[j] << " | "
      << pixels.max[j] << " | " << std::setprecision(1) << error3d.per_joint_mpjpe[j] * unit
      << " |\n";
  o << "| limbs (elbows, wrists, knees, ankles) | " << std::setprecision(2) << pixels.limb_mean
    << " | | |\n";
  return o.str();
}

nlohmann::json PoseEvaluation::ToJson() const {
  nlohmann::json j;
  j["estimate_complete"] = estimate_complete;
  if (estimate_fps) j["estimate_fps"] = *estimate_fps;
  if (truth_fps) j["truth_fps"] = *truth_fps;
  if (!notes.empty()) {
    j["notes"] = nlohmann::json::array();
    for (const Note& n : notes) j["notes"].push_back({{"title", n.title}, {"text", n.text}});
  }
  j["frames"] = frames;
  j["estimate_frames"] = estimate_frames;
  j["common_frames"] = common_frames;
  j["units"] = metric ? "m" : "relative";
  j["scale_aligned"] = scale_aligned;
  j["mpjpe"] = {{"mean", error3d.mpjpe.mean}, {"median", error3d.mpjpe.median}, {"max", error3d.mpjpe.max}};
  j["pa_mpjpe"] = {{"mean", error3d.pa_mpjpe.mean},
                   {"median", error3d.pa_mpjpe.median},
                   {"max", error3d.pa_mpjpe.max}};
  j["limb_pixel_error"] = pixels.limb_mean;
  for (int k = 0; k < kNumJoints; ++k)
    j["joints"][std::string(JointName(k))] = {{"average_pixel_error", pixels.average[k]},
                                              {"max_pixel_error", pixels.max[k]},
                                              {"error3d", error3d.per_joint_mpjpe[k]}};
  return j;
}

}  // namespace monocap
