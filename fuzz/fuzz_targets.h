// One function per input parser: what each libFuzzer target (fuzz/fuzz_*.cc)
// and the regression replay (tests/fuzz_regressions_test.cc) run on a byte
// string. docs/fuzzing.md.
//
// Contract checked: a parser given arbitrary bytes either returns or throws
// monocap::InputError (a user error, caught here). Anything else is a
// finding: another exception (it escapes; libFuzzer reports an abort), a
// crash, a sanitizer report, a leak, a hang, or a broken round trip (what
// our own writer produced from a successfully parsed input, read back by our
// own reader, must parse again: that failure is thrown as RoundTripFailure).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "monocap/camera/camera.h"
#include "monocap/io/asf_amc.h"
#include "monocap/io/bvh.h"
#include "monocap/io/init_io.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/io/poses_io.h"
#include "monocap/io/skeleton_io.h"
#include "monocap/util/error.h"

namespace monocap::fuzz {

// Our writer's output from a parsed input did not read back.
class RoundTripFailure : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// Runs `f`; an InputError thrown by it becomes a RoundTripFailure.
template <typename F>
void MustReadBack(const char* what, F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    throw RoundTripFailure(std::string(what) + ": our own output did not read back: " + e.what());
  }
}

// Options the keypoint targets use: an image size is given so that the
// formats that carry none (OpenPose, COCO results) get past that check.
inline KeypointReadOptions FuzzKeypointOptions() {
  KeypointReadOptions o;
  o.image_width = 640;
  o.image_height = 480;
  return o;
}

// Our writer's output for a sequence read must read back as ours.
inline void MustReadBackAsOurs(const char* what, const KeypointSequence& seq,
                               const KeypointReadOptions& o) {
  const std::string again = KeypointsToJson(seq).dump();
  MustReadBack(what, [&] {
    (void)KeypointsFromJson(ParseJsonText(again, "fuzz-roundtrip.json"), "fuzz-roundtrip.json", o);
  });
}

// BVH text: parse; on success, forward kinematics of the first and last
// frame, the joint mapping (may reject), and FormatBvh -> ParseBvh.
inline void FuzzBvhInput(std::string_view bytes) {
  try {
    const BvhMotion m = ParseBvh(std::string(bytes), "fuzz.bvh");
    if (!m.frames.empty()) {
      (void)BvhJointPositions(m, 0);
      (void)BvhJointPositions(m, static_cast<int>(m.frames.size()) - 1);
    }
    try {
      const BvhSkeletonMapping mapping = DetectBvhMapping(m);
      if (!m.frames.empty()) (void)MappedJointPositions(m, mapping, 0);
    } catch (const InputError&) {
    }
    const std::string again = FormatBvh(m);
    MustReadBack("FormatBvh", [&] { (void)ParseBvh(again, "fuzz-roundtrip.bvh"); });
  } catch (const InputError&) {
  }
}

// CMU Acclaim ASF + AMC: the bytes up to the first NUL are the ASF, the rest
// (if any) the AMC. On success: every AMC frame's bone ends, and the mapping
// to our joints (may reject).
inline void FuzzAsfAmcInput(std::string_view bytes) {
  const size_t nul = bytes.find('\0');
  const std::string asf_text(bytes.substr(0, nul));
  try {
    const AsfSkeleton asf = ParseAsf(asf_text, "fuzz.asf");
    if (nul == std::string_view::npos) return;
    const AmcMotion amc = ParseAmc(std::string(bytes.substr(nul + 1)), "fuzz.amc", asf);
    for (const AmcFrame& frame : amc.frames) (void)AsfBoneEndPositions(asf, frame);
    if (!amc.frames.empty()) {
      try {
        (void)AsfMappedJointPositions(asf, amc.frames.front());
      } catch (const InputError&) {
      }
    }
  } catch (const InputError&) {
  }
}

// The project's own keypoints JSON.
inline void FuzzKeypointsJsonInput(std::string_view bytes) {
  try {
    const KeypointReadOptions o = FuzzKeypointOptions();
    const nlohmann::json j = ParseJsonText(std::string(bytes), "fuzz_keypoints.json");
    MustReadBackAsOurs("KeypointsToJson", KeypointsFromJson(j, "fuzz_keypoints.json", o), o);
  } catch (const InputError&) {
  }
}

