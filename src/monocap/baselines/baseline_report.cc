#include "monocap/baselines/baseline_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "monocap/util/error.h"
#include "monocap/util/format.h"

namespace monocap {
namespace {

using json = nlohmann::json;

// Table rows: the paper's Table 3 joints first, then the others.
std::vector<int> RowOrder() {
  std::vector<int> rows(LimbJoints().begin(), LimbJoints().end());
  for (int j : {kPelvis, kChest, kNeckBase, kHead, kRightShoulder, kLeftShoulder, kRightHip,
                kLeftHip})
    rows.push_back(j);
  return rows;
}

std::string Pretty(std::string_view name) {
  std::string out(name);
  std::replace(out.begin(), out.end(), '_', ' ');
  if (!out.empty()) out[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[0])));
  return out;
}

json Optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

}  // namespace

NamedRun RunFromPoses(const std::string& name, const PosesFile& poses, const std::string& source) {
  NamedRun run;
  run.name = name;
  run.source = source;
  for (const LiftedFrame& f : poses.frames) {
    run.frame_indices.push_back(f.index);
    ImagePoints p;
    std::array<bool, kNumJoints> valid{};
    for (int j = 0; j < kNumJoints; ++j) {
      p[j] = f.joints[j].image;
      valid[j] = f.joints[j].valid;
    }
    run.points.push_back(p);
    run.valid.push_back(valid);
  }
  const json& meta = poses.metadata_json;
  if (const auto it = meta.find("ms_per_frame"); it != meta.end() && it->is_number())
    run.ms_per_frame = it->get<double>();
  if (const auto it = meta.find("cpu_ms_per_frame"); it != meta.end() && it->is_number())
    run.cpu_ms_per_frame = it->get<double>();
  // `monocap track` output: metadata.tracking.summary.tracking_fps (decoding excluded).
  if (!run.ms_per_frame) {
    const json* node = &meta;
    for (const char* key : {"tracking", "summary", "tracking_fps"}) {
      if (!node->is_object() || !node->contains(key)) {
        node = nullptr;
        break;
      }
      node = &(*node)[key];
    }
    if (node && node->is_number() && node->get<double>() > 0)
      run.ms_per_frame = 1e3 / node->get<double>();
  }
  return run;
}

std::string BaselineTableOptions::Check() const {
  if (!(person_height_px > 0 && std::isfinite(person_height_px)))
    return "person height in pixels must be positive";
  if (!(lost_fraction > 0 && lost_fraction <= 1))
    return "lost fraction must be more than 0 and at most 1 (of the person's height)";
  return "";
}

BaselineReport EvaluateRuns(const std::vector<NamedRun>& runs, const std::vector<int>& truth_frames,
                            const std::vector<ImagePoints>& truth,
                            const BaselineTableOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("baseline table: ", e);
  MONOCAP_CHECK(truth_frames.size() == truth.size());
  BaselineReport report;
  report.options = options;
  report.truth_frames = static_cast<int>(truth.size());
  const double threshold = report.LostThresholdPx();
  std::map<int, size_t> truth_at;
  for (size_t i = 0; i < truth_frames.size(); ++i) truth_at[truth_frames[i]] = i;

  for (const NamedRun& run : runs) {
    MONOCAP_CHECK(run.points.size() == run.frame_indices.size());
    MONOCAP_CHECK(run.valid.empty() || run.valid.size() == run.points.size());
    // Sort the run's frames, hold invalid joints.
    std::vector<size_t> order(run.points.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return run.frame_indices[a] < run.frame_indices[b];
    });
    std::vector<ImagePoints> held(order.size());
    for (int j = 0; j < kNumJoints; ++j) {
      std::optional<Eigen::Vector2d> last;
      for (size_t k = 0; k < order.size(); ++k) {
        const size_t i = order[k];
        if (run.valid.empty() || run.valid[i][j]) {
          last = run.points[i][j];
          break;
        }
      }
      if (!last)
        ThrowInputError(run.name, " (", run.source, "): joint ", JointName(j),
                        " is never valid");
      for (size_t k = 0; k < order.size(); ++k) {
        const size_t i = order[k];
        if (run.valid.empty() || run.valid[i][j]) last = run.points[i][j];
        held[k][j] = *last;
      }
    }
    std::vector<ImagePoints> est, ref;
    for (size_t k = 0; k < order.size(); ++k) {
      const auto it = truth_at.find(run.frame_indices[order[k]]);
      if (it == truth_at.end()) continue;
      est.push_back(held[k]);
      ref.push_back(truth[it->second]);
    }
    if (est.empty())
      ThrowInputError(run.name, " (", run.source, "): no frame in common with the truth");

    RunEvaluation ev;
    ev.name = run.name;
    ev.source = run.source;
    ev.frames = static_cast<int>(est.size());
    ev.pixels = EvaluatePixels(est, ref);
    for (int j = 0; j < kNumJoints; ++j) ev.all_mean += ev.pixels.average[j] / kNumJoints;
    ev.limb_mean_pct = 100.0 * ev.pixels.limb_mean / options.person_height_px;
    for (int j = 0; j < kNumJoints; ++j) {
      int run_length = 0;
      for (size_t i = 0; i < est.size(); ++i) {
        if ((est[i][j] - ref[i][j]).norm() > threshold) {
          ++ev.lost_frames[j];
          ev.longest_lost_run[j] = std::max(ev.longest_lost_run[j], ++run_length);
        } else {
          run_length = 0;
        }
      }
    }
    for (int j : LimbJoints()) {
      ev.limb_lost_frames += ev.lost_frames[j];
      ev.longest_lost_limb = std::max(ev.longest_lost_limb, ev.longest_lost_run[j]);
    }
    ev.ms_per_frame = run.ms_per_frame;
    ev.init_ms = run.init_ms;
    ev.cpu_ms_per_frame = run.cpu_ms_per_frame;
    report.runs.push_back(ev);
  }
  return report;
}

