// monocap eval POSES --truth TRUTH [-o report.json] [--markdown report.md]
// monocap experiment lifting|calibration --mocap DIR -o OUT.md
#include <cmath>
#include <iostream>
#include <memory>
#include <utility>
#include <optional>

#include "commands.h"
#include "monocap/eval/experiments.h"
#include "monocap/eval/pose_evaluation.h"
#include "monocap/io/atomic_file.h"
#include "monocap/util/error.h"

namespace monocap::cli {
namespace {

struct EvalFlags {
  std::string poses, truth, json_out, markdown_out;
};

void RunEval(const EvalFlags& f) {
  RefuseOverlappingPaths({{f.json_out, "--json"}, {f.markdown_out, "--markdown"}},
                         {{f.poses, "poses file"}, {f.truth, "--truth file"}});
  // An output that cannot be written is said before the work, not after.
  for (const std::string& path : {f.json_out, f.markdown_out})
    if (!path.empty()) (void)ResolveOutputFile(path);
  const PosesFile poses = ReadPosesJson(f.poses);
  const PosesFile truth = ReadPosesJson(f.truth);
  const PoseEvaluation ev = EvaluatePoses(poses, f.poses, truth, f.truth);
  for (const PoseEvaluation::Note& note : ev.notes)
    std::cerr << "monocap eval: warning: " << note.title << ": " << note.text << "\n";
  const std::string md = ev.ToMarkdown();
  std::cout << md;
  const nlohmann::json js = ev.ToJson();
  // Both paths checked before either is written: no half of the outputs.
  for (const std::string& path : {f.json_out, f.markdown_out})
    if (!path.empty()) (void)ResolveOutputFile(path);
  if (!f.json_out.empty()) WriteFileAtomically(f.json_out, js.dump(2) + "\n");
  if (!f.markdown_out.empty()) WriteFileAtomically(f.markdown_out, md);
}

struct ExperimentFlags {
  std::string which;
  std::string mocap;
  std::string out;
  std::string json_out;
  std::vector<double> noise;
  std::vector<double> azimuths;
  std::string configs = "all";
  unsigned seed = 1000;
  // Flags given that only `experiment lifting` uses (refused by calibration).
  std::vector<std::string> lifting_only;
};

// The motions of --mocap; none is an input error.
std::vector<std::filesystem::path> MotionFilesIn(const std::string& folder) {
  auto files = FindBvhFiles(folder);
  if (files.empty())
    ThrowInputError(folder, ": no motion files; expected a folder with BVH (or ASF/AMC) "
                    "motions, such as ../shared/data/mocap");
  return files;
}

void RunExperiment(const ExperimentFlags& f) {
  if (f.which != "lifting" && f.which != "calibration")
    ThrowInputError("experiment: expected 'lifting' or 'calibration', got '", f.which, "'");
  if (f.which == "calibration" && !f.lifting_only.empty())
    ThrowInputError(f.lifting_only.front(), ": applies to experiment lifting; the calibration "
                    "experiment has its own camera (azimuth 0), trials and seed");
  // An output that cannot be written is said before the sweep, not after.
  for (const std::string& path : {f.out, f.json_out})
    if (!path.empty()) (void)ResolveOutputFile(path);
  std::string md;
  nlohmann::json js;
  // Both experiments: each level a noise in pixels (nan, inf or -1 gave rows
  // of nan to the calibration table).
  for (const double n : f.noise)
    if (!(std::isfinite(n) && n >= 0 && n <= 100))
      ThrowInputError("--noise-px: ", n, "; expected noise levels of 0 to 100 pixels");
  // A level given twice made a table whose rows had more cells than its
  // header (the columns are the levels).
  const auto once = [](const std::vector<double>& values, const char* flag) {
    for (size_t i = 0; i < values.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (values[i] == values[j])
          ThrowInputError(flag, ": ", values[i], " is given twice; expected each value once");
  };
  once(f.noise, "--noise-px");
  once(f.azimuths, "--azimuth-deg");
  for (const double a : f.azimuths)
    if (!(std::abs(a) <= 360))
      ThrowInputError("--azimuth-deg: ", a, "; expected azimuths of -360 to 360 degrees");
  // No output may be a motion it reads (-o into the --mocap folder replaced
  // the motion with the table), nor the other output.
  const auto files = MotionFilesIn(f.mocap);
  std::vector<NamedPath> inputs;
  for (const std::filesystem::path& file : files) {
    inputs.push_back({file, "motion"});
    // An AMC motion's skeleton: an ASF beside it.
    if (file.extension() == ".amc") {
      std::error_code ec;
      for (const auto& e : std::filesystem::directory_iterator(file.parent_path(), ec))
        if (e.path().extension() == ".asf") inputs.push_back({e.path(), "skeleton"});
    }
  }
  RefuseOverlappingPaths({{f.out, "--out"}, {f.json_out, "--json"}}, inputs);
  if (f.which == "lifting") {
    LiftingExperimentOptions o;
    if (!f.noise.empty()) o.noise_px = f.noise;
    if (!f.azimuths.empty()) o.azimuths_deg = f.azimuths;
    o.seed = f.seed;
    if (f.configs == "sequence") o.configs = SequenceLiftingConfigs();
    else if (f.configs == "all") {
      o.configs = DefaultLiftingConfigs();
      for (auto& c : SequenceLiftingConfigs())
        if (!c.reference) o.configs.push_back(c);
    } else if (f.configs != "paper")
      ThrowInputError("--configs: expected paper, sequence or all, got '", f.configs, "'");
    const auto r = RunLiftingExperiment(files, o);
    md = r.ToMarkdown();
    js = r.ToJson();
  } else {
    GroundTruthMotion m = LoadMocapMotion(files.front());
    m = Subsample(m, SubsampleStride(m.fps, 30.0));
    CalibrationExperimentOptions o;
    if (!f.noise.empty()) o.noise_px = f.noise;
    const auto r = RunCalibrationExperiment(m, o);
    md = r.ToMarkdown();
    js = r.ToJson();
  }
  std::cout << md;
  for (const std::string& path : {f.out, f.json_out})
    if (!path.empty()) (void)ResolveOutputFile(path);
  if (!f.out.empty()) WriteFileAtomically(f.out, md);
  if (!f.json_out.empty()) WriteFileAtomically(f.json_out, js.dump(2) + "\n");
}

}  // namespace

void RegisterEvalCommand(CLI::App& app) {
  auto f = std::make_shared<EvalFlags>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Errors of poses.json against ground truth: Eq. 19 pixel error, MPJPE, PA-MPJPE");
  cmd->add_option("poses", f->poses, "poses.json of a run")->required();
  cmd->add_option("--truth", f->truth, "Ground truth in the poses.json format (truth.json)")
      ->required();
  cmd->add_option("-o,--json", f->json_out, "Write the figures as JSON");
  cmd->add_option("--markdown", f->markdown_out, "Write the table as markdown");
  cmd->callback([f] { RunEval(*f); });

  auto e = std::make_shared<ExperimentFlags>();
  CLI::App* ex = app.add_subcommand(
      "experiment", "The paper's experiments over motion capture: lifting (6.2) or calibration (6.1)");
  ex->add_option("which", e->which, "lifting or calibration")->required();
  ex->add_option("--mocap", e->mocap, "Folder of BVH motions (../shared/data/mocap)")->required();
  ex->add_option("-o,--out", e->out, "Write the markdown table here");
  ex->add_option("--json", e->json_out, "Write the figures as JSON");
  ex->add_option("--noise-px", e->noise, "2D noise levels (default 0 1 2; calibration 0 1 2 4)");
  ex->add_option("--azimuth-deg", e->azimuths, "Camera azimuths (default 0 45)");
  ex->add_option("--configs", e->configs,
                 "lifting rows: paper (the core baseline), sequence (the depth-sign policies), all")
      ->capture_default_str();
  ex->add_option("--seed", e->seed,
                 "lifting: the noise of motion i is drawn with seed + i (another seed, another "
                 "draw of the same noise)")
      ->capture_default_str();
  ex->callback([e, ex] {
    e->lifting_only.clear();
    for (const char* flag : {"--azimuth-deg", "--configs", "--seed"})
      if (ex->count(flag) > 0) e->lifting_only.push_back(flag);
    RunExperiment(*e);
  });
}

}  // namespace monocap::cli
