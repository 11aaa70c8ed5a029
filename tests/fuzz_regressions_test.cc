// Replays every reproducer the fuzzers found (fuzz/regressions/<target>/*)
// through the same function the fuzz target runs (fuzz/fuzz_targets.h): each
// must now be accepted or rejected with an InputError, nothing else. In the
// sanitizer build (scripts/test.sh, build-asan) a memory error or leak in
// the replay fails the run too. docs/fuzzing.md.
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "../fuzz/fuzz_targets.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::function<void(std::string_view)>>& Targets() {
  static const std::map<std::string, std::function<void(std::string_view)>> targets = {
      {"fuzz_bvh", fuzz::FuzzBvhInput},
      {"fuzz_keypoints_json", fuzz::FuzzKeypointsJsonInput},
      {"fuzz_openpose_json", fuzz::FuzzOpenPoseJsonInput},
      {"fuzz_coco_json", fuzz::FuzzCocoJsonInput},
      {"fuzz_skeleton_json", fuzz::FuzzSkeletonJsonInput},
      {"fuzz_init_json", fuzz::FuzzInitJsonInput},
      {"fuzz_poses_json", fuzz::FuzzPosesJsonInput},
      {"fuzz_asf_amc", fuzz::FuzzAsfAmcInput},
      {"fuzz_mmpose_json", fuzz::FuzzMmposeJsonInput},
      {"fuzz_yolo_txt", fuzz::FuzzYoloTxtInput},
      {"fuzz_openpifpaf_json", fuzz::FuzzOpenPifPafJsonInput},
  };
  return targets;
}

fs::path RegressionsDir() { return fs::path(MONOCAP_SOURCE_DIR) / "fuzz" / "regressions"; }

TEST(FuzzRegressionsTest, EveryFolderIsATarget) {
  if (!fs::is_directory(RegressionsDir())) GTEST_SKIP() << "no " << RegressionsDir();
  for (const auto& dir : fs::directory_iterator(RegressionsDir())) {
    if (!dir.is_directory()) continue;
    EXPECT_TRUE(Targets().count(dir.path().filename().string()))
        << dir.path() << " is not named after a fuzz target";
  }
}

TEST(FuzzRegressionsTest, EveryReproducerIsAcceptedOrAnInputError) {
  int replayed = 0;
  for (const auto& [target, run] : Targets()) {
    const fs::path dir = RegressionsDir() / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& file : fs::directory_iterator(dir)) {
      if (!file.is_regular_file() || file.path().filename().string().front() == '.') continue;
      std::ifstream in(file.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      SCOPED_TRACE(file.path().string());
      try {
        run(bytes);
      } catch (const std::exception& e) {
        ADD_FAILURE() << target << " on " << file.path() << ": " << e.what();
      } catch (...) {
        ADD_FAILURE() << target << " on " << file.path() << ": a non-standard exception";
      }
      ++replayed;
    }
  }
  RecordProperty("replayed", replayed);
}

}  // namespace
}  // namespace monocap
