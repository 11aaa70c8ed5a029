// monocap calibrate KEYPOINTS [--frame N ...] [--segments a,b,c ...] -o calibration.json
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "monocap/camera/calibration.h"
#include "monocap/io/calibration_io.h"
#include "monocap/util/error.h"
#include "options.h"

namespace monocap::cli {
namespace {

struct CalibrateFlags {
  KeypointFlags keypoints;
  SkeletonFlags skeleton;
  std::vector<int> frames;
  std::vector<std::string> segments;
  bool all_triples = false;
  double marking_sigma_px = 1.0;
  std::string out = "calibration.json";
};

void RunCalibrate(const CalibrateFlags& f) {
  if (!(f.marking_sigma_px >= 0.01 && f.marking_sigma_px <= 100))
    ThrowInputError("--marking-sigma-px: ", f.marking_sigma_px,
                    "; expected the marking error per joint, 0.01 to 100 pixels");
  RefuseOverlappingPaths({{f.out, "--out"}}, {{f.keypoints.path, "keypoint file"},
                                               {f.skeleton.skeleton_file, "--skeleton file"}});
  const KeypointSequence seq = f.keypoints.Read();
  std::string skeleton_how;
  const Skeleton sk = f.skeleton.Make(seq, &skeleton_how);
  Camera geometry;  // only the size and principal point matter here
  geometry.width = seq.width;
  geometry.height = seq.height;
  geometry.cx = 0.5 * seq.width;
  geometry.cy = 0.5 * seq.height;

  std::vector<KeypointFrame> frames;
  if (f.frames.empty()) {
    frames = seq.frames;
  } else {
    for (size_t i = 0; i < f.frames.size(); ++i) {
      const int index = f.frames[i];
      // A frame given twice would count its observations twice.
      for (size_t k = 0; k < i; ++k)
        if (f.frames[k] == index)
          ThrowInputError("--frame ", index, ": given more than once; each frame counts once");
      bool found = false;
      for (const auto& fr : seq.frames)
        if (fr.index == index) {
          frames.push_back(fr);
          found = true;
        }
      if (!found) ThrowInputError(seq.source, ": --frame ", index, ": no such frame");
    }
  }
  std::vector<LinkedSegments> triples;
  if (f.all_triples) triples = AllLinkedTriples();
  for (const auto& s : f.segments) {
    try {
      triples.push_back(ParseLinkedSegments(s));
    } catch (const InputError& e) {
      ThrowInputError("--segments ", s, ": ", e.what());
    }
    // A triple given twice (or also by --all-triples) would count its
    // observations twice and shrink the reported uncertainty.
    for (size_t k = 0; k + 1 < triples.size(); ++k)
      if (triples[k].Name() == triples.back().Name())
        ThrowInputError("--segments ", s, ": given more than once",
                        f.all_triples ? " (--all-triples includes it)" : "",
                        "; each triple counts once");
  }
  if (triples.empty()) triples.push_back(LinkedSegments{});

  CalibrationSource from;
  from.source = seq.source;
  from.skeleton_source = skeleton_how;
  from.width = seq.width;
  from.height = seq.height;
  from.marking_sigma_px = f.marking_sigma_px;
  // The calibration's messages name the frame and the segments; the file is
  // named here.
  const auto in_source = [&](const auto& calibrate) {
    try {
      return calibrate();
    } catch (const InputError& e) {
      ThrowInputError(seq.source, ": ", e.what());
    }
  };
  nlohmann::json out;
  if (frames.size() == 1 && triples.size() == 1) {
    const KCalibration c = in_source(
        [&] { return CalibrateK(frames[0], geometry, sk, triples[0], f.marking_sigma_px); });
    // As the robust estimate leaves such observations out: a k whose
    // propagated marking error exceeds several times k says nothing (the
    // middle segment nearly parallel to the image), and lift --calibration
    // would take it without a word.
    const double max_sigma = RobustKOptions{}.max_relative_sigma;
    if (!(c.k_sigma <= max_sigma * c.k))
      ThrowInputError(seq.source, ": frame ", frames[0].index, " cannot calibrate ",
                      triples[0].Name(), ": ill-conditioned, k = ", c.k, " +- ", c.k_sigma,
                      " (f = ", 1.0 / c.k, " px) for ", f.marking_sigma_px,
                      " px of marking error, an uncertainty of ", c.k_sigma / c.k,
                      " times k; expected at most ", max_sigma,
                      " (the middle segment should point toward or away from the camera); "
                      "mark another frame, or give several (--frame A B C ...) for the robust "
                      "estimate");
    out = CalibrationToJson(c, frames[0].index, triples[0], from);
    std::cout << "k = " << c.k << " +- " << c.k_sigma << " for " << f.marking_sigma_px
              << " px marking error (f = " << 1.0 / c.k << " px), frame " << frames[0].index
              << ", " << triples[0].Name() << "\n";
  } else {
    RobustKOptions ro;
    ro.triples = triples;
    ro.marking_sigma_px = f.marking_sigma_px;
    const RobustKSummary s = in_source([&] { return EstimateKRobust(frames, geometry, sk, ro); });
    out = CalibrationToJson(s, from);
    std::cout << s.BriefReport() << "\n";
  }
  WriteCalibrationFile(f.out, out);
  std::cout << "wrote " << f.out << "\n";
}

}  // namespace

void RegisterCalibrateCommand(CLI::App& app) {
  auto flags = std::make_shared<CalibrateFlags>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Estimate k = 1/f from marked frames with three linked segments (paper 3.3.2)");
  flags->keypoints.Add(*cmd, "Keypoints with the calibration frame(s)");
  flags->skeleton.Add(*cmd);
  // k depends on the frames' pixels and the lengths' ratios only: a frame
  // rate or a height in metres changes nothing (they were accepted and
  // ignored until session 23).
  for (const char* unused : {"--input-fps", "--height-m"})
    cmd->remove_option(cmd->get_option(unused));
  cmd->add_option("--frame", flags->frames, "Frame(s) to use (default: every frame)");
  cmd->add_option("--segments", flags->segments,
                  "Three linked segments a,b,c: a and c parallel to the image, b not (default "
                  "right_clavicle,right_upper_arm,right_lower_arm); repeat for more");
  cmd->add_flag("--all-triples", flags->all_triples, "Use every linked triple of the skeleton");
  cmd->add_option("--marking-sigma-px", flags->marking_sigma_px,
                  "Expected marking error per joint, for the uncertainty")
      ->capture_default_str();
  cmd->add_option("-o,--out", flags->out, "Output calibration.json")->capture_default_str();
  cmd->callback([flags] { RunCalibrate(*flags); });
}

}  // namespace monocap::cli
