#include "monocap/marking/keypoint_init.h"

#include <algorithm>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "monocap/io/json_scan.h"
#include "monocap/io/keypoints_io.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

// Why joint `j` of `frame` cannot start the tracking ("" when it can).
std::string KeypointInitProblem(const Keypoints2D& frame, int j, int width, int height,
                                double min_confidence) {
  const std::optional<Keypoint>& k = frame[j];
  if (!k) return "missing";
  if (!(k->confidence >= min_confidence))
    return StrCat("confidence ", k->confidence, " below ", min_confidence);
  const Eigen::Vector2d& p = k->px;
  if (!p.allFinite()) return "not finite";
  if (p.x() < 0 || p.y() < 0 || p.x() > width || p.y() > height)
    return StrCat("(", p.x(), ", ", p.y(), ") outside the ", width, "x", height,
                            " image");
  return {};
}

// Every joint's problem in one frame, "name: problem; ..." ("" when none).
std::string KeypointFrameProblems(const Keypoints2D& frame, int width, int height,
                                  double min_confidence) {
  std::string out;
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string e = KeypointInitProblem(frame, j, width, height, min_confidence);
    if (!e.empty()) out += (out.empty() ? "" : "; ") + std::string(JointName(j)) + " " + e;
  }
  return out;
}

}  // namespace

std::string KeypointInitOptions::Check() const {
  if (frame && *frame < 0)
    return StrCat("frame ", *frame, " is negative; expected a frame number >= 0");
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return StrCat("min_confidence ", min_confidence, " is not in [0, 1]");
  return {};
}

KeypointInit InitFromKeypoints(const KeypointSequence& kp, const KeypointInitOptions& o) {
  const std::string& src = kp.source.empty() ? std::string("keypoints") : kp.source;
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError(src, ": initialisation: ", e);
  if (kp.width <= 0 || kp.height <= 0)
    ThrowInputError(src, ": image size ", kp.width, "x", kp.height,
                    " is not positive; expected the video's size (--image-size WxH)");
  if (kp.frames.empty()) ThrowInputError(src, ": no frames; expected keypoints of the video");
  KeypointInit out;
  const KeypointFrame* chosen = nullptr;
  for (const KeypointFrame& f : kp.frames) {
    const bool complete =
        KeypointFrameProblems(f.joints, kp.width, kp.height, o.min_confidence).empty();
    out.complete_frames += complete;
    if (o.frame ? f.index == *o.frame : (complete && !chosen)) chosen = &f;
  }
  if (o.frame) {
    if (!chosen)
      ThrowInputError(src, ": frame ", *o.frame, " is not in the keypoints (frames ",
                      kp.frames.front().index, " to ", kp.frames.back().index,
                      "); expected the frame to start tracking from");
    const std::string e =
        KeypointFrameProblems(chosen->joints, kp.width, kp.height, o.min_confidence);
    if (!e.empty())
      ThrowInputError(src, ": frame ", *o.frame, " cannot start the tracking: ", e,
                      "; expected all 16 joints detected (confidence >= ", o.min_confidence,
                      ") inside the image");
    out.rule = "given frame";
  } else {
    if (!chosen) {
      // Name what is missing where the detector came closest.
      const KeypointFrame* best = &kp.frames.front();
      int best_count = -1;
      for (const KeypointFrame& f : kp.frames) {
        int n = 0;
        for (int j = 0; j < kNumJoints; ++j)
          n += KeypointInitProblem(f.joints, j, kp.width, kp.height, o.min_confidence).empty();
        if (n > best_count) {
          best_count = n;
          best = &f;
        }
      }
      ThrowInputError(src, ": no frame has all 16 joints detected (confidence >= ",
                      o.min_confidence, ") inside the image; the most complete, frame ",
                      best->index, ", has ", best_count, ": ",
                      KeypointFrameProblems(best->joints, kp.width, kp.height, o.min_confidence),
                      "; expected a frame where the whole body is seen (or mark it: monocap mark)");
    }
    out.rule = "first complete frame";
  }
  // Through the file format's own reader, so that the result is exactly a
  // file monocap would accept (and coinciding joints are found by the body's
  // own checks, as for a marked file).
  nlohmann::json j = nlohmann::json::object();
  j["image_size"] = {kp.width, kp.height};
  j["frame"] = chosen->index;
  nlohmann::json joints = nlohmann::json::object();
  for (int k = 0; k < kNumJoints; ++k)
    joints[std::string(JointName(k))] = {chosen->joints[k]->px.x(), chosen->joints[k]->px.y()};
  j["joints"] = joints;
  out.init = InitFromJson(j, StrCat(src, " (frame ", chosen->index, ")"));
  return out;
}

bool IsKeypointInput(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return true;
  if (path.extension() == ".txt") return true;  // YOLO pose labels
  // A pipe or a device is not opened here (a FIFO's open waits for a
  // writer): the initialisation file's reader refuses it, saying why.
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;  // the initialisation file's reader says why
  const JsonTopLevel top = ScanJsonTopLevel(in);
  if (top.array) return true;
  if (!top.object || top.keys.count("joints")) return false;
  for (const char* k : {"frames", "people", "annotations", "images", "instance_info", "predictions"})
    if (top.keys.count(k)) return true;
  return false;
}

InitSource ReadKeypointInit(const std::filesystem::path& path, const KeypointReadOptions& read,
                            const KeypointInitOptions& options) {
  // The initialisation's own threshold decides (also the head's fallbacks
  // among its sources), and points outside the image only keep their frame
  // from starting the tracking (InitFromKeypoints) instead of failing the
  // file: detectors place occluded points past the border.
  KeypointReadOptions r = read;
  r.min_confidence = options.min_confidence;
  r.outside_tolerance_px = std::max(r.outside_tolerance_px, kInitOutsideTolerancePx);
  KeypointFormat format = KeypointFormat::kAuto;
  InitSource out;
  const KeypointSequence kp = ReadKeypoints(path, r, &format, &out.people);
  out.from_keypoints = InitFromKeypoints(kp, options);
  out.init = out.from_keypoints->init;
  out.keypoint_format = KeypointFormatName(format);
  return out;
}

InitSource ReadInitSource(const std::filesystem::path& path, const KeypointReadOptions& read,
                          const KeypointInitOptions& options) {
  if (IsKeypointInput(path)) return ReadKeypointInit(path, read, options);
  InitSource out;
  out.init = ReadInitFile(path);
  if (options.frame)
    ThrowInputError(path.string(), ": an initialisation file, which names its own frame (",
                    out.init.frame, "); a frame to start from (", *options.frame,
                    ") applies to keypoints only");
  return out;
}

}  // namespace monocap
