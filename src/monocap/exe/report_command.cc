// monocap report POSES.json [--truth TRUTH.json] -o OUTDIR [--views N] [--joint NAME]
// The paper's outputs (§6) for one run: an interactive page and pictures.
#include <algorithm>
#include <iostream>
#include <memory>
#include <set>

#include "commands.h"
#include "monocap/io/atomic_file.h"
#include "monocap/render/report.h"
#include "monocap/util/error.h"
#include "monocap/eval/pose_evaluation.h"
#include "monocap/video/video_writer.h"
#include "options.h"

namespace monocap::cli {
namespace {

struct ReportFlags {
  std::string poses, truth, out_dir, joint = "left_wrist", title;
  bool joint_given = false;  // --joint on the command line
  int views = 6;
  ReportOptions options;
};

void RunReport(const ReportFlags& f) {
  // views.png puts the frames side by side: 24 already makes it 6,000 px wide.
  constexpr int kMaxViews = 24;
  if (f.views < 1 || f.views > kMaxViews)
    ThrowInputError("--views: ", f.views, "; expected 1 to ", kMaxViews, " frames");
  int joint = JointFromName(f.joint);
  if (joint < 0)
    ThrowInputError("--joint: unknown joint '", f.joint, "'; expected one of ", JointNameList());
  const PosesFile poses = ReadPosesJson(f.poses);
  if (poses.frames.empty()) ThrowInputError(f.poses, ": no frames to report");
  // Nothing estimated drew blank pictures with axes of +-1e308 (as eval,
  // which has nothing to score then).
  const auto valid = [&](int j) {
    return std::any_of(poses.frames.begin(), poses.frames.end(),
                       [&](const LiftedFrame& p) { return p.joints[j].valid; });
  };
  bool any = false;
  for (int j = 0; j < kNumJoints && !any; ++j) any = valid(j);
  if (!any)
    ThrowInputError(f.poses, ": no joint is valid in any of its ", poses.frames.size(),
                    " frames; nothing to draw");
  std::string joint_name = f.joint;
  if (!valid(joint)) {
    if (f.joint_given)
      ThrowInputError(f.poses, ": --joint ", f.joint, " is valid in none of its ",
                      poses.frames.size(), " frames; choose a joint the run estimated");
    // The default joint never estimated: the first limb joint that was.
    for (int j : {kLeftWrist, kRightWrist, kLeftAnkle, kRightAnkle, kLeftElbow, kRightElbow,
                  kLeftKnee, kRightKnee, kHead, kPelvis})
      if (valid(j)) {
        joint = j;
        break;
      }
    if (!valid(joint))
      for (int j = 0; j < kNumJoints; ++j)
        if (valid(j)) {
          joint = j;
          break;
        }
    joint_name = std::string(JointName(joint));
    std::cerr << "monocap report: " << f.joint << " is valid in no frame; trajectory.png shows "
              << joint_name << "\n";
  }
  if (!poses.complete)
    std::cerr << "monocap report: warning: " << f.poses
              << " is an incomplete run (metadata.complete = false); the report says so\n";
  std::unique_ptr<PosesFile> truth;
  if (!f.truth.empty()) {
    truth = std::make_unique<PosesFile>(ReadPosesJson(f.truth));
    if (const auto note = FrameRateMismatch(f.poses, poses.fps, f.truth, truth->fps))
      std::cerr << "monocap report: warning: " << *note << "\n";
    // As monocap eval: a truth of no frame of the run is another video's.
    std::set<int> indices;
    for (const LiftedFrame& t : truth->frames) indices.insert(t.index);
    if (std::none_of(poses.frames.begin(), poses.frames.end(),
                     [&](const LiftedFrame& p) { return indices.count(p.index) > 0; }))
      ThrowInputError(f.truth, ": no frame index in common with ", f.poses,
                      "; expected the ground truth of the same frames");
  }
  ReportOptions o = f.options;
  o.title = f.title.empty() ? "monocap: " + f.poses : f.title;
  // Checked before the output folder is made (MakeHtmlReport checks again).
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("report options: ", e);
  MakeOutputFolder(f.out_dir);
  const std::filesystem::path out(f.out_dir);
  WriteFileAtomically(out / "report.html", MakeHtmlReport(poses, truth.get(), o));
  const int n = static_cast<int>(poses.frames.size());
  std::vector<int> chosen;
  const int k = std::min(f.views, n);
  for (int i = 0; i < k; ++i) chosen.push_back(k == 1 ? 0 : static_cast<int>(std::lround(double(i) * (n - 1) / (k - 1))));
  WritePngAtomically(out / "views.png", DrawFrontSideViews(poses, chosen, truth.get()));
  WritePngAtomically(out / "trajectory.png", DrawTrajectory(poses, joint, truth.get()));
  std::cout << "wrote report.html, views.png (front and side views of " << k
            << (k == 1 ? " frame" : " frames")
            << "), trajectory.png (" << joint_name << ") in " << f.out_dir << "\n";
}

}  // namespace

void RegisterReportCommand(CLI::App& app) {
  auto f = std::make_shared<ReportFlags>();
  CLI::App* cmd = app.add_subcommand(
      "report", "An interactive page (report.html: front, side and 3D views, trajectories, "
                "errors) and pictures (views.png, trajectory.png) of a poses.json");
  cmd->add_option("poses", f->poses, "poses.json (from lift or track)")->required();
  cmd->add_option("--truth", f->truth, "Ground truth in the poses.json format (truth.json)");
  cmd->add_option("-o,--out", f->out_dir, "Output folder")->required();
  cmd->add_option("--views", f->views, "Frames in views.png, evenly spaced")->capture_default_str();
  CLI::Option* joint = cmd->add_option("--joint", f->joint, "Joint of trajectory.png")
                           ->capture_default_str();
  cmd->add_option("--title", f->title, "Page title");
  cmd->add_option("--max-frames", f->options.max_frames,
                  "Longer runs are subsampled evenly in the page")
      ->capture_default_str();
  cmd->callback([f, joint] {
    f->joint_given = joint->count() > 0;
    RunReport(*f);
  });
}

}  // namespace monocap::cli
