// Reading 2D keypoints: the project's own JSON, OpenPose output folders
// (BODY_25 and COCO-18, `pose_keypoints_2d`), COCO keypoint JSON (17
// joints), MMPose's predictions (a video's file, an image's file or a
// folder of them; COCO-17, Halpe-26 or COCO-WholeBody) and YOLO pose labels
// (Ultralytics' save_txt: a .txt file per image or video frame). docs/formats.md documents each and the mapping to our 16 joints.
//
// Conventions: pixels, origin top-left; a joint absent, or with a confidence
// below the threshold, is std::nullopt. Every reader rejects malformed input
// with an InputError naming the file and the place in it (frame, joint,
// JSON path) and what was expected; coordinates outside the image (beyond
// `outside_tolerance_px`) and non-finite values are errors too.
#pragma once

#include <filesystem>
#include <istream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "monocap/io/person_choice.h"
#include "monocap/skeleton/keypoints.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

enum class KeypointFormat { kAuto, kMonocap, kOpenPose, kCoco, kMmpose, kYolo, kOpenPifPaf };
// "auto", "monocap", "openpose", "coco", "mmpose", "yolo", "openpifpaf". InputError listing the valid names
// for anything else.
KeypointFormat KeypointFormatFromName(const std::string& name);
std::string KeypointFormatName(KeypointFormat format);

// Bounds of KeypointReadOptions::fps and outside_tolerance_px (Check).
inline constexpr double kMaxKeypointFps = 100000.0;
inline constexpr double kMaxOutsideTolerancePx = 1e6;

struct KeypointReadOptions {
  KeypointFormat format = KeypointFormat::kAuto;
  // Joints with a lower confidence are treated as missing.
  double min_confidence = 0.05;
  // Image size for formats that do not carry one (OpenPose, COCO results,
  // COCO annotations whose images lack width/height); 0 = unknown, which is
  // an error for such input ("pass --image-size WxH"). Ignored when the file
  // carries a size.
  int image_width = 0;
  int image_height = 0;
  // Frame rate for formats that do not carry one (OpenPose, COCO).
  double fps = 30.0;
  // How far outside the image a coordinate may lie before it is an error.
  double outside_tolerance_px = 0.0;
  // Which detected person is the performer (OpenPose, COCO): followed
  // across frames by default (person_choice.h).
  PersonChoiceOptions people;
  std::string Check() const;
};

// `path` is a file (own JSON, COCO JSON, or one OpenPose file) or a folder
// (OpenPose per-frame files <name><frame number>_keypoints.json, in
// frame-number order; other files are ignored). kAuto looks at the content:
// a top-level array or an object with "annotations"/"images" is COCO, an
// object with "frames"/"image_size" is ours, one with "people" is OpenPose.
// Frames come out sorted by index. OpenPose and COCO keep, per frame, one
// person, the performer (options.people: followed from the largest person
// of the first frame, or the largest of each frame; COCO results: the
// highest score instead of the largest box), and map its points to our
// joints as docs/formats.md's table says (derived joints take the minimum
// of their sources' confidences). The options are checked first (Check()).
// `format_read`, when given, receives the format the file was read as;
// `people` what the choice of the performer did (frames 0 for our format).
KeypointSequence ReadKeypoints(const std::filesystem::path& path,
                               const KeypointReadOptions& options = {},
                               KeypointFormat* format_read = nullptr,
                               PersonChoiceSummary* people = nullptr);

// Keypoint frames read from a stream as its lines come, one JSON object per
// line (JSON Lines; `monocap lift --stream`): monocap's own frames
// {"index": i, "joints": {"<joint>": [x, y(, c)], ...}} (the elements of
// keypoints.json's "frames"; without "index", the one after the last, from
// 0) or OpenPifPaf's video output {"frame": n, "predictions": [...]} (frame
// n is index n - 1, the performer followed as in ReadKeypoints), told apart
// by the first frame's keys (options.format kAuto) or given by
// options.format. The stream carries no image size: options.image_width
// and image_height are required; options.fps is its frame rate. Blank lines
// are skipped, a byte order mark and Windows line ends accepted; frames
// must come in increasing order. Errors (InputError) name the line.
class KeypointLineReader {
 public:
  KeypointLineReader(std::istream& in, std::string source, const KeypointReadOptions& options);
  ~KeypointLineReader();
  KeypointLineReader(const KeypointLineReader&) = delete;
  KeypointLineReader& operator=(const KeypointLineReader&) = delete;

