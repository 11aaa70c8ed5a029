#include "monocap/io/motion_outputs.h"

#include "monocap/io/bvh.h"

namespace monocap {

MotionOutputFiles WriteMotionOutputs(const std::filesystem::path& folder, const LiftResult& result,
                                     const PosesMetadata& metadata) {
  return WriteMotionOutputs(folder, LiftedFrameSource::Of(result.frames), result.summary,
                            metadata);
}

void RemoveEarlierPosesJson(const std::filesystem::path& folder) {
  std::error_code ec;
  const std::filesystem::path poses = folder / "poses.json";
  if (std::filesystem::is_regular_file(poses, ec)) std::filesystem::remove(poses, ec);
}

MotionOutputFiles WriteMotionOutputs(const std::filesystem::path& folder,
                                     const LiftedFrameSource& frames, const LiftSummary& summary,
                                     const PosesMetadata& metadata) {
  MotionOutputFiles files{folder / "poses.json", folder / "poses.csv", folder / "motion.bvh"};
  // An earlier run's poses.json goes first: a failure below must not leave
  // it, looking complete, beside this run's other files.
  RemoveEarlierPosesJson(folder);
  WritePosesCsv(files.poses_csv, frames);
  const BvhTimeline timeline = PlanBvhTimeline(frames);
  WriteLiftedBvh(files.motion_bvh, frames, metadata.skeleton, metadata.fps, timeline);
  PosesMetadata meta = metadata;
  meta.extra["bvh"] = timeline.ToJson();
  WritePosesJson(files.poses_json, frames, summary, meta);
  return files;
}

}  // namespace monocap
