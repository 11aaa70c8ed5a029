#include "monocap/io/lift_run.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/eval/synthetic_motion.h"
#include "monocap/eval/virtual_camera.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

class LiftToFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("monocap-lift-run-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    ArmSpiralOptions spiral;
    spiral.frames = 60;
    projected_ = ProjectMotion(MakeArmSpiralMotion(spiral), VirtualCameraOptions{});
  }
  void TearDown() override { fs::remove_all(dir_); }

  LiftRunInput Input() const {
    LiftRunInput in;
    in.keypoints = projected_.keypoints;
    in.camera = projected_.camera;
    in.camera_source = "the virtual camera";
    in.skeleton = projected_.skeleton;
    in.skeleton_source = "the motion's own lengths";
    return in;
  }
  nlohmann::json Metadata() const {
    std::ifstream in(dir_ / "out" / "poses.json");
    return nlohmann::json::parse(in)["metadata"];
  }

  fs::path dir_;
  ProjectedMotion projected_;
};

TEST_F(LiftToFilesTest, SequenceLifterWritesEveryOutputWithItsMetadata) {
  const LiftRunResult run = LiftToFiles(Input(), LiftRunOptions{}, dir_ / "out");
  EXPECT_EQ(run.summary.frames, 60);
  for (const fs::path& f : {run.files.poses_json, run.files.poses_csv, run.files.motion_bvh})
    EXPECT_TRUE(fs::is_regular_file(f)) << f;
  const nlohmann::json m = Metadata();
  EXPECT_EQ(m["sign_policy"], "sequence");
  EXPECT_EQ(m["camera_source"], "the virtual camera");
  EXPECT_EQ(m["skeleton_source"], "the motion's own lengths");
  EXPECT_TRUE(m.contains("method"));
  EXPECT_FALSE(m.contains("skeleton_fit")) << "the skeleton was not from a file";
  EXPECT_FALSE(run.fit);
}

TEST_F(LiftToFilesTest, FrameByFramePipelineAndASkeletonFromAFile) {
  LiftRunOptions o;
  o.pipeline = LiftPipeline::kFrameByFrame;
  o.frame_root = RootScaleMode::kFirstFrameAllSegments;
  LiftRunInput in = Input();
  in.skeleton_from_file = true;  // its proportions are then compared with the video's
  const LiftRunResult run = LiftToFiles(std::move(in), o, dir_ / "out");
  EXPECT_EQ(run.summary.frames, 60);
  ASSERT_TRUE(run.fit);
  EXPECT_TRUE(run.fit->Fits()) << run.fit->MisfitList();
  const nlohmann::json m = Metadata();
  EXPECT_EQ(m["sign_policy"], "paper");
  EXPECT_EQ(m["root_scale_mode"], RootScaleModeName(RootScaleMode::kFirstFrameAllSegments));
  EXPECT_TRUE(m.contains("skeleton_fit"));
}

TEST_F(LiftToFilesTest, LengthsFromTheVideoAreRecorded) {
  LiftRunOptions o;
  o.lengths_from_video = true;
  const LiftRunResult run = LiftToFiles(Input(), o, dir_ / "out");
  EXPECT_NE(run.skeleton_source.find("estimated from the video"), std::string::npos);
  EXPECT_EQ(Metadata()["skeleton_source"], run.skeleton_source);
  // Rescaled to the given skeleton's standing height.
  EXPECT_NEAR(run.skeleton.StandingHeight(), projected_.skeleton.StandingHeight(), 1e-6);
}

TEST_F(LiftToFilesTest, OptionsThatDoNotCheckLeaveNoFolder) {
  LiftRunOptions o;
  o.sign_hints[kRightLowerArm] = -1;  // frame 0's hints are the frame-by-frame pipeline's
  EXPECT_NE(o.Check().find("frame-by-frame"), std::string::npos) << o.Check();
  EXPECT_THROW(LiftToFiles(Input(), o, dir_ / "out"), InputError);
  o = {};
  o.pipeline = LiftPipeline::kFrameByFrame;
  o.lengths_from_video = true;
  EXPECT_NE(o.Check().find("sequence lifter"), std::string::npos) << o.Check();
  o = {};
  o.pipeline = LiftPipeline::kFrameByFrame;
  o.frame_root = RootScaleMode::kGiven;
  EXPECT_NE(o.Check(), "");
  o = {};
  o.sequence.anatomy_weight = -1;
  EXPECT_THROW(LiftToFiles(Input(), o, dir_ / "out"), InputError);
  LiftRunInput nobody = Input();
  for (KeypointFrame& f : nobody.keypoints.frames)
    for (auto& joint : f.joints) joint.reset();
  EXPECT_THROW(LiftToFiles(std::move(nobody), LiftRunOptions{}, dir_ / "out"), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

}  // namespace
}  // namespace monocap
