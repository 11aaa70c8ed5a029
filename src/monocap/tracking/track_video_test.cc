#include "monocap/tracking/track_video.h"

#include <filesystem>
#include <fstream>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/io/init_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/render/synth.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

class TrackVideoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("monocap-track-video"));
    SynthOptions s;
    s.spiral = true;
    s.frames = 12;
    s.lead_in_frames = 4;
    Synthesize(s, *dir_ / "spiral");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path Video() { return *dir_ / "spiral" / "video.mp4"; }
  TrackVideoInput Input() const {
    TrackVideoInput in;
    in.video_name = Video().string();
    in.init = ReadInitFile(*dir_ / "spiral" / "init.json");
    in.init_name = "init.json";
    in.camera = Camera::FromFocalPx(in.init.width, in.init.height, 850);
    in.camera_source = "given";
    in.skeleton_source = "estimated";
    return in;
  }
  static nlohmann::json Json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  }
  static fs::path* dir_;
};
fs::path* TrackVideoTest::dir_ = nullptr;

TEST_F(TrackVideoTest, WritesEveryOutputAndReportsProgress) {
  auto video = VideoSource::Open(Video());
  TrackVideoOptions o;
  o.overlay_png_frames = {3, 40};
  std::vector<int> done;
  TrackVideoCallbacks cb;
  cb.progress = [&](int d, int total) {
    done.push_back(d);
    EXPECT_EQ(total, 12);
  };
  const fs::path out = *dir_ / "whole";
  const TrackVideoResult r = TrackVideo(*video, Input(), o, out, cb);
  EXPECT_EQ(r.frames, 12);
  EXPECT_FALSE(r.stopped);
  ASSERT_EQ(done.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(done[i], i + 1);
  for (const char* f : {"poses.json", "poses.csv", "motion.bvh", "overlay.mp4", "overlay_00003.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "init.json")) << "written only for keypoints";
  EXPECT_THAT(r.overlay_pngs_written, ElementsAre(3));
  EXPECT_THAT(r.overlay_pngs_missing, ElementsAre(40));
  EXPECT_EQ(r.files.poses_json, out / "poses.json");
  const nlohmann::json j = Json(out / "poses.json");
  EXPECT_EQ(j["frames"].size(), 12u);
  EXPECT_TRUE(j["metadata"]["complete"].get<bool>());
  EXPECT_EQ(j["metadata"]["tracking"]["init"], "init.json");
  EXPECT_EQ(j["metadata"]["tracking"]["lift"], "tracker");
  EXPECT_EQ(j["metadata"]["tracking"]["exhaustive"], false);
  EXPECT_EQ(j["metadata"]["tracking"]["match_distance"].size(), 12u);
  EXPECT_EQ(j["metadata"]["camera_source"], "given");
  // The tracker's summary is the run's.
  EXPECT_EQ(j["metadata"]["tracking"]["summary"]["poor_joints"], r.tracking.poor_joints);
}

TEST_F(TrackVideoTest, StopsWhenAskedAndWritesTheFramesDoneAsIncomplete) {
  auto video = VideoSource::Open(Video());
  TrackVideoOptions o;
  o.write_overlay = false;
  o.lift = TrackLift::kSequence;
  // Asked once for the marked frame (frame 0, read first), then before
  // each frame after it.
  int asked = 0, ended = 0;
  TrackVideoCallbacks cb;
  cb.stop = [&] { return ++asked > 6; };
  cb.tracking_ended = [&] {
    ++ended;
    EXPECT_EQ(asked, 7);
  };
  const fs::path out = *dir_ / "stopped";
  const TrackVideoResult r = TrackVideo(*video, Input(), o, out, cb);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(ended, 1);
  EXPECT_EQ(r.frames, 6);  // the marked frame and five more
  EXPECT_FALSE(r.overlay_video.has_value());
  EXPECT_FALSE(fs::exists(out / "overlay.mp4"));
  const nlohmann::json j = Json(out / "poses.json");
  EXPECT_EQ(j["frames"].size(), 6u);
  EXPECT_FALSE(j["metadata"]["complete"].get<bool>());
  EXPECT_EQ(j["metadata"]["tracking"]["lift"], "sequence");
  EXPECT_THAT(j["metadata"]["sign_policy"].get<std::string>(), HasSubstr("sequence lifter"));
}

TEST_F(TrackVideoTest, StoppedBeforeTheMarkedFrameWritesNothing) {
  auto video = VideoSource::Open(Video());
  TrackVideoInput in = Input();
  in.init.frame = 3;  // the joints do not matter: never reached
  TrackVideoCallbacks cb;
  cb.stop = [] { return true; };
  const fs::path out = *dir_ / "never";
  EXPECT_THROW(TrackVideo(*video, in, {}, out, cb), Interrupted);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(TrackVideoTest, MaxFramesAndKeypointInitialisation) {
  auto video = VideoSource::Open(Video());
  TrackVideoOptions o;
  o.write_overlay = false;
  o.max_frames = 4;
  TrackVideoInput in = Input();
  in.init_from_keypoints = nlohmann::json{{"format", "monocap"}, {"frame", 0}};
  const fs::path out = *dir_ / "four";
  const TrackVideoResult r = TrackVideo(*video, in, o, out);
  EXPECT_EQ(r.frames, 4);
  EXPECT_EQ(ReadInitFile(out / "init.json").joints, in.init.joints);
  const nlohmann::json j = Json(out / "poses.json");
  EXPECT_EQ(j["metadata"]["tracking"]["init_from_keypoints"]["init_file"], "init.json");
  EXPECT_EQ(j["metadata"]["tracking"]["init_from_keypoints"]["format"], "monocap");
}

TEST_F(TrackVideoTest, FaultsLeaveNoOutputFolder) {
  TrackVideoInput in = Input();
  const fs::path out = *dir_ / "faulty";
  auto error = [&](const TrackVideoInput& input, const TrackVideoOptions& o) {
    auto video = VideoSource::Open(Video());
    try {
      TrackVideo(*video, input, o, out);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  TrackVideoInput small = in;
  small.init.width = 320;
  EXPECT_THAT(error(small, {}), HasSubstr("init.json: image_size 320x"));
  TrackVideoInput other_camera = in;
  other_camera.camera = Camera::FromFocalPx(320, 240, 850);
  EXPECT_THAT(error(other_camera, {}), HasSubstr("camera: image size 320x240 differs from"));
  TrackVideoInput late = in;
  late.init.frame = 50;
  EXPECT_THAT(error(late, {}), HasSubstr("init.json: frame 50 (the marked frame) is not in"));
  TrackVideoOptions o;
  o.lengths_from_video = true;
  EXPECT_THAT(error(in, o), HasSubstr("lengths_from_video needs the sequence lifter"));
  o = {};
  o.max_frames = -1;
  EXPECT_THAT(error(in, o), HasSubstr("max_frames"));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace monocap