  // The next frame, or nothing at the end of the stream (blocks until a
  // line or the end comes).
  std::optional<KeypointFrame> Next();

  // kAuto until the first frame has been read.
  KeypointFormat format() const;
  int width() const;
  int height() const;
  double fps() const;
  const std::string& source() const;
  int frames_read() const;
  // What following the performer did (OpenPifPaf lines; empty for ours).
  PersonChoiceSummary people() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Keypoints of another detector carry no chest: it is made on the line from
// the pelvis to the neck base, Table 2's 20/54 of the way (docs/formats.md).
// For a performer whose skeleton splits the torso otherwise (a skeleton
// file), ChestFraction(skeleton) puts it where those lengths do; applied to
// frames whose chest lies on that line, with pelvis and neck base present.
double ChestFraction();                         // Table 2's: 20 / 54
double ChestFraction(const Skeleton& skeleton);  // lower torso / (lower + upper)
void MoveDerivedChest(KeypointFrame* frame, double fraction);

// The project's own format (docs/formats.md), written atomically.
void WriteKeypointsJson(const std::filesystem::path& path, const KeypointSequence& sequence);
nlohmann::json KeypointsToJson(const KeypointSequence& sequence);
// Parses the project's own format from JSON already read; `source` names it in messages.
KeypointSequence KeypointsFromJson(const nlohmann::json& json, const std::string& source,
                                   const KeypointReadOptions& options = {});

// The other formats from JSON already read. An OpenPose file is one frame
// (`index`); COCO JSON is either form (a dataset object with "annotations",
// or a results array).
KeypointSequence CocoKeypointsFromJson(const nlohmann::json& json, const std::string& source,
                                       const KeypointReadOptions& options = {},
                                       PersonChoiceSummary* people = nullptr);
Keypoints2D OpenPoseFrameFromJson(const nlohmann::json& json, const std::string& source,
                                  int index, int width, int height,
                                  const KeypointReadOptions& options = {});
// One MMPose predictions file already read (a video's frames, an image's
// instances, or a demo script's {"meta_info", "instance_info"}); `path`
// names it in messages and numbers an image's frame (its last run of
// digits). Needs options.image_width/height.
KeypointSequence MmposeKeypointsFromJson(const nlohmann::json& json,
                                         const std::filesystem::path& path,
                                         const KeypointReadOptions& options,
                                         PersonChoiceSummary* people = nullptr);
// One OpenPifPaf file's text: an image's array of annotations (one frame,
// numbered by the number its file name names, "000123.jpg.predictions.json":
// 123) or a video's lines {"frame": n, "predictions": [...]} (frame n, from 1,
// is index n - 1). Needs options.image_width/height.
KeypointSequence OpenPifPafKeypointsFromText(const std::string& text,
                                             const std::filesystem::path& path,
                                             const KeypointReadOptions& options,
                                             PersonChoiceSummary* people = nullptr);
// One YOLO pose label file's text; `path` names it and numbers its frame
// (a video's "<stem>_<n>.txt": n - 1). Needs options.image_width/height.
KeypointSequence YoloKeypointsFromText(const std::string& text, const std::filesystem::path& path,
                                       const KeypointReadOptions& options,
                                       PersonChoiceSummary* people = nullptr);

// JSON parsing shared by the readers of io/. Malformed JSON, including a
// number too large for a double, throws InputError
// "<source>: malformed JSON at byte B (line L, column C), near <json path>: ...".
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);
// ReadTextFile + ParseJsonText, with the path as the source.
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

}  // namespace monocap
