#include "monocap/io/motion_outputs.h"

#include "monocap/io/bvh.h"

namespace monocap {

MotionOutputFiles WriteMotionOutputs(const std::filesystem::path& folder, const LiftResult& result,
                                     const PosesMetadata& metadata) {
  return WriteMotionOutputs(folder, LiftedFrameSource::Of(result.frames), result.summary,
                            metadata);
}

MotionOutputFiles WriteMotionOutputs(const std::filesystem::path& folder,
                                     const LiftedFrameSource& frames, const LiftSummary& summary,
                                     const PosesMetadata& metadata) {
  MotionOutputFiles files{folder / "poses.json", folder / "poses.csv", folder / "motion.bvh"};
  WritePosesCsv(files.poses_csv, frames);
  WriteLiftedBvh(files.motion_bvh, frames, metadata.skeleton, metadata.fps);
  WritePosesJson(files.poses_json, frames, summary, metadata);
  return files;
}

}  // namespace monocap
