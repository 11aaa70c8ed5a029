// Lifting a keypoint sequence and writing what `monocap lift` writes: the
// pipeline behind the command as one library call (docs/lifting.md; the
// files in docs/formats.md, the metadata fields there too).
//
// Conventions: the lifters' (camera axes X right, Y down, Z forward; lengths
// in the skeleton's units, metres when it is metric; frames keep the input's
// indices). OUTDIR gets poses.json, poses.csv and motion.bvh
// (WriteMotionOutputs). The options are checked, and the lengths estimated
// (lengths_from_video), before anything is created in OUTDIR, so a lifting
// that cannot start leaves no folder; the sequence lifter hands its frames
// to a spill file there, so memory does not grow with the sequence.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "monocap/camera/camera.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/motion_outputs.h"
#include "monocap/io/person_choice.h"
#include "monocap/lifting/lifter.h"
#include "monocap/lifting/sequence_lifter.h"
#include "monocap/lifting/skeleton_fit.h"
#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

enum class LiftPipeline {
  kSequence,     // the sequence lifter (the default: signs over the whole sequence)
  kFrameByFrame  // the paper's: the root from frame 0, a sign rule per frame (Lifter)
};

struct LiftRunOptions {
  ProjectionModel model = ProjectionModel::kPerspective;
  LiftPipeline pipeline = LiftPipeline::kSequence;
  // kSequence: its options (the defaults are the best measured; `model` above
  // overrides theirs), and the lengths estimated from the input's own 2D
  // (EstimateLengthsByLifting, the skeleton given setting the height).
  SequenceLiftOptions sequence;
  bool lengths_from_video = false;
  // kFrameByFrame: frame 0's root scale (kFirstFrameReference or
  // kFirstFrameAllSegments), the paper's sign rule (with continuity over it
  // when `continuity_signs`), and frame 0's hints: -1 the child nearer, +1
  // farther, per segment.
  RootScaleMode frame_root = RootScaleMode::kFirstFrameReference;
  bool continuity_signs = false;
  std::array<std::optional<int>, kNumSegments> sign_hints{};
  std::string Check() const;  // "" or what is wrong
};

struct LiftRunInput {
  KeypointSequence keypoints;
  KeypointFormat format = KeypointFormat::kMonocap;  // the format the keypoints were read as
  PersonChoiceSummary people;    // metadata.people (when its frames > 0)
  Camera camera;
  std::string camera_source;     // metadata.camera_source: how the camera was set
  Skeleton skeleton;
  std::string skeleton_source;   // metadata.skeleton_source
  // The skeleton was measured elsewhere (a skeleton file), not on these
  // keypoints: another detector's chest, made at Table 2's 20/54 of the
  // torso, is moved to where these lengths put it (MoveDerivedChest), and
  // the proportions are compared with the video's (CompareSkeletonWithVideo;
  // not with lengths_from_video, which lifts with the video's own).
  bool skeleton_from_file = false;
};

struct LiftRunResult {
  LiftSummary summary;
  Skeleton skeleton;                      // the lengths lifted with
  std::string skeleton_source;            // as written in the metadata
  std::optional<SkeletonFit> fit;         // when the proportions were compared
  std::optional<double> chest_fraction;   // when the chest was moved
  MotionOutputFiles files;
};

// InputError for options that do not check, an input with nobody to lift,
// or lengths that cannot be estimated; the outputs are written whole or not
// at all (poses.json last).
LiftRunResult LiftToFiles(LiftRunInput input, const LiftRunOptions& options,
                          const std::filesystem::path& out_dir);

}  // namespace monocap
