#include "monocap/marking/keypoint_init.h"

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "monocap/io/init_io.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

// Joint j of frame `index` at a distinct, well-separated spot.
Eigen::Vector2d Spot(int j, int index) {
  return Eigen::Vector2d(40.0 + 35.0 * (j % 4) + index, 30.0 + 45.0 * (j / 4));
}

KeypointFrame FullFrame(int index) {
  KeypointFrame f;
  f.index = index;
  for (int j = 0; j < kNumJoints; ++j) f.joints[j] = Keypoint{Spot(j, index), 0.9};
  return f;
}

// Frames 3, 4, 5 of a 200x240 video: 3 lacks the head, 4 has a wrist the
// detector is unsure of (0.2), 5 is complete.
KeypointSequence ThreeFrames() {
  KeypointSequence kp;
  kp.width = 200;
  kp.height = 240;
  kp.source = "detector.json";
  for (int i : {3, 4, 5}) kp.frames.push_back(FullFrame(i));
  kp.frames[0].joints[kHead].reset();
  kp.frames[1].joints[kLeftWrist]->confidence = 0.2;
  return kp;
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(KeypointInit, StartsFromTheFirstFrameWithEveryJointDetected) {
  const KeypointInit k = InitFromKeypoints(ThreeFrames());
  EXPECT_EQ(k.rule, "first complete frame");
  EXPECT_EQ(k.complete_frames, 1);
  EXPECT_EQ(k.init.frame, 5);
  EXPECT_EQ(k.init.width, 200);
  EXPECT_EQ(k.init.height, 240);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(k.init.joints[j], Spot(j, 5)) << JointName(j);
    EXPECT_FALSE(k.init.widths[j < kNumSegments ? j : 0].has_value());
  }
  // A lower confidence threshold lets frame 4 start it.
  KeypointInitOptions o;
  o.min_confidence = 0.1;
  const KeypointInit k4 = InitFromKeypoints(ThreeFrames(), o);
  EXPECT_EQ(k4.init.frame, 4);
  EXPECT_EQ(k4.complete_frames, 2);
}

TEST(KeypointInit, AGivenFrameMustHaveEveryJoint) {
  KeypointInitOptions o;
  o.frame = 5;
  EXPECT_EQ(InitFromKeypoints(ThreeFrames(), o).rule, "given frame");
  o.frame = 3;
  std::string m = MessageOf([&] { InitFromKeypoints(ThreeFrames(), o); });
  EXPECT_NE(m.find("detector.json: frame 3"), std::string::npos) << m;
  EXPECT_NE(m.find("head missing"), std::string::npos) << m;
  o.frame = 4;
  m = MessageOf([&] { InitFromKeypoints(ThreeFrames(), o); });
  EXPECT_NE(m.find("left_wrist confidence 0.2 below 0.3"), std::string::npos) << m;
  o.frame = 9;
  m = MessageOf([&] { InitFromKeypoints(ThreeFrames(), o); });
  EXPECT_NE(m.find("frame 9 is not in the keypoints (frames 3 to 5)"), std::string::npos) << m;
  o.frame = -1;
  m = MessageOf([&] { InitFromKeypoints(ThreeFrames(), o); });
  EXPECT_NE(m.find("negative"), std::string::npos) << m;
}

TEST(KeypointInit, NoCompleteFrameNamesWhatIsMissing) {
  KeypointSequence kp = ThreeFrames();
  kp.frames[2].joints[kRightAnkle]->px = Eigen::Vector2d(50, 260);  // below the 240-row image
  const std::string m = MessageOf([&] { InitFromKeypoints(kp); });
  EXPECT_NE(m.find("no frame has all 16 joints"), std::string::npos) << m;
  // Every frame has 15; the first of them is named.
  EXPECT_NE(m.find("frame 3, has 15: head missing"), std::string::npos) << m;
  kp.frames.clear();
  EXPECT_NE(MessageOf([&] { InitFromKeypoints(kp); }).find("no frames"), std::string::npos);
  kp = ThreeFrames();
  kp.width = 0;
  EXPECT_NE(MessageOf([&] { InitFromKeypoints(kp); }).find("image size"), std::string::npos);
}

TEST(KeypointInit, AJointOutsideTheImageIsNotDetected) {
  KeypointSequence kp = ThreeFrames();
  kp.frames[2].joints[kRightElbow]->px = Eigen::Vector2d(-1, 10);
  KeypointInitOptions o;
  o.frame = 5;
  const std::string m = MessageOf([&] { InitFromKeypoints(kp, o); });
  EXPECT_NE(m.find("right_elbow (-1, 10) outside the 200x240 image"), std::string::npos) << m;
  // On the image's edge it is inside, as in an initialisation file.
  kp.frames[2].joints[kRightElbow]->px = Eigen::Vector2d(0, 240);
  EXPECT_EQ(InitFromKeypoints(kp, o).init.joints[kRightElbow], Eigen::Vector2d(0, 240));
}

