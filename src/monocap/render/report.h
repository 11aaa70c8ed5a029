// The paper's outputs (§6) for one run, as pictures and as an interactive
// page: front and side views of the reconstructed body (Fig. 15-16 style),
// joint trajectories, and, with ground truth, the per-joint errors (Eq. 19,
// Table 3) and MPJPE.
//
// Conventions: poses are read from poses.json (camera axes: X right, Y down,
// Z forward, metres or skeleton units). Views are orthographic and centred
// on the pelvis, up on the page is -Y: the front view is X to the right (as
// the camera sees it: a performer facing the camera has the right side on
// the viewer's left), the side view is depth Z to the right (the camera on
// the left). Trajectories are relative to the pelvis, in camera axes.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "monocap/io/poses_io.h"

namespace monocap {

struct ReportOptions {
  std::string title = "monocap reconstruction";
  int max_frames = 3000;  // longer runs are subsampled evenly in the page
  std::string Check() const;
};

// A self-contained HTML page (no external scripts or fonts): a player with
// front, side and free (drag to turn) 3D views of every frame, joint
// trajectories over time, the run's metadata (sign rules, clamped joints),
// and with `truth` the truth drawn beside the estimate and the per-joint
// error table. InputError when `poses` has no frames.
std::string MakeHtmlReport(const PosesFile& poses, const PosesFile* truth,
                           const ReportOptions& options = {});

// Front and side views of the frames at `frames` (indices into
// poses.frames), one column per frame, front above side; truth (when given,
// same frame indices matched by LiftedFrame::index) in grey beneath.
// `panel_px` is the side of each square panel. BGR, CV_8UC3.
cv::Mat DrawFrontSideViews(const PosesFile& poses, const std::vector<int>& frames,
                           const PosesFile* truth = nullptr, int panel_px = 240);

// Root-relative X, Y, Z of one joint over the frames as a plot (estimate in
// colour, truth dashed grey). BGR, CV_8UC3.
cv::Mat DrawTrajectory(const PosesFile& poses, int joint, const PosesFile* truth = nullptr,
                       int width = 720, int height = 300);

}  // namespace monocap
