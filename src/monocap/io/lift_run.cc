#include "monocap/io/lift_run.h"

#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "monocap/io/atomic_file.h"
#include "monocap/io/frame_spill.h"
#include "monocap/lifting/sign_policy.h"
#include "monocap/util/error.h"

namespace monocap {

std::string LiftRunOptions::Check() const {
  if (pipeline == LiftPipeline::kFrameByFrame) {
    if (frame_root != RootScaleMode::kFirstFrameReference &&
        frame_root != RootScaleMode::kFirstFrameAllSegments)
      return "the frame-by-frame pipeline's root is frame 0's (first-frame-reference or "
             "first-frame-all), got " + RootScaleModeName(frame_root);
    if (lengths_from_video)
      return "lengths from the video are estimated by the sequence lifter; the frame-by-frame "
             "pipeline takes the skeleton's";
    for (const auto& hint : sign_hints)
      if (hint && *hint != -1 && *hint != 1) return "a sign hint must be -1 (nearer) or +1";
    return {};
  }
  for (const auto& hint : sign_hints)
    if (hint)
      return "frame 0's sign hints are the frame-by-frame pipeline's; the sequence lifter "
             "chooses the signs over the whole sequence";
  return sequence.Check();
}

LiftRunResult LiftToFiles(LiftRunInput input, const LiftRunOptions& options,
                          const std::filesystem::path& out_dir) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("lift options: ", e);
  KeypointSequence& seq = input.keypoints;
  RequireSomeoneToLift(seq);  // before the lengths are estimated from it
  LiftRunResult out;
  out.skeleton = input.skeleton;
  out.skeleton_source = input.skeleton_source;
  if (input.skeleton_from_file && input.format != KeypointFormat::kMonocap &&
      std::abs(ChestFraction(input.skeleton) - ChestFraction()) > 1e-9) {
    out.chest_fraction = ChestFraction(input.skeleton);
    for (KeypointFrame& frame : seq.frames) MoveDerivedChest(&frame, *out.chest_fraction);
  }
  if (input.skeleton_from_file && !options.lengths_from_video)
    out.fit = CompareSkeletonWithVideo(seq, input.skeleton);

  LiftResult result;
  std::optional<LiftedFrameSpill> spill;
  std::string policy_name, root_name;
  nlohmann::json method;
  if (options.pipeline == LiftPipeline::kFrameByFrame) {
    LiftOptions lo;
    lo.model = options.model;
    lo.root_scale = options.frame_root;
    const PaperSignPolicy paper(options.sign_hints);
    std::unique_ptr<DepthSignPolicy> policy;
    if (options.continuity_signs) policy = std::make_unique<ContinuitySignPolicy>(paper);
    else policy = std::make_unique<PaperSignPolicy>(paper);
    Lifter lifter(input.skeleton, input.camera, lo, std::move(policy));
    result = lifter.LiftSequence(seq);
    MakeOutputFolder(out_dir);
    policy_name = lifter.sign_policy().Name();
    root_name = RootScaleModeName(lo.root_scale);
  } else {
    SequenceLiftOptions so = options.sequence;
    so.model = options.model;
    if (options.lengths_from_video) {
      out.skeleton = EstimateLengthsByLifting(seq, input.skeleton, input.camera, so);
      so.UseEstimatedLengths();
      out.skeleton_source += "; proportions estimated from the video and refined by a lifting";
    }
    // The output folder once the lengths are known (an estimate that fails
    // leaves no folder).
    MakeOutputFolder(out_dir);
    SequenceLiftReport report;
    spill.emplace(out_dir);
    result.summary = LiftSequenceInChunks(seq, out.skeleton, input.camera, so,
                                          [&](LiftedFrame&& frame) { spill->Add(frame); },
                                          &report);
    policy_name = SequenceSignModeName(so.signs);
    root_name = RootDepthModeName(so.root);
    method = so.ToJson();
    method["decided_by_anatomy"] = report.decided_by_anatomy;
    method["decisions"] = report.decisions;
  }
  out.summary = result.summary;
  // The 2D input is not needed any more: free it before the outputs are made.
  const std::string source = seq.source;
  const double fps = seq.fps;
  std::vector<KeypointFrame>().swap(seq.frames);

  PosesMetadata meta;
  meta.source = source;
  meta.camera = input.camera;
  meta.skeleton = out.skeleton;
  meta.projection_model = ProjectionModelName(options.model);
  meta.sign_policy = policy_name;
  meta.root_scale_mode = root_name;
  if (!method.is_null()) meta.extra["method"] = method;
  meta.fps = fps;
  meta.extra["camera_source"] = input.camera_source;
  meta.extra["skeleton_source"] = out.skeleton_source;
  if (input.people.frames > 0) meta.extra["people"] = input.people.ToJson();
  if (out.chest_fraction) meta.extra["chest_fraction"] = *out.chest_fraction;
  if (out.fit) meta.extra["skeleton_fit"] = out.fit->ToJson();
  meta.extra["summary"] = {{"frames", out.summary.frames},
                           {"clamped_joints", out.summary.clamped_joints},
                           {"missing_joints", out.summary.missing_joints}};
  out.files = spill ? WriteMotionOutputs(out_dir, spill->Source(), out.summary, meta)
                    : WriteMotionOutputs(out_dir, result, meta);
  return out;
}

}  // namespace monocap