// One OpenPose per-frame file (`people[].pose_keypoints_2d`).
inline void FuzzOpenPoseJsonInput(std::string_view bytes) {
  try {
    const KeypointReadOptions o = FuzzKeypointOptions();
    const nlohmann::json j = ParseJsonText(std::string(bytes), "fuzz_000000000000_keypoints.json");
    (void)OpenPoseFrameFromJson(j, "fuzz_000000000000_keypoints.json", 0, o.image_width,
                                o.image_height, o);
  } catch (const InputError&) {
  }
}

// COCO keypoint JSON, dataset or results form.
inline void FuzzCocoJsonInput(std::string_view bytes) {
  try {
    const KeypointReadOptions o = FuzzKeypointOptions();
    const nlohmann::json j = ParseJsonText(std::string(bytes), "fuzz_coco.json");
    MustReadBackAsOurs("KeypointsToJson (from COCO)", CocoKeypointsFromJson(j, "fuzz_coco.json", o),
                       o);
  } catch (const InputError&) {
  }
}


// One MMPose predictions file: a video's frames, an image's instances, or a
// demo script's {"meta_info", "instance_info"} (the name numbers an image).
inline void FuzzMmposeJsonInput(std::string_view bytes) {
  try {
    const KeypointReadOptions o = FuzzKeypointOptions();
    const nlohmann::json j = ParseJsonText(std::string(bytes), "fuzz_000007.json");
    MustReadBackAsOurs("KeypointsToJson (from MMPose)",
                       MmposeKeypointsFromJson(j, "fuzz_000007.json", o), o);
  } catch (const InputError&) {
  }
}

// One OpenPifPaf file: an image's annotations or a video's JSON lines
// (the name numbers an image).
inline void FuzzOpenPifPafJsonInput(std::string_view bytes) {
  try {
    const KeypointReadOptions o = FuzzKeypointOptions();
    MustReadBackAsOurs(
        "KeypointsToJson (from OpenPifPaf)",
        OpenPifPafKeypointsFromText(std::string(bytes), "fuzz_000007.jpg.predictions.json", o), o);
  } catch (const InputError&) {
  }
}

// One YOLO pose label file (a video's frame: "<stem>_<n>.txt").
inline void FuzzYoloTxtInput(std::string_view bytes) {
  try {
    const KeypointReadOptions o = FuzzKeypointOptions();
    // In a folder that does not exist: nothing beside it (the images rule).
    MustReadBackAsOurs(
        "KeypointsToJson (from YOLO)",
        YoloKeypointsFromText(std::string(bytes), "/nonexistent-monocap-fuzz/labels/clip_3.txt", o),
        o);
  } catch (const InputError&) {
  }
}

// The skeleton file.
inline void FuzzSkeletonJsonInput(std::string_view bytes) {
  try {
    const nlohmann::json j = ParseJsonText(std::string(bytes), "fuzz_skeleton.json");
    const Skeleton sk = SkeletonFromJson(j, "fuzz_skeleton.json");
    const std::string again = SkeletonToJson(sk).dump();
    MustReadBack("SkeletonToJson", [&] {
      (void)SkeletonFromJson(ParseJsonText(again, "fuzz-roundtrip.json"), "fuzz-roundtrip.json");
    });
  } catch (const InputError&) {
  }
}

// The tracking initialisation file.
inline void FuzzInitJsonInput(std::string_view bytes) {
  try {
    const nlohmann::json j = ParseJsonText(std::string(bytes), "fuzz_init.json");
    const InitFile init = InitFromJson(j, "fuzz_init.json");
    const std::string again = InitToJson(init).dump();
    MustReadBack("InitToJson", [&] {
      (void)InitFromJson(ParseJsonText(again, "fuzz-roundtrip.json"), "fuzz-roundtrip.json");
    });
  } catch (const InputError&) {
  }
}

// poses.json (as `monocap eval` reads it).
inline void FuzzPosesJsonInput(std::string_view bytes) {
  try {
    const nlohmann::json j = ParseJsonText(std::string(bytes), "fuzz_poses.json");
    const PosesFile poses = PosesFromJson(j, "fuzz_poses.json");
    LiftResult result;
    result.frames = poses.frames;
    result.summary.frames = static_cast<int>(poses.frames.size());
    PosesMetadata meta;
    meta.camera = Camera::FromFocalPx(640, 480, 800.0);
    const std::string again = PosesToJson(result, meta).dump();
    MustReadBack("PosesToJson", [&] {
      (void)PosesFromJson(ParseJsonText(again, "fuzz-roundtrip.json"), "fuzz-roundtrip.json");
    });
  } catch (const InputError&) {
  }
}

}  // namespace monocap::fuzz
