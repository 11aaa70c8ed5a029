// monocap mark VIDEO -o INIT.json [--frame N] [--from INIT.json | KEYPOINTS
//              [--min-confidence C]] [--preview PNG]
// The paper's graphical initialisation (§4): a window shows one frame, the
// user clicks the 16 joints, and the tracking initialisation file is written.
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "monocap/io/init_io.h"
#include "monocap/marking/keypoint_init.h"
#include "monocap/marking/marking_window.h"
#include "monocap/util/error.h"
#include "monocap/video/video_source.h"
#include "monocap/video/video_writer.h"
#include "options.h"

namespace monocap::cli {
namespace {

struct MarkFlags {
  std::string video;
  std::string out;
  std::optional<int> frame;  // default 0, or keypoints' first complete frame
  std::string from;
  std::optional<double> min_confidence;  // keypoints as --from
  std::optional<std::string> person;     // keypoints as --from
  std::string preview;
  MarkingWindowOptions window;
  bool no_rectangles = false;
};

void RunMark(const MarkFlags& f) {
  if (f.frame && *f.frame < 0)
    ThrowInputError("--frame: ", *f.frame, "; expected a frame number >= 0");
  CheckDetectorConfidence("--min-confidence", f.min_confidence);
  if (f.window.max_display_width < 100 || f.window.max_display_height < 100)
    ThrowInputError("--max-display-width/--max-display-height: ", f.window.max_display_width, "x",
                    f.window.max_display_height, "; expected at least 100x100 pixels");
  // Neither output may be an input (--preview over the video turned it into
  // a PNG) or the other output.
  RefuseOverlappingPaths({{f.out, "--out"}, {f.preview, "--preview"}},
                         {{f.video, "video"}, {f.from, "--from file"}});
  auto video = VideoSource::Open(f.video);
  // --from: an initialisation file (its own frame, or --frame to place its
  // joints on another), or keypoints, whose --frame (default: the first
  // complete one) is the frame marked.
  std::optional<InitFile> from;
  if (f.min_confidence && f.from.empty())
    ThrowInputError("--min-confidence: applies to keypoints given with --from");
  if (f.person && f.from.empty())
    ThrowInputError("--person: applies to keypoints given with --from");
  if (!f.from.empty()) {
    KeypointReadOptions read;
    read.image_width = video->width();
    read.image_height = video->height();
    if (f.person) read.people.rule = PersonRuleFlag("--person", *f.person);
    KeypointInitOptions ko;
    if (f.min_confidence) ko.min_confidence = *f.min_confidence;
    if (IsKeypointInput(f.from)) {
      ko.frame = f.frame;
      from = ReadKeypointInit(f.from, read, ko).init;
    } else {
      if (f.min_confidence)
        ThrowInputError(f.from, ": an initialisation file; --min-confidence applies to "
                        "keypoints only");
      if (f.person)
        ThrowInputError(f.from, ": an initialisation file; --person applies to keypoints only");
      from = ReadInitFile(f.from);
      if (f.frame) from->frame = *f.frame;
    }
  }
  if (from && (from->width != video->width() || from->height != video->height()))
    ThrowInputError(f.from, ": image_size ", from->width, "x", from->height, " differs from ",
                    f.video, " (", video->width(), "x", video->height(), ")");
  const int frame = from ? from->frame : f.frame.value_or(0);
  VideoFrame vf;
  bool found = false;
  while (video->Next(&vf)) {
    if (vf.index == frame) {
      found = true;
      break;
    }
    if (vf.index > frame) break;
  }
  if (!found)
    ThrowInputError(f.video, ": frame ", frame, " cannot be read (",
                    video->frame_count() >= 0 ? std::to_string(video->frame_count()) + " frames"
                                              : std::string("frame count unknown"),
                    ")");
  MarkingSession session(vf.image.cols, vf.image.rows, frame);
  if (from) session.Load(*from);
  if (!f.preview.empty()) {
    // No window: the frame with the marking drawn, to check a file.
    const cv::Mat img = session.Draw(vf.image, 1.0, !f.no_rectangles);
    WritePngAtomically(f.preview, img);
    std::cout << "wrote " << f.preview << "\n";
    // With --from, the marking shown is complete: written too (an automatic
    // initialisation from keypoints, without a window).
    if (from) {
      WriteInitFile(f.out, session.ToInit());
      std::cout << "wrote " << f.out << " (16 joints on frame " << frame << " of " << f.video
                << ")\n";
    } else {
      std::cout << f.out << " not written: --preview without --from has no marking to write "
                   "(mark in the window, or give --from)\n";
    }
    return;
  }
  MarkingWindowOptions wo = f.window;
  wo.rectangles = !f.no_rectangles;
  if (RunMarkingWindow(vf.image, &session, wo) == MarkingOutcome::kCancelled)
    throw Interrupted("marking cancelled; " + f.out + " not written");
  WriteInitFile(f.out, session.ToInit());
  std::cout << "wrote " << f.out << " (16 joints on frame " << frame << " of " << f.video
            << ")\n";
}

}  // namespace

void RegisterMarkCommand(CLI::App& app) {
  auto f = std::make_shared<MarkFlags>();
  CLI::App* cmd = app.add_subcommand(
      "mark", "Mark the 16 joints on one frame in a window (the paper's graphical "
              "initialisation) and write the tracking initialisation file");
  cmd->add_option("video", f->video, "Video file or folder of numbered images")->required();
  cmd->add_option("-o,--out", f->out, "Initialisation file to write (init.json)")->required();
  cmd->add_option("--frame", f->frame,
                  "Frame to mark (default 0; with --from, the file's own frame, or for keypoints "
                  "the first in which all 16 joints are detected)");
  cmd->add_option("--from", f->from,
                  "Start from this initialisation file, or from another detector's keypoints "
                  "(OpenPose folder or file, COCO JSON, MMPose or OpenPifPaf predictions, YOLO labels, monocap keypoints JSON), to correct it");
  cmd->add_option("--min-confidence", f->min_confidence,
                  "Keypoints as --from: the detector confidence each joint needs (default 0.3)");
  cmd->add_option("--person", f->person,
                  "Keypoints of several people as --from: follow (default) or largest");
  cmd->add_option("--max-display-width", f->window.max_display_width,
                  "Show larger frames scaled down to this width")
      ->capture_default_str();
  cmd->add_option("--max-display-height", f->window.max_display_height,
                  "... and this height")
      ->capture_default_str();
  cmd->add_option("--preview", f->preview,
                  "Write the frame with the marking (e.g. --from) drawn to this PNG; no window");
  cmd->add_flag("--no-rectangles", f->no_rectangles,
                "Do not draw the appearance model's rectangles");
  cmd->callback([f] { RunMark(*f); });
}

}  // namespace monocap::cli
