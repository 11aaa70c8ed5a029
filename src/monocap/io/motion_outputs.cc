#include "monocap/io/motion_outputs.h"

#include "monocap/io/bvh.h"

namespace monocap {

MotionOutputFiles WriteMotionOutputs(const std::filesystem::path& folder, const LiftResult& result,
                                     const PosesMetadata& metadata) {
  MotionOutputFiles files{folder / "poses.json", folder / "poses.csv", folder / "motion.bvh"};
  WritePosesCsv(files.poses_csv, result);
  WriteLiftedBvh(files.motion_bvh, result.frames, metadata.skeleton, metadata.fps);
  WritePosesJson(files.poses_json, result, metadata);
  return files;
}

}  // namespace monocap
