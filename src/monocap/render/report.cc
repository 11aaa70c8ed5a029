#include "monocap/render/report.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "monocap/eval/pose_evaluation.h"
#include "monocap/render/overlay.h"
#include "monocap/util/error.h"
#include "monocap/util/format.h"

namespace monocap {
namespace {

// Root-relative camera positions of a frame's valid joints.
std::array<std::optional<Eigen::Vector3d>, kNumJoints> Relative(const LiftedFrame& f) {
  std::array<std::optional<Eigen::Vector3d>, kNumJoints> out;
  if (!f.joints[kPelvis].valid) return out;
  for (int j = 0; j < kNumJoints; ++j)
    if (f.joints[j].valid) out[j] = f.joints[j].camera - f.joints[kPelvis].camera;
  return out;
}

const LiftedFrame* FindIndex(const PosesFile* file, int index) {
  if (!file) return nullptr;
  const auto it = std::lower_bound(file->frames.begin(), file->frames.end(), index,
                                   [](const LiftedFrame& f, int i) { return f.index < i; });
  return it != file->frames.end() && it->index == index ? &*it : nullptr;
}

// 1, 2 or 5 times a power of ten, the nearest at or above `rough` (> 0).
double RoundStep(double rough) {
  if (!(rough > 0)) return 1;
  const double power = std::pow(10.0, std::floor(std::log10(rough)));
  for (const double m : {1.0, 2.0, 5.0})
    if (m * power >= rough * (1 - 1e-9)) return m * power;
  return 10 * power;
}

double Extent(const PosesFile& poses, const std::vector<int>& frames) {
  double e = 0;
  for (int i : frames)
    for (const auto& p : Relative(poses.frames[i]))
      if (p) e = std::max(e, p->cwiseAbs().maxCoeff());
  return e > 0 ? e : 1.0;
}

void DrawFigure(cv::Mat& img, const std::array<std::optional<Eigen::Vector3d>, kNumJoints>& p,
                int horizontal, const cv::Point2d& centre, double px_per_unit, bool grey) {
  auto at = [&](const Eigen::Vector3d& v) {
    return cv::Point2d(centre.x + px_per_unit * v[horizontal], centre.y + px_per_unit * v.y());
  };
  for (int s = 0; s < kNumSegments; ++s) {
    const auto& a = p[ParentJointOfSegment(s)];
    const auto& b = p[ChildJoint(s)];
    if (!a || !b) continue;
    const cv::Scalar c = grey ? cv::Scalar(150, 150, 150) : SideColour(ChildJoint(s));
    cv::line(img, at(*a), at(*b), c, grey ? 1 : 2, cv::LINE_AA);
  }
  if (grey) return;
  for (const auto& q : p)
    if (q) cv::circle(img, at(*q), 3, cv::Scalar(30, 30, 30), -1, cv::LINE_AA);
}

// The estimate in the truth's units: when one is metric and the other in
// skeleton units, scaled by the ratio of their summed segment lengths over
// the frames they share (as EvaluatePoses does). 1 otherwise.
double UnitScale(const PosesFile& est, const PosesFile* truth) {
  if (!truth || est.metric == truth->metric) return 1.0;
  double se = 0, st = 0;
  for (const auto& f : est.frames) {
    const LiftedFrame* t = FindIndex(truth, f.index);
    if (!t) continue;
    for (int s = 0; s < kNumSegments; ++s) {
      const int a = ParentJointOfSegment(s), b = ChildJoint(s);
      if (!f.joints[a].valid || !f.joints[b].valid || !t->joints[a].valid || !t->joints[b].valid)
        continue;
      se += (f.joints[a].camera - f.joints[b].camera).norm();
      st += (t->joints[a].camera - t->joints[b].camera).norm();
    }
  }
  return se > 0 && st > 0 ? st / se : 1.0;
}

PosesFile Scaled(const PosesFile& p, double k) {
  PosesFile out = p;
  for (auto& f : out.frames)
    for (auto& j : f.joints) j.camera *= k;
  return out;
}

nlohmann::json FramePositions(const LiftedFrame& f) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : Relative(f)) {
    if (p) a.push_back({std::round(p->x() * 1e4) / 1e4, std::round(p->y() * 1e4) / 1e4,
                        std::round(p->z() * 1e4) / 1e4});
    else a.push_back(nullptr);
  }
  return a;
}

