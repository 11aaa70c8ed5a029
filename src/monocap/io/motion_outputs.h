// The standard outputs of a run (lift or track) written into one folder:
// poses.json, poses.csv and motion.bvh (docs/formats.md, docs/bvh.md). Each
// file is written atomically; poses.json is written last and carries
// metadata.complete, so a folder with no poses.json, or one whose
// poses.json says complete = false, is not a finished run.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "monocap/io/poses_io.h"
#include "monocap/lifting/lifter.h"

namespace monocap {

struct MotionOutputFiles {
  std::filesystem::path poses_json, poses_csv, motion_bvh;
};

// Removes an earlier run's poses.json from `folder` (written last, it is
// what says a run is complete): WriteMotionOutputs does it first, and a run
// that writes other files into the folder before its outputs (lift
// --stream's poses.jsonl) does it when it starts.
void RemoveEarlierPosesJson(const std::filesystem::path& folder);

MotionOutputFiles WriteMotionOutputs(const std::filesystem::path& folder,
                                     const LiftResult& result, const PosesMetadata& metadata);
// The same from frames streamed from `frames` (e.g. a LiftedFrameSpill),
// with the result's summary.
MotionOutputFiles WriteMotionOutputs(const std::filesystem::path& folder,
                                     const LiftedFrameSource& frames, const LiftSummary& summary,
                                     const PosesMetadata& metadata);

}  // namespace monocap