std::string BaselineReport::ToMarkdown() const {
  std::ostringstream md;
  md << "## " << options.title << "\n\n";
  for (const auto& note : options.notes) md << note << "\n\n";
  md << "Person height " << Fixed(options.person_height_px, 0) << " px; a joint is lost in a "
     << "frame when its error exceeds " << Fixed(100 * options.lost_fraction, 0) << "% of it ("
     << Fixed(LostThresholdPx(), 1) << " px). " << truth_frames << " truth frames.";
  if (options.decode_ms_per_frame) {
    md << " Decoding alone: " << Fixed(*options.decode_ms_per_frame, 2) << " ms/frame";
    if (options.decode_cpu_ms_per_frame)
      md << " (process CPU " << Fixed(*options.decode_cpu_ms_per_frame, 2) << " ms/frame)";
    md << ".";
  }
  md << "\n\n";

  auto header = [&](const char* first) {
    md << "| " << first << " |";
    for (const auto& r : runs) md << " " << r.name << " |";
    md << "\n|---|";
    for (size_t i = 0; i < runs.size(); ++i) md << "---:|";
    md << "\n";
  };
  auto row = [&](const std::string& label, auto cell) {
    md << "| " << label << " |";
    for (const auto& r : runs) md << " " << cell(r) << " |";
    md << "\n";
  };
  md << "Average pixel error per joint (Eq. 19), px:\n\n";
  header("Joint");
  const std::vector<int> rows = RowOrder();
  for (size_t k = 0; k < rows.size(); ++k) {
    const int j = rows[k];
    row(Pretty(JointName(j)), [&](const RunEvaluation& r) { return Fixed(r.pixels.average[j], 1); });
    if (k + 1 == LimbJoints().size()) {
      row("**Limb mean, px**",
          [](const RunEvaluation& r) { return "**" + Fixed(r.pixels.limb_mean, 1) + "**"; });
      row("Limb mean, % of height",
          [](const RunEvaluation& r) { return Fixed(r.limb_mean_pct, 1) + "%"; });
    }
  }
  row("All 16 joints mean, px", [](const RunEvaluation& r) { return Fixed(r.all_mean, 1); });
  row("Limb joint-frames lost", [](const RunEvaluation& r) {
    const int total = r.frames * static_cast<int>(LimbJoints().size());
    return std::to_string(r.limb_lost_frames) + " (" +
           Fixed(total > 0 ? 100.0 * r.limb_lost_frames / total : 0.0, 0) + "%)";
  });
  row("Longest lost run, frames (worst limb joint)",
      [](const RunEvaluation& r) { return std::to_string(r.longest_lost_limb); });
  auto ms = [](const std::optional<double>& v) {
    return v ? Fixed(*v, *v < 10 ? 2 : 1) : std::string("–");
  };
  row("ms/frame (16 joints, wall)", [&](const RunEvaluation& r) { return ms(r.ms_per_frame); });
  row("CPU ms/frame (16 joints)", [&](const RunEvaluation& r) { return ms(r.cpu_ms_per_frame); });
  row("Frames evaluated", [](const RunEvaluation& r) { return std::to_string(r.frames); });

  md << "\nFrames lost per joint (error > " << Fixed(LostThresholdPx(), 1)
     << " px): lost frames / longest consecutive run:\n\n";
  header("Joint");
  for (int j : rows)
    row(Pretty(JointName(j)), [&](const RunEvaluation& r) {
      return std::to_string(r.lost_frames[j]) + " / " + std::to_string(r.longest_lost_run[j]);
    });
  return md.str();
}

json BaselineReport::ToJson() const {
  json out = {{"title", options.title},
              {"person_height_px", options.person_height_px},
              {"lost_fraction", options.lost_fraction},
              {"lost_threshold_px", LostThresholdPx()},
              {"truth_frames", truth_frames},
              {"decode_ms_per_frame", Optional(options.decode_ms_per_frame)},
              {"decode_cpu_ms_per_frame", Optional(options.decode_cpu_ms_per_frame)},
              {"notes", options.notes}};
  json list = json::array();
  for (const auto& r : runs) {
    json joints = json::object();
    for (int j = 0; j < kNumJoints; ++j)
      joints[std::string(JointName(j))] = {{"average_px", r.pixels.average[j]},
                                           {"max_px", r.pixels.max[j]},
                                           {"lost_frames", r.lost_frames[j]},
                                           {"longest_lost_run", r.longest_lost_run[j]}};
    list.push_back({{"name", r.name},
                    {"source", r.source},
                    {"frames", r.frames},
                    {"limb_mean_px", r.pixels.limb_mean},
                    {"limb_mean_pct_of_height", r.limb_mean_pct},
                    {"all_mean_px", r.all_mean},
                    {"limb_lost_frames", r.limb_lost_frames},
                    {"longest_lost_limb_run", r.longest_lost_limb},
                    {"ms_per_frame", Optional(r.ms_per_frame)},
                    {"cpu_ms_per_frame", Optional(r.cpu_ms_per_frame)},
                    {"init_ms", Optional(r.init_ms)},
                    {"joints", joints}});
  }
  out["runs"] = list;
  return out;
}

}  // namespace monocap