constexpr const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>@TITLE@</title>
<style>
body{font:14px/1.4 system-ui,sans-serif;margin:16px;background:#fafafa;color:#222}
h1{font-size:20px;margin:0 0 8px} h2{font-size:16px;margin:18px 0 6px}
.views{display:flex;gap:12px;flex-wrap:wrap} .views figure{margin:0}
figcaption{font-size:12px;color:#555;text-align:center}
canvas{background:#fff;border:1px solid #ccc}
#controls{margin:10px 0;display:flex;gap:10px;align-items:center}
#slider{width:480px} table{border-collapse:collapse;font-size:13px}
td,th{border:1px solid #ccc;padding:2px 8px;text-align:right} th{background:#eee}
td:first-child{text-align:left} pre{background:#fff;border:1px solid #ccc;padding:8px;max-height:260px;overflow:auto}
.legend span{display:inline-block;width:12px;height:3px;margin:0 4px 3px 10px;vertical-align:middle}
</style></head><body>
<h1>@TITLE@</h1>
<div id="summary"></div>
<div class="legend">performer's <span style="background:#e63c3c"></span>right
<span style="background:#288ce6"></span>left <span style="background:#3cb43c"></span>trunk
<span style="background:#969696"></span>ground truth</div>
<div id="controls"><button id="play">Play</button>
<input id="slider" type="range" min="0" value="0"><span id="label"></span></div>
<div class="views">
<figure><canvas id="front" width="300" height="360"></canvas><figcaption>front (as the camera sees it)</figcaption></figure>
<figure><canvas id="side" width="300" height="360"></canvas><figcaption>side (depth to the right)</figcaption></figure>
<figure><canvas id="free" width="360" height="360"></canvas><figcaption>3D: drag to turn</figcaption></figure>
</div>
<h2>Trajectory <select id="joint"></select> relative to the pelvis</h2>
<canvas id="traj" width="980" height="260"></canvas>
<div id="errors"></div>
<h2>Run</h2><pre id="meta"></pre>
<script id="data" type="application/json">@DATA@</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const N = D.frames.length, J = D.joints.length;
const colours = ["#3cb43c", "#e63c3c", "#288ce6"];
let cur = 0, playing = false, yaw = 0.7, pitch = 0.25, last = 0;
let extent = 1e-9;
for (const f of D.est) for (const p of f) if (p) for (const c of p) extent = Math.max(extent, Math.abs(c));
const slider = document.getElementById("slider");
slider.max = N - 1;
function project(view, p) {
  if (view === "front") return [p[0], p[1]];
  if (view === "side") return [p[2], p[1]];
  const x = p[0] * Math.cos(yaw) + p[2] * Math.sin(yaw);
  const z = -p[0] * Math.sin(yaw) + p[2] * Math.cos(yaw);
  return [x, p[1] * Math.cos(pitch) - z * Math.sin(pitch)];
}
function figure(ctx, pts, view, grey, w, h) {
  const s = 0.42 * Math.min(w, h) / extent;
  const at = p => { const q = project(view, p); return [w / 2 + s * q[0], h / 2 + s * q[1]]; };
  ctx.lineWidth = grey ? 1.5 : 3;
  for (const [a, b] of D.edges) {
    if (!pts[a] || !pts[b]) continue;
    const A = at(pts[a]), B = at(pts[b]);
    ctx.strokeStyle = grey ? "#969696" : colours[D.side[b]];
    ctx.beginPath(); ctx.moveTo(A[0], A[1]); ctx.lineTo(B[0], B[1]); ctx.stroke();
  }
  if (grey) return;
  ctx.fillStyle = "#222";
  for (const p of pts) if (p) { const A = at(p); ctx.beginPath(); ctx.arc(A[0], A[1], 3, 0, 7); ctx.fill(); }
}
function drawViews() {
  for (const view of ["front", "side", "free"]) {
    const c = document.getElementById(view), ctx = c.getContext("2d");
    ctx.clearRect(0, 0, c.width, c.height);
    if (D.truth && D.truth[cur]) figure(ctx, D.truth[cur], view, true, c.width, c.height);
    figure(ctx, D.est[cur], view, false, c.width, c.height);
  }
  const flags = D.flags ? D.flags[cur] : "";
  document.getElementById("label").textContent =
      "frame " + D.frames[cur] + " (" + (cur + 1) + "/" + N + ")" + (flags ? "  " + flags : "");
  drawTrajectory();
}
function drawTrajectory() {
  const c = document.getElementById("traj"), ctx = c.getContext("2d");
  const j = +document.getElementById("joint").value, w = c.width, h = c.height, pad = 30;
  ctx.clearRect(0, 0, w, h);
  let lo = Infinity, hi = -Infinity;
  const series = D.truth ? [D.est, D.truth] : [D.est];
  for (const s of series) for (const f of s) if (f && f[j]) for (const v of f[j]) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!(hi > lo)) { lo -= 1; hi += 1; }
  const X = i => pad + (w - 2 * pad) * (N > 1 ? i / (N - 1) : 0.5);
  const Y = v => h - pad - (h - 2 * pad) * (v - lo) / (hi - lo);
  ctx.strokeStyle = "#ddd"; ctx.lineWidth = 1; ctx.beginPath(); ctx.moveTo(pad, Y(0)); ctx.lineTo(w - pad, Y(0)); ctx.stroke();
  const axisColours = ["#d62728", "#2ca02c", "#1f77b4"];
  series.forEach((s, si) => {
    for (let k = 0; k < 3; ++k) {
      ctx.strokeStyle = si ? "#999" : axisColours[k]; ctx.setLineDash(si ? [4, 3] : []); ctx.lineWidth = si ? 1 : 1.8;
      ctx.beginPath(); let pen = false;
      for (let i = 0; i < N; ++i) {
        const p = s[i] && s[i][j];
        if (!p) { pen = false; continue; }
        if (pen) ctx.lineTo(X(i), Y(p[k])); else ctx.moveTo(X(i), Y(p[k]));
        pen = true;
      }
      ctx.stroke();
    }
  });
  ctx.setLineDash([]);
  ctx.strokeStyle = "#000"; ctx.beginPath(); ctx.moveTo(X(cur), pad / 2); ctx.lineTo(X(cur), h - pad / 2); ctx.stroke();
  ctx.fillStyle = "#333"; ctx.font = "12px sans-serif";
  ctx.fillText("X (right)", w - pad - 190, 14); ctx.fillStyle = axisColours[0]; ctx.fillRect(w - pad - 205, 8, 12, 3);
  ctx.fillStyle = "#333"; ctx.fillText("Y (down)", w - pad - 120, 14); ctx.fillStyle = axisColours[1]; ctx.fillRect(w - pad - 135, 8, 12, 3);
  ctx.fillStyle = "#333"; ctx.fillText("Z (depth)", w - pad - 50, 14); ctx.fillStyle = axisColours[2]; ctx.fillRect(w - pad - 65, 8, 12, 3);
  ctx.fillStyle = "#333"; ctx.fillText(hi.toFixed(2) + " " + D.units, 2, pad - 4); ctx.fillText(lo.toFixed(2), 2, h - pad + 14);
}
function tick(t) {
  if (!playing) return;
  if (t - last >= 1000 / (D.fps || 30)) { cur = (cur + 1) % N; slider.value = cur; drawViews(); last = t; }
  requestAnimationFrame(tick);
}
document.getElementById("play").onclick = e => {
  playing = !playing; e.target.textContent = playing ? "Pause" : "Play";
  if (playing) requestAnimationFrame(tick);
};
slider.oninput = () => { cur = +slider.value; drawViews(); };
const sel = document.getElementById("joint");
D.joints.forEach((n, i) => { const o = document.createElement("option"); o.value = i; o.textContent = n; sel.appendChild(o); });
sel.value = D.joints.indexOf("left_wrist");
sel.onchange = drawTrajectory;
const free = document.getElementById("free");
let drag = null;
free.onmousedown = e => { drag = [e.clientX, e.clientY, yaw, pitch]; };
window.onmouseup = () => { drag = null; };
window.onmousemove = e => {
  if (!drag) return;
  yaw = drag[2] + (e.clientX - drag[0]) * 0.01;
  pitch = Math.max(-1.5, Math.min(1.5, drag[3] + (e.clientY - drag[1]) * 0.01));
  drawViews();
};
document.getElementById("summary").textContent = D.summary;
if (D.errors) {
  const e = D.errors;
  let html = "<h2>Errors against the ground truth (" + e.frames + " frames)</h2><p>MPJPE median " +
      (1000 * e.mpjpe.median).toFixed(1) + " mm, PA-MPJPE median " + (1000 * e.pa_mpjpe.median).toFixed(1) +
      " mm; mean pixel error over elbows, wrists, knees and ankles (Eq. 19) " + e.limb_pixel_error.toFixed(2) +
      " px" + (e.units === "m" ? "" : " (3D errors in the truth's units x 1000)") + "</p>";
  html += "<table><tr><th>joint</th><th>average pixel error</th><th>max pixel error</th><th>3D error (mm)</th></tr>";
  for (const n of D.joints) {
    const r = e.joints[n];
    html += "<tr><td>" + n + "</td><td>" + r.average_pixel_error.toFixed(2) + "</td><td>" +
        r.max_pixel_error.toFixed(2) + "</td><td>" + (1000 * r.error3d).toFixed(1) + "</td></tr>";
  }
  document.getElementById("errors").innerHTML = html + "</table>";
}
document.getElementById("meta").textContent = JSON.stringify(D.metadata, null, 2);
drawViews();
document.body.dataset.frames = N;
document.body.dataset.ready = "1";
</script></body></html>
)HTML";

std::string ReplaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

std::string HtmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

}  // namespace

std::string ReportOptions::Check() const {
  if (max_frames < 1) return "max_frames must be >= 1";
  return {};
}

std::string MakeHtmlReport(const PosesFile& input, const PosesFile* truth, const ReportOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("report options: ", e);
  if (input.frames.empty()) ThrowInputError("report: the poses have no frames");
  const double unit_scale = UnitScale(input, truth);
  const PosesFile poses = Scaled(input, unit_scale);
  const int n = static_cast<int>(poses.frames.size());
  const int step = std::max(1, (n + o.max_frames - 1) / o.max_frames);
  nlohmann::json d;
  d["title"] = o.title;
  d["units"] = (truth ? truth->metric : poses.metric) ? "m" : "units";
  double fps = 30;
  // A missing, zero, negative or non-numeric frame rate plays at 30 fps.
  if (poses.metadata_json.contains("fps") && poses.metadata_json["fps"].is_number() &&
      poses.metadata_json["fps"].get<double>() > 0 &&
      std::isfinite(poses.metadata_json["fps"].get<double>()))
    fps = poses.metadata_json["fps"].get<double>();
  d["fps"] = fps / step;
  for (int j = 0; j < kNumJoints; ++j) {
    d["joints"].push_back(std::string(JointName(j)));
    d["side"].push_back(JointSide(j));
  }
  for (int s = 0; s < kNumSegments; ++s) d["edges"].push_back({ParentJointOfSegment(s), ChildJoint(s)});
  d["frames"] = nlohmann::json::array();
  d["est"] = nlohmann::json::array();
  d["flags"] = nlohmann::json::array();
  nlohmann::json tr = nlohmann::json::array();
  int clamped = 0, missing = 0, with_truth = 0;
  std::map<std::string, int> rules;
  for (int i = 0; i < n; i += step) {
    const LiftedFrame& f = poses.frames[i];
    d["frames"].push_back(f.index);
    d["est"].push_back(FramePositions(f));
    int fc = 0;
    for (const auto& jt : f.joints) {
      if (!jt.valid) ++missing;
      else if (jt.clamped) ++fc;
      if (jt.valid && !jt.rule.empty()) ++rules[jt.rule];
    }
    clamped += fc;
    d["flags"].push_back(fc ? std::to_string(fc) + " clamped" : "");
    const LiftedFrame* t = FindIndex(truth, f.index);
    if (t) ++with_truth;
    tr.push_back(t ? FramePositions(*t) : nlohmann::json(nullptr));
  }
  if (truth) d["truth"] = tr;
  std::ostringstream summary;
  if (!poses.complete)
    summary << "INCOMPLETE RUN (metadata.complete = false: stopped early), ";
  summary << n << " frames" << (step > 1 ? " (every " + std::to_string(step) + "th shown)" : "")
          << " at " << Fixed(fps, 1) << " fps, " << (poses.metric ? "metres" : "skeleton units")
          << "; " << clamped << " clamped and " << missing << " missing joint estimates";
  if (!rules.empty()) {
    summary << "; decided by:";
    for (const auto& [r, c] : rules) summary << " " << r << " " << c;
  }
  if (truth) summary << "; ground truth for " << with_truth << " shown frames";
  if (unit_scale != 1.0)
    summary << "; the estimate (skeleton units) is drawn scaled by " << Fixed(unit_scale, 5)
            << " to the truth's metres";
  d["summary"] = summary.str();
  if (truth && with_truth > 0) d["errors"] = EvaluatePoses(input, *truth).ToJson();
  d["metadata"] = poses.metadata_json;
  // Inside <script>: "</" would end the element; "<\/" is the same JSON.
  const std::string data = ReplaceAll(d.dump(), "</", "<\\/");
  std::string page = ReplaceAll(kPage, "@TITLE@", HtmlEscape(o.title));
  return ReplaceAll(page, "@DATA@", data);
}

cv::Mat DrawFrontSideViews(const PosesFile& input, const std::vector<int>& frames,
                           const PosesFile* truth, int panel) {
  const PosesFile poses = Scaled(input, UnitScale(input, truth));
  MONOCAP_CHECK(panel >= 40, "views: panel too small");
  if (frames.empty()) ThrowInputError("views: no frames chosen");
  for (int i : frames)
    if (i < 0 || i >= static_cast<int>(poses.frames.size()))
      ThrowInputError("views: frame position ", i, " outside the ", poses.frames.size(), " frames");
  const int label = 22;
  cv::Mat img(2 * panel + label, panel * static_cast<int>(frames.size()), CV_8UC3,
              cv::Scalar(255, 255, 255));
  const double ppu = 0.42 * panel / Extent(poses, frames);
  for (size_t c = 0; c < frames.size(); ++c) {
    const LiftedFrame& f = poses.frames[frames[c]];
    const LiftedFrame* t = FindIndex(truth, f.index);
    for (int row = 0; row < 2; ++row) {
      const cv::Point2d centre(panel * (c + 0.5), label + panel * (row + 0.5));
      const int horizontal = row == 0 ? 0 : 2;  // front: X; side: Z
      if (t) DrawFigure(img, Relative(*t), horizontal, centre, ppu, true);
      DrawFigure(img, Relative(f), horizontal, centre, ppu, false);
    }
    // In the panel's corner, which the figure (within 0.42 of the panel
    // about its centre) leaves free.
    cv::putText(img, "frame " + std::to_string(f.index),
                {static_cast<int>(panel * c) + 6, label + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    cv::line(img, {static_cast<int>(panel * c), label}, {static_cast<int>(panel * c), img.rows},
             cv::Scalar(220, 220, 220));
  }
  cv::line(img, {0, label + panel}, {img.cols, label + panel}, cv::Scalar(220, 220, 220));
  // What the rows and colours are, in the first column and the title strip.
  const auto small = [&](const std::string& text, cv::Point at, const cv::Scalar& colour) {
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
    int baseline = 0;
    return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline).width;
  };
  const cv::Scalar text(90, 90, 90);
  struct Key { const char* name; cv::Scalar colour; };
  std::vector<Key> keys = {{"right", SideColour(kRightWrist)},
                           {"left", SideColour(kLeftWrist)},
                           {"trunk", SideColour(kChest)}};
  if (truth) keys.push_back({"truth", cv::Scalar(150, 150, 150)});
  int legend = 0;  // its width, to right-align it
  for (const Key& k : keys) {
    int baseline = 0;
    legend += 16 + cv::getTextSize(k.name, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline).width + 10;
  }
  int x = std::max(6, img.cols - legend - 6);
  for (const Key& k : keys) {
    cv::line(img, {x, 11}, {x + 12, 11}, k.colour, 2, cv::LINE_AA);
    x += 16 + small(k.name, {x + 16, 15}, text) + 10;
  }
  // The rows, where the strip has room left of the key.
  for (const char* rows : {"front above, side below (the camera on its left)", "front / side"}) {
    int baseline = 0;
    if (cv::getTextSize(rows, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline).width + 20 <
        img.cols - legend - 6) {
      small(rows, {6, 15}, text);
      break;
    }
  }
  return img;
}

cv::Mat DrawTrajectory(const PosesFile& input, int joint, const PosesFile* truth, int w, int h) {
  const PosesFile poses = Scaled(input, UnitScale(input, truth));
  MONOCAP_CHECK(joint >= 0 && joint < kNumJoints, "trajectory: joint ", joint);
  MONOCAP_CHECK(w >= 100 && h >= 60, "trajectory: plot too small");
  if (poses.frames.empty()) ThrowInputError("trajectory: the poses have no frames");
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const int n = static_cast<int>(poses.frames.size());
  const int pad = 28;
  double lo = 1e300, hi = -1e300;
  auto value = [&](const LiftedFrame& f) -> std::optional<Eigen::Vector3d> {
    const auto r = Relative(f);
    return r[joint];
  };
  for (const auto& f : poses.frames)
    if (const auto v = value(f)) lo = std::min(lo, v->minCoeff()), hi = std::max(hi, v->maxCoeff());
  if (truth)
    for (const auto& f : truth->frames)
      if (const auto v = value(f)) lo = std::min(lo, v->minCoeff()), hi = std::max(hi, v->maxCoeff());
  if (!(hi > lo)) lo -= 1, hi += 1;
  auto X = [&](int i) { return pad + (w - 2.0 * pad) * (n > 1 ? double(i) / (n - 1) : 0.5); };
  auto Y = [&](double v) { return h - pad - (h - 2.0 * pad) * (v - lo) / (hi - lo); };
  const cv::Scalar axis[3] = {{40, 40, 214}, {44, 160, 44}, {180, 119, 31}};
  cv::Scalar tint[3];
  for (int k = 0; k < 3; ++k) tint[k] = 0.45 * axis[k] + 0.55 * cv::Scalar(255, 255, 255);
  // Grid lines at round values (with their values at the left), the
  // pelvis's level (0) darker, and round frame numbers along the bottom.
  const double step = RoundStep((hi - lo) / 4);
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
    const int y = static_cast<int>(std::lround(Y(v)));
    const bool zero = std::abs(v) < 1e-9 * step;
    cv::line(img, {pad, y}, {w - pad, y}, zero ? cv::Scalar(170, 170, 170) : cv::Scalar(232, 232, 232));
    cv::putText(img, Fixed(zero ? 0.0 : v, step < 0.1 ? 2 : 1), {2, y + 4},
                cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  }
  if (n > 1) {
    const int first = poses.frames.front().index, last = poses.frames.back().index;
    const double frame_step = std::max(1.0, RoundStep((last - first) / 6.0));
    for (double fv = std::ceil(first / frame_step) * frame_step; fv <= last; fv += frame_step) {
      // The frame's position along the axis (by index, as the curves are by
      // position in the file: the same when no frame is missing).
      const double x = pad + (w - 2.0 * pad) * (fv - first) / std::max(1, last - first);
      cv::line(img, {static_cast<int>(x), h - pad}, {static_cast<int>(x), h - pad + 4},
               cv::Scalar(120, 120, 120));
      cv::putText(img, std::to_string(static_cast<long>(fv)), {static_cast<int>(x) - 6, h - pad + 15},
                  cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
    }
  }
  for (int k = 0; k < 3; ++k) {
    // The last point of each line, if the line goes on (a plain flag: GCC
    // took std::optional<cv::Point2d> here for maybe-uninitialised).
    cv::Point2d prev, prev_t;
    bool has_prev = false, has_prev_t = false;
    for (int i = 0; i < n; ++i) {
      const auto v = value(poses.frames[i]);
      has_prev = has_prev && v;
      if (v) {
        const cv::Point2d p(X(i), Y((*v)[k]));
        if (has_prev) cv::line(img, prev, p, axis[k], 2, cv::LINE_AA);
        prev = p;
        has_prev = true;
      }
      const LiftedFrame* t = FindIndex(truth, poses.frames[i].index);
      const auto tv = t ? value(*t) : std::nullopt;
      has_prev_t = has_prev_t && tv;
      if (tv) {
        const cv::Point2d p(X(i), Y((*tv)[k]));
        // Dashed, in a light tint of its axis's colour.
        if (has_prev_t && i % 2 == 0) cv::line(img, prev_t, p, tint[k], 2, cv::LINE_AA);
        prev_t = p;
        has_prev_t = true;
      }
    }
  }
  // The units, and the frames along the bottom; the values' range at the
  // left (above and below the curves, not under them).
  const std::string units = poses.metric ? "m" : "relative units";
  cv::putText(img, std::string(JointName(joint)) + " - pelvis (" + units +
                       ", Y down): X red, Y green, Z blue" + (truth ? "; truth dashed" : ""),
              {pad + 12, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(40, 40, 40), 1,
              cv::LINE_AA);
  int baseline = 0;
  const cv::Size size = cv::getTextSize("frame", cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline);
  cv::putText(img, "frame", {w - pad - size.width, h - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  return img;
}

}  // namespace monocap