TEST(KeypointInit, ReadInitSourceTellsAFileFromKeypoints) {
  const fs::path dir = testing::MakeTempDir("monocap-keypoint-init");
  const KeypointSequence kp = ThreeFrames();
  WriteKeypointsJson(dir / "kp.json", kp);
  const InitSource a = ReadInitSource(dir / "kp.json");
  ASSERT_TRUE(a.from_keypoints.has_value());
  EXPECT_EQ(a.keypoint_format, "monocap");
  EXPECT_EQ(a.init.frame, 5);
  EXPECT_TRUE(IsKeypointInput(dir / "kp.json"));

  WriteInitFile(dir / "init.json", a.init);
  const InitSource b = ReadInitSource(dir / "init.json");
  EXPECT_FALSE(b.from_keypoints.has_value());
  EXPECT_FALSE(IsKeypointInput(dir / "init.json"));
  EXPECT_TRUE(IsKeypointInput(dir / "video_6.txt")) << "a YOLO label file (not parsed as JSON)";
  {
    std::ofstream demo(dir / "results_clip.json");
    demo << R"({"meta_info": {"dataset_name": "coco"}, "instance_info": []})";
  }
  EXPECT_TRUE(IsKeypointInput(dir / "results_clip.json")) << "an MMPose demo script's file";
  {
    std::ofstream pifpaf(dir / "clip.mp4.openpifpaf.json");
    pifpaf << R"({"frame": 1, "predictions": []})" "\n" R"({"frame": 2, "predictions": []})" "\n";
  }
  EXPECT_TRUE(IsKeypointInput(dir / "clip.mp4.openpifpaf.json")) << "OpenPifPaf's video lines";
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(b.init.joints[j], a.init.joints[j]);
  KeypointInitOptions o;
  o.frame = 4;
  const std::string m = MessageOf([&] { ReadInitSource(dir / "init.json", {}, o); });
  EXPECT_NE(m.find("applies to keypoints only"), std::string::npos) << m;

  // An OpenPose file (BODY_25) takes the image size it lacks from the options.
  {
    std::ofstream op(dir / "video_000000000007_keypoints.json");
    std::string pts;
    for (int i = 0; i < 25; ++i) {
      const double x = 20 + 6 * i, y = 15 + 8 * i;
      pts += (i ? "," : "") + std::to_string(x) + "," + std::to_string(y) + ",0.8";
    }
    op << R"({"version":1.3,"people":[{"person_id":[-1],"pose_keypoints_2d":[)" << pts << "]}]}";
  }
  KeypointReadOptions read;
  read.image_width = 640;
  read.image_height = 480;
  const InitSource c = ReadInitSource(dir / "video_000000000007_keypoints.json", read);
  ASSERT_TRUE(c.from_keypoints.has_value());
  EXPECT_EQ(c.keypoint_format, "openpose");
  EXPECT_EQ(c.init.frame, 7);
  EXPECT_EQ(c.init.width, 640);
  // BODY_25's RWrist (4) is our right wrist.
  EXPECT_EQ(c.init.joints[kRightWrist], Eigen::Vector2d(44, 47));

  // COCO results (a top-level array), image id 2; a point the detector put
  // past the border keeps the file readable and its frame from starting.
  {
    // COCO's point 9 is the left wrist.
    auto coco = [](int id, double wrist_x) {
      std::string pts;
      for (int i = 0; i < 17; ++i)
        pts += (i ? "," : "") + std::to_string(i == 9 ? wrist_x : 100.0 + 9 * i) + "," +
               std::to_string(60.0 + 12 * i) + ",0.9";
      return "{\"image_id\":" + std::to_string(id) +
             ",\"category_id\":1,\"score\":0.9,\"keypoints\":[" + pts + "]}";
    };
    std::ofstream out(dir / "coco.json");
    out << "[" << coco(1, -4.0) << "," << coco(2, 181.0) << "]";
  }
  const InitSource d = ReadInitSource(dir / "coco.json", read);
  ASSERT_TRUE(d.from_keypoints.has_value());
  EXPECT_EQ(d.keypoint_format, "coco");
  EXPECT_EQ(d.init.frame, 2);
  EXPECT_EQ(d.from_keypoints->complete_frames, 1);
  EXPECT_TRUE(IsKeypointInput(dir / "coco.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace monocap
