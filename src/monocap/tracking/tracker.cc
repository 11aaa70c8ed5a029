#include "monocap/tracking/tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "monocap/lifting/depth.h"
#include "monocap/util/error.h"



namespace monocap {

std::string MatcherName(MatcherKind m) { return m == MatcherKind::kPaper ? "paper" : "combined"; }

MatcherKind MatcherFromName(const std::string& name) {
  if (name == "paper") return MatcherKind::kPaper;
  if (name == "combined") return MatcherKind::kCombined;
  ThrowInputError("matcher: expected paper or combined, got '", name, "'");
}

std::vector<std::string> MatcherNames() { return {"paper", "combined"}; }

std::string RootScaleTrackingName(RootScaleTracking r) {
  switch (r) {
    case RootScaleTracking::kConstant: return "constant";
    case RootScaleTracking::kTemplate: return "per-frame";
    case RootScaleTracking::kTemplateAndBody: return "body";
  }
  return "?";
}

RootScaleTracking RootScaleTrackingFromName(const std::string& name) {
  for (RootScaleTracking r : {RootScaleTracking::kConstant, RootScaleTracking::kTemplate,
                              RootScaleTracking::kTemplateAndBody})
    if (name == RootScaleTrackingName(r)) return r;
  ThrowInputError("--root: expected constant, per-frame or body, got '", name, "'");
}

std::string TrackerOptions::Check() const {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!(std::isfinite(search_gain) && search_gain > 0)) return "search_gain must be positive";
  if (!(nonneg(search_floor_px) && nonneg(search_ceiling_px)))
    return "search floor and ceiling must be non-negative numbers of pixels";
  if (search_floor_px > search_ceiling_px)
    return StrCat("search floor (", search_floor_px, " px) exceeds the ceiling (",
                            search_ceiling_px, " px)");
  if (search_ceiling_px > 200) return "search ceiling above 200 px";
  if (search_floor_px < 1) return "search floor below 1 px";
  if (coarse_step < 1 || coarse_step > 8) return "coarse_step must be in [1, 8]";
  if (pixel_budget < 0 || refine_pixel_budget < 0)
    return "pixel budgets must be >= 0 (0: all pixels)";
  if (refine_candidates < 0 || refine_candidates > 16) return "refine_candidates must be in [0, 16]";
  for (double e : {hand_extension, foot_extension, head_extension})
    if (!(std::isfinite(e) && e >= 0 && e <= 2)) return "leaf extensions must be in [0, 2]";
  if (const std::string e = binning.Check(); !e.empty()) return e;
  if (!(width_scale > 0 && width_scale <= 4)) return "width_scale must be in (0, 4]";
  if (!(root_template_width > 0 && root_template_height > 0))
    return "root template size factors must be positive";
  if (!(std::abs(root_template_raise) <= 1)) return "root_template_raise must be in [-1, 1]";
  if (!(root_template_update >= 0 && root_template_update <= 1))
    return "root_template_update must be in [0, 1]";
  if (!(nonneg(root_search_floor_px) && nonneg(root_search_ceiling_px) &&
        root_search_floor_px <= root_search_ceiling_px))
    return "root search floor and ceiling must be non-negative, floor <= ceiling";
  if (root_scale_tracking == RootScaleTracking::kTemplateAndBody) {
    // The template's cue: the last size and a step on each side.
    const bool has_one = std::count(root_scale_steps.begin(), root_scale_steps.end(), 1.0) == 1;
    const bool below = std::any_of(root_scale_steps.begin(), root_scale_steps.end(),
                                   [](double q) { return q < 1; });
    const bool above = std::any_of(root_scale_steps.begin(), root_scale_steps.end(),
                                   [](double q) { return q > 1; });
    if (root_scale_steps.size() != 3 || !has_one || !below || !above)
      return "root scale tracking 'body' needs root_scale_steps {q-, 1, q+} with q- < 1 < q+";
    if (matcher != MatcherKind::kCombined)
      return "root scale tracking 'body' needs the combined matcher (the torso's fit uses its "
             "terms)";
    if (!(root_body_scale_step > 0 && root_body_scale_step <= 0.1))
      return "root_body_scale_step must be in (0, 0.1]";
    if (!(root_body_scale_dead_zone >= 0 && root_body_scale_dead_zone < root_body_scale_step))
      return "root_body_scale_dead_zone must be in [0, root_body_scale_step)";
  }
  if (root_scale_tracking != RootScaleTracking::kConstant) {
    if (root_scale_steps.empty()) return "per-frame root scale needs root_scale_steps";
    for (double q : root_scale_steps)
      if (!(q > 0.5 && q < 2)) return "root_scale_steps must lie in (0.5, 2)";
  }
  const std::pair<const char*, double> weights[] = {
      {"histogram_weight", histogram_weight},     {"pixel_weight", pixel_weight},
      {"child_weight", child_weight},             {"depth_weight", depth_weight},
      {"foreshortening_weight", foreshortening_weight},
      {"motion_weight", motion_weight},           {"contrast_weight", contrast_weight},
      {"hip_segment_weight", hip_segment_weight}, {"hip_child_weight", hip_child_weight},
      {"temporal_weight", temporal_weight},
      {"temporal_static_threshold", temporal_static_threshold}};
  for (const auto& [name, w] : weights)
    if (!nonneg(w))
      return std::string(name) + " must be non-negative and finite, got " + std::to_string(w);
  if (matcher == MatcherKind::kCombined && histogram_weight + pixel_weight + temporal_weight == 0)
    return "combined matcher: histogram_weight, pixel_weight and temporal_weight are all 0";
  if (!(std::isfinite(root_body_radius_px) && root_body_radius_px >= 0 && root_body_radius_px <= 40))
    return "root_body_radius_px must be in [0, 40]";
  if (!nonneg(root_body_motion_weight) || !nonneg(root_template_weight))
    return "root_body_motion_weight and root_template_weight must be non-negative";
  if (!(foreshortening_free >= 0 && foreshortening_free < 1))
    return "foreshortening_free must be in [0, 1), got " + std::to_string(foreshortening_free);
  if (girdle_twists < 0 || girdle_twists > 45) return "girdle_twists must be in [0, 45]";
  if (!(girdle_twist_step_deg > 0 && girdle_twist_step_deg <= 30))
    return "girdle_twist_step_deg must be in (0, 30]";
  if (!(angle_velocity_prediction >= 0 && angle_velocity_prediction <= 1.5))
    return "angle_velocity_prediction must be in [0, 1.5]";
  if (!(angle_velocity_limit_deg >= 0 && angle_velocity_limit_deg <= 90))
    return "angle_velocity_limit_deg must be in [0, 90]";
  if (!(std::isfinite(background_weight) && background_weight >= 0))
    return "background_weight must be >= 0";
  if (!(background_threshold > 0 && background_threshold < 256))
    return "background_threshold must be in (0, 256)";
  if (!(background_margin >= 0 && background_margin <= 4)) return "background_margin must be in [0, 4]";
  if (!(background_rate >= 0 && background_rate <= 1)) return "background_rate must be in [0, 1]";
  if (!(poor_distance > 0)) return "poor_distance must be positive";
  if (!(poor_median_factor > 1)) return "poor_median_factor must exceed 1";
  if (poor_median_window < 1) return "poor_median_window must be >= 1";
  return {};
}

TrackerOptions TrackerOptions::Paper() {
  TrackerOptions o;
  o.matcher = MatcherKind::kPaper;
  o.coarse_step = 1;
  o.pixel_budget = 0;
  o.refine_candidates = 0;
  o.root_template_width = 1.6;
  o.root_template_raise = 0.0;
  o.root_template_update = 0.0;
  o.root_velocity_prediction = false;
  o.root_scale_tracking = RootScaleTracking::kConstant;  // the first frame's s (§5)
  o.angle_velocity_prediction = 0.0;
  o.search_centre = SearchCentre::kRelative;
  o.scale_search_to_body = false;
  // Each hip searched on its own, the root by its template alone (both
  // are the combined matcher's; set here so that they are reported so).
  o.rigid_pelvis = false;
  o.root_body_radius_px = 0.0;
  o.foreshortening_weight = 0.0;
  return o;
}

AppearanceModelOptions TrackerOptions::ResolvedModelOptions() const {
  AppearanceModelOptions m;
  m.binning = binning;
  m.width_scale = width_scale;
  m.estimate_missing_widths = estimate_missing_widths;
  if (matcher == MatcherKind::kCombined) {
    m.hand_extension = hand_extension;
    m.foot_extension = foot_extension;
    m.head_extension = head_extension;
  }
  return m;
}

std::array<Eigen::Vector2d, kNumJoints> TrackedFrame::ImagePoints() const {
  std::array<Eigen::Vector2d, kNumJoints> p;
  for (int j = 0; j < kNumJoints; ++j) p[j] = lifted.joints[j].image;
  return p;
}

std::vector<bool> TrackedFrame::PoorFlags() const {
  std::vector<bool> p(kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) p[j] = tracks[j].poor;
  return p;
}

std::string TrackSummary::BriefReport() const {
  std::ostringstream out;
  out << frames << " frames tracked, " << poor_joints << " joint estimates flagged poor, mean "
      << "match distance " << mean_match_distance << ", " << candidates
      << " candidates evaluated; root scale of the first frame = " << root_scale_first;
  return out.str();
}

KeypointFrame TrackedFrame::Keypoints() const {
  KeypointFrame k;
  k.index = lifted.index;
  for (int j = 0; j < kNumJoints; ++j)
    if (lifted.joints[j].valid) k.joints[j] = Keypoint{lifted.joints[j].image, 1.0};
  return k;
}

LiftResult TrackResult::ToLiftResult() const {
  LiftResult r;
  for (const TrackedFrame& f : frames) {
    r.frames.push_back(f.lifted);
    r.summary.clamped_joints += f.lifted.NumClamped();
  }
  r.summary.frames = static_cast<int>(frames.size());
  if (!frames.empty()) r.summary.root_scale_first = frames.front().lifted.root_scale;
  return r;
}

nlohmann::json TrackingMetadataJson(const std::vector<TrackedFrame>& frames) {
  nlohmann::json j;
  nlohmann::json names = nlohmann::json::array();
  for (int k = 0; k < kNumJoints; ++k) names.push_back(std::string(JointName(k)));
  j["joints"] = names;
  nlohmann::json idx = nlohmann::json::array(), dist = nlohmann::json::array(),
                 rad = nlohmann::json::array(), poor = nlohmann::json::array(),
                 cost = nlohmann::json::array();
  for (const TrackedFrame& f : frames) {
    idx.push_back(f.lifted.index);
    nlohmann::json d = nlohmann::json::array(), r = nlohmann::json::array(),
                   p = nlohmann::json::array(), c = nlohmann::json::array();
    for (int k = 0; k < kNumJoints; ++k) {
      d.push_back(f.tracks[k].match_distance);
      r.push_back(f.tracks[k].search_radius);
      p.push_back(f.tracks[k].poor);
      c.push_back(f.tracks[k].cost);
    }
    dist.push_back(d);
    rad.push_back(r);
    poor.push_back(p);
    cost.push_back(c);
  }
  j["frame_index"] = idx;
  j["match_distance"] = dist;
  j["search_radius"] = rad;
  j["poor"] = poor;
  j["cost"] = cost;
  return j;
}

// ---------------------------------------------------------------------------
// Fast matching.

namespace internal {
struct MatchFrame {
  const uint8_t* data = nullptr;
  const uint8_t* background = nullptr;  // background map (pixels), or null
  size_t step = 0;
  int width = 0, height = 0;
  const uint8_t* lut = nullptr;
  int outside_bin = 0;
  int num_bins = 0;
  float k = 0, cx = 0, cy = 0;
  bool orthographic = false;
  float root_scale = 0;
  bool bilinear = false;
};
}  // namespace internal

namespace {

// sqrt(i) for integer counts.
const std::vector<float>& SqrtTable() {
  static const std::vector<float> t = [] {
    std::vector<float> v(1 << 16);
    for (size_t i = 0; i < v.size(); ++i) v[i] = std::sqrt(static_cast<float>(i));
    return v;
  }();
  return t;
}

struct SegmentScore {
  float distance = 1.0f;    // Eq. 16
  float pixel = 1.0f;       // (1 - ZNCC) / 2 of grey levels
  float background = 0.0f;  // fraction of samples on background(-like) pixels
  float temporal = 1.0f;    // (1 - ZNCC) / 2 against the last frame's grey levels
};

}  // namespace

struct Tracker::Candidate {
  bool valid = false;
  Eigen::Vector2d image = Eigen::Vector2d::Zero();  // projection of `camera`
  Eigen::Vector3d camera = Eigen::Vector3d::Zero();
  double scale = 0.0;
  double dz = 0.0;
  int sign = 0;
  bool clamped = false;
  EulerZYX angles;
  Eigen::Matrix3d world = Eigen::Matrix3d::Identity();
  double cost = std::numeric_limits<double>::infinity();
  double distance = 1.0;
  double other_root_cost = std::numeric_limits<double>::infinity();
};

namespace {

// Image offsets (bytes into the frame) of the nearest pixels of the morphed
// samples, -1 outside the image. A loop without branches on data, so that
// the compiler vectorises it; compiled twice, for AVX2 (8 floats a step)
// and for the baseline (SSE2, 4), the CPU choosing at load time. The same
// IEEE operations in both (AVX2 without FMA), so the same offsets.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
__attribute__((target_clones("avx2", "default")))
#endif
void ProjectNearest(const float* xs, const float* ys, int n, const Eigen::Matrix3d& R,
                    const Eigen::Vector3d& P, int step, int W, int H, float k, float cx,
                    float cy, bool ortho, float root_scale, int32_t* out) {
  const float r00 = static_cast<float>(R(0, 0)), r01 = static_cast<float>(R(0, 1));
  const float r10 = static_cast<float>(R(1, 0)), r11 = static_cast<float>(R(1, 1));
  const float r20 = static_cast<float>(R(2, 0)), r21 = static_cast<float>(R(2, 1));
  const float px = static_cast<float>(P.x()), py = static_cast<float>(P.y()),
              pz = static_cast<float>(P.z());
  if (ortho) {
    const float inv = 1.0f / root_scale;
    for (int i = 0; i < n; ++i) {
      const float fx = (px + r00 * xs[i] + r01 * ys[i]) * inv + cx + 0.5f;
      const float fy = (py + r10 * xs[i] + r11 * ys[i]) * inv + cy + 0.5f;
      const int ix = static_cast<int>(fx + 1.0f) - 1, iy = static_cast<int>(fy + 1.0f) - 1;
      const bool in = (ix >= 0) & (ix < W) & (iy >= 0) & (iy < H);
      out[i] = in ? iy * step + 3 * ix : -1;
    }
  } else {
    for (int i = 0; i < n; ++i) {
      const float inv = 1.0f / (k * (pz + r20 * xs[i] + r21 * ys[i]));
      const float fx = (px + r00 * xs[i] + r01 * ys[i]) * inv + cx + 0.5f;
      const float fy = (py + r10 * xs[i] + r11 * ys[i]) * inv + cy + 0.5f;
      // floor for fx > -1 (anything below is outside anyway).
      const int ix = static_cast<int>(fx + 1.0f) - 1, iy = static_cast<int>(fy + 1.0f) - 1;
      const bool in = (ix >= 0) & (ix < W) & (iy >= 0) & (iy < H);
      out[i] = in ? iy * step + 3 * ix : -1;
    }
  }
}

// The grey level of a BGR pixel, as the model's (mean of the channels).
inline float PixelGrey(const uint8_t* p) {
  return static_cast<float>(p[0] + p[1] + p[2]) * (1.0f / 3.0f);
}

// A segment's samples scored in the frame: the histogram distance, and
// with want_pixel the pixel-wise terms against the model's grey levels and
// (last_greys not null) against those of the last tracked frame.
template <bool kBilinear>
SegmentScore ScoreSamples(const std::vector<float>& xs, const std::vector<float>& ys,
                          const std::vector<float>& greys, const float* last_greys,
                          const std::array<float, 256>& sqrt_h1, int n, const Eigen::Matrix3d& R, const Eigen::Vector3d& P,
                          const uint8_t* data, size_t step, int W, int H, const uint8_t* lut,
                          int outside_bin, int num_bins, float k, float cx, float cy, bool ortho,
                          float root_scale, bool want_pixel, const uint8_t* bgmap) {
  uint16_t counts[256];
  std::fill_n(counts, num_bins, uint16_t{0});
  float sf = 0, sff = 0, sfm = 0, sm = 0, smm = 0;
  float sfq = 0, sq_ = 0, sqq = 0;  // against the last frame's greys
  float s_background = 0.0f;
  int inside = 0;
  if constexpr (!kBilinear) {
    thread_local std::vector<int32_t> offsets;
    if (offsets.size() < static_cast<size_t>(n)) offsets.resize(n);
    ProjectNearest(xs.data(), ys.data(), n, R, P, static_cast<int>(step), W, H, k, cx, cy, ortho,
                   root_scale, offsets.data());
    if (bgmap) {
      // offsets are 3 (x + y W) for a continuous frame.
      unsigned bsum = 0;
      int out = 0;
      for (int i = 0; i < n; ++i) {
        const int32_t o = offsets[i];
        if (o < 0) ++out;
        else bsum += bgmap[o / 3];
      }
      s_background = (bsum / 255.0f + out) / static_cast<float>(n);
    }
    if (want_pixel) {
      for (int i = 0; i < n; ++i) {
        const int32_t o = offsets[i];
        if (o < 0) {
          ++counts[outside_bin];
          continue;
        }
        const uint8_t* p = data + o;
        ++counts[lut[((p[0] >> 3) << 10) | ((p[1] >> 3) << 5) | (p[2] >> 3)]];
        const float g = PixelGrey(p);
        const float m = greys[i];
        sf += g;
        sff += g * g;
        sfm += g * m;
        sm += m;
        smm += m * m;
        if (last_greys) {
          const float q = last_greys[i];
          sfq += g * q;
          sq_ += q;
          sqq += q * q;
        }
        ++inside;
      }
    } else {
      for (int i = 0; i < n; ++i) {
        const int32_t o = offsets[i];
        if (o < 0) {
          ++counts[outside_bin];
          continue;
        }
        const uint8_t* p = data + o;
        ++counts[lut[((p[0] >> 3) << 10) | ((p[1] >> 3) << 5) | (p[2] >> 3)]];
      }
    }
  } else {
    const float r00 = static_cast<float>(R(0, 0)), r01 = static_cast<float>(R(0, 1));
    const float r10 = static_cast<float>(R(1, 0)), r11 = static_cast<float>(R(1, 1));
    const float r20 = static_cast<float>(R(2, 0)), r21 = static_cast<float>(R(2, 1));
    const float px = static_cast<float>(P.x()), py = static_cast<float>(P.y()),
                pz = static_cast<float>(P.z());
    for (int i = 0; i < n; ++i) {
      const float lx = xs[i], ly = ys[i];
      const float inv = ortho ? 1.0f / root_scale : 1.0f / (k * (pz + r20 * lx + r21 * ly));
      const float fx = (px + r00 * lx + r01 * ly) * inv + cx, fy = (py + r10 * lx + r11 * ly) * inv + cy;
      const float flx = std::floor(fx), fly = std::floor(fy);
      const int ix = static_cast<int>(flx), iy = static_cast<int>(fly);
      if (!(ix >= 0 && iy >= 0 && ix + 1 < W && iy + 1 < H)) {
        ++counts[outside_bin];
        continue;
      }
      const float ax = fx - flx, ay = fy - fly;
      const uint8_t* p0 = data + iy * step + 3 * ix;
      const uint8_t* p1 = p0 + step;
      float c[3];
      for (int ch = 0; ch < 3; ++ch)
        c[ch] = (1 - ay) * ((1 - ax) * p0[ch] + ax * p0[ch + 3]) +
                ay * ((1 - ax) * p1[ch] + ax * p1[ch + 3]);
      const int b = static_cast<int>(c[0] + 0.5f), gg = static_cast<int>(c[1] + 0.5f),
                r = static_cast<int>(c[2] + 0.5f);
      ++counts[lut[((b >> 3) << 10) | ((gg >> 3) << 5) | (r >> 3)]];
      if (want_pixel) {
        const float g = (c[0] + c[1] + c[2]) * (1.0f / 3.0f);
        const float m = greys[i];
        sf += g;
        sff += g * g;
        sfm += g * m;
        sm += m;
        smm += m * m;
        if (last_greys) {
          const float q = last_greys[i];
          sfq += g * q;
          sq_ += q;
          sqq += q * q;
        }
        ++inside;
      }
    }
  }
  SegmentScore s;
  s.background = s_background;
  const std::vector<float>& sq = SqrtTable();
  float bc = 0;
  for (int b = 0; b < num_bins; ++b)
    if (counts[b]) bc += sqrt_h1[b] * sq[counts[b]];
  bc /= std::sqrt(static_cast<float>(n));
  s.distance = std::sqrt(std::max(0.0f, 1.0f - bc));
  if (want_pixel) {
    if (inside < 3) {
      s.pixel = 1.0f;
    } else {
      const float ni = static_cast<float>(inside);
      const float vf = sff - sf * sf / ni, vm = smm - sm * sm / ni, cfm = sfm - sf * sm / ni;
      // Flat regions (no texture) carry no pixel-wise evidence: the
      // regulariser (a grey-level variance floor of 2^2) keeps ZNCC near 0
      // there and the score stable.
      const float reg = 4.0f * ni;
      const float zncc = cfm / std::sqrt((vf + reg) * (vm + reg));
      // Samples outside the image count as uncorrelated.
      const float z = zncc * ni / static_cast<float>(n);
      s.pixel = 0.5f * (1.0f - z);
      if (last_greys) {
        const float vq = sqq - sq_ * sq_ / ni, cfq = sfq - sf * sq_ / ni;
        const float zq = cfq / std::sqrt((vf + reg) * (vq + reg)) * ni / static_cast<float>(n);
        s.temporal = 0.5f * (1.0f - zq);
      }
    }
  }
  return s;
}

// Bhattacharyya coefficient between H1 and the histogram of the frame at
// the surround points (nearest pixel; points outside the image are skipped).
float SurroundSimilarity(const std::vector<float>& xs, const std::vector<float>& ys,
                         const std::array<float, 256>& sqrt_h1, const Eigen::Matrix3d& R,
                         const Eigen::Vector3d& P, const uint8_t* data, size_t step, int W, int H,
                         const uint8_t* lut, int num_bins, float k, float cx, float cy, bool ortho,
                         float root_scale) {
  const int n = static_cast<int>(xs.size());
  if (n == 0) return 0.0f;
  uint16_t counts[256];
  std::fill_n(counts, num_bins, uint16_t{0});
  int32_t offsets[256];
  int inside = 0;
  for (int start = 0; start < n; start += 256) {
    const int m = std::min(256, n - start);
    ProjectNearest(xs.data() + start, ys.data() + start, m, R, P, static_cast<int>(step), W, H, k,
                   cx, cy, ortho, root_scale, offsets);
    for (int i = 0; i < m; ++i) {
      if (offsets[i] < 0) continue;
      const uint8_t* p = data + offsets[i];
      ++counts[lut[((p[0] >> 3) << 10) | ((p[1] >> 3) << 5) | (p[2] >> 3)]];
      ++inside;
    }
  }
  if (inside == 0) return 0.0f;
  const std::vector<float>& sq = SqrtTable();
  float bc = 0;
  for (int b = 0; b < num_bins; ++b)
    if (counts[b]) bc += sqrt_h1[b] * sq[counts[b]];
  return bc / std::sqrt(static_cast<float>(inside));
}

// One segment's samples (Tracker::Samples) placed by R from P on the frame `v`;
// the temporal term only when `want_temporal`.
template <class SegmentSamples>
SegmentScore ScoreSegment(const SegmentSamples& S, const internal::MatchFrame& v,
                          const Eigen::Matrix3d& R, const Eigen::Vector3d& P, bool want_pixel,
                          bool want_temporal) {
  const float* last = want_temporal ? S.last_grey.data() : nullptr;
  if (v.bilinear)
    return ScoreSamples<true>(S.x, S.y, S.grey, last, S.sqrt_h1, S.n, R, P, v.data, v.step,
                              v.width, v.height, v.lut, v.outside_bin, v.num_bins, v.k, v.cx, v.cy,
                              v.orthographic, v.root_scale, want_pixel, nullptr);
  return ScoreSamples<false>(S.x, S.y, S.grey, last, S.sqrt_h1, S.n, R, P, v.data, v.step,
                             v.width, v.height, v.lut, v.outside_bin, v.num_bins, v.k, v.cx, v.cy,
                             v.orthographic, v.root_scale, want_pixel, v.background);
}

// The contrast term's rise of the surround's similarity above the first
// frame's (surround points of the coarse samples, histogram of the fine).
template <class SegmentSamples>
float SurroundExcess(const SegmentSamples& coarse, const SegmentSamples& fine,
                     const internal::MatchFrame& v, const Eigen::Matrix3d& R,
                     const Eigen::Vector3d& P) {
  const float bc = SurroundSimilarity(coarse.sx, coarse.sy, fine.sqrt_h1, R, P, v.data, v.step,
                                      v.width, v.height, v.lut, v.num_bins, v.k, v.cx, v.cy,
                                      v.orthographic, v.root_scale);
  return std::max(0.0f, bc - coarse.surround0);
}

// The combined matcher's own terms of one placed segment; `surround()` (the
// contrast term) is computed only when it weighs.
template <class Surround>
double SegmentTerms(const TrackerOptions& o, const SegmentScore& sc, bool want_temporal,
                    Surround&& surround) {
  double c = o.histogram_weight * sc.distance + o.pixel_weight * sc.pixel +
             o.background_weight * sc.background;
  if (want_temporal) c += o.temporal_weight * sc.temporal;
  if (o.contrast_weight > 0) c += o.contrast_weight * surround();
  return c;
}

}  // namespace

// ---------------------------------------------------------------------------
// The tracker.

Tracker::Tracker(const cv::Mat& first_frame, const InitFile& init, const Camera& camera,
                 const TrackerOptions& options, const InitialBodyOptions& body_options)
    : options_(options), camera_(camera) {
  if (const std::string e = options_.Check(); !e.empty()) ThrowInputError("tracker options: ", e);
  if (const std::string e = camera_.Validate(); !e.empty()) ThrowInputError("camera: ", e);
  body_ = BodyFromInit(init, camera_, body_options);
  model_ = AppearanceModel::Build(first_frame, body_, init.widths, camera_,
                                  options_.ResolvedModelOptions());
  root_scale_ = body_.root_scale;
  if (options_.scale_search_to_body) {
    const auto& J = body_.frame.joints;
    const double ankle = std::max(J[kRightAnkle].image.y(), J[kLeftAnkle].image.y());
    const double height = std::abs(ankle - J[kHead].image.y());
    search_factor_ = std::max(1.0, height / 400.0);
  }

  auto make_samples = [&](int budget) {
    std::vector<Samples> out(kNumSegments);
    for (int seg = 0; seg < kNumSegments; ++seg) {
      const SegmentModel& sm = model_.segment(seg);
      const std::vector<int> idx = SpreadSamples(sm, budget);
      Samples& s = out[seg];
      for (int i : idx) {
        s.x.push_back(sm.pixels[i].x);
        s.y.push_back(sm.pixels[i].y);
        s.grey.push_back(sm.pixels[i].grey);
      }
      s.last_grey = s.grey;
      s.n = static_cast<int>(s.x.size());
      for (const Eigen::Vector2f& q : sm.surround) {
        s.sx.push_back(q.x());
        s.sy.push_back(q.y());
      }
      MONOCAP_CHECK(s.n > 0 && s.n < (1 << 16), "model pixels of one segment: ", s.n);
      // H1 of exactly these pixels, so the first frame matches itself.
      const ColorHistogram h1 = ModelHistogram(sm, idx, model_.quantizer().NumBins());
      for (size_t b = 0; b < h1.p.size(); ++b) s.sqrt_h1[b] = static_cast<float>(std::sqrt(h1.p[b]));
    }
    return out;
  };
  coarse_samples_ = make_samples(options_.pixel_budget);
  fine_samples_ = make_samples(options_.refine_pixel_budget);

  // The root template: the rectangle centred on the pelvis.
  const auto& J = body_.frame.joints;
  const double hip_span = (J[kRightHip].image - J[kLeftHip].image).norm();
  const double torso = (J[kChest].image - J[kPelvis].image).norm();
  const int tw = std::max(9, static_cast<int>(std::lround(options_.root_template_width * hip_span)));
  const int th = std::max(9, static_cast<int>(std::lround(options_.root_template_height * torso)));
  const Eigen::Vector2d pelvis = J[kPelvis].image;
  const Eigen::Vector2d centre =
      pelvis + options_.root_template_raise * (J[kChest].image - J[kPelvis].image);
  int x0 = static_cast<int>(std::lround(centre.x() - 0.5 * tw));
  int y0 = static_cast<int>(std::lround(centre.y() - 0.5 * th));
  cv::Rect r(x0, y0, tw, th);
  r &= cv::Rect(0, 0, first_frame.cols, first_frame.rows);
  if (r.width < 5 || r.height < 5)
    ThrowInputError("init file: the pelvis (", pelvis.x(), ", ", pelvis.y(),
                    ") is too close to the image border for its template");
  root_template_ = first_frame(r).clone();
  root_last_ = root_template_.clone();
  root_template_offset_ = pelvis - Eigen::Vector2d(r.x, r.y);

  // The initial frame's result.
  initial_.lifted = body_.frame;
  initial_.rectangles.resize(kNumSegments);
  const SegmentRotations world = WorldRotations(body_.frame.angles);
  for (int seg = 0; seg < kNumSegments; ++seg) {
    SegmentPlacement pl;
    pl.world_rotation = world[seg];
    pl.parent = body_.frame.joints[ParentJointOfSegment(seg)].camera;
    pl.orthographic = options_.model == ProjectionModel::kScaledOrthographic;
    pl.root_scale = root_scale_;
    initial_.rectangles[seg] = MorphedQuad(model_.segment(seg), pl, camera_);
    const std::vector<Eigen::Vector2d> px = MorphSegment(model_.segment(seg), pl, camera_);
    const double d = BhattacharyyaDistance(
        model_.segment(seg).reference,
        MorphedHistogram(first_frame, px, model_.quantizer(), options_.bilinear));
    initial_.tracks[ChildJoint(seg)].match_distance = d;
    // The surround's similarity on the first frame (the contrast term's zero).
    {
      const cv::Mat f0 = first_frame.isContinuous() ? first_frame : first_frame.clone();
      Samples& S = coarse_samples_[seg];
      S.surround0 = SurroundSimilarity(
          S.sx, S.sy, fine_samples_[seg].sqrt_h1, pl.world_rotation, pl.parent, f0.ptr<uint8_t>(0),
          f0.step[0], f0.cols, f0.rows, model_.quantizer().Table(), model_.quantizer().NumBins(),
          static_cast<float>(camera_.k), static_cast<float>(camera_.cx),
          static_cast<float>(camera_.cy), pl.orthographic, static_cast<float>(root_scale_));
    }
    initial_.tracks[ChildJoint(seg)].cost = d;
  }
  summary_.root_scale_first = root_scale_;
  {
    // The pelvis girdle's shape on the marked frame: the angle between the
    // pelvis-to-hip vectors (pi when the hips and the pelvis are collinear;
    // motion capture skeletons have their hips below the root).
    const auto& J = initial_.lifted.joints;
    const Eigen::Vector3d a0 = J[kRightHip].camera - J[kPelvis].camera;
    const Eigen::Vector3d b0 = J[kLeftHip].camera - J[kPelvis].camera;
    girdle_cos_ = a0.norm() > 0 && b0.norm() > 0
                      ? std::clamp(a0.dot(b0) / (a0.norm() * b0.norm()), -1.0, 1.0)
                      : -1.0;
  }
  if (options_.matcher == MatcherKind::kCombined && options_.online_background &&
      options_.background_weight > 0)
    UpdateBackground(first_frame, initial_.rectangles);
  history_.push_back(initial_);
}

namespace {

// The region `r` of `frame`, its part outside the image filled by
// replicating the nearest edge pixel (r must overlap the image).
cv::Mat PaddedWindow(const cv::Mat& frame, const cv::Rect& r) {
  const cv::Rect in = r & cv::Rect(0, 0, frame.cols, frame.rows);
  MONOCAP_CHECK(in.area() > 0, "window outside the image");
  if (in == r) return frame(r);
  cv::Mat out;
  cv::copyMakeBorder(frame(in), out, in.y - r.y, r.y + r.height - in.y - in.height, in.x - r.x,
                     r.x + r.width - in.x - in.width, cv::BORDER_REPLICATE);
  return out;
}

// cv::TM_CCOEFF_NORMED of 8-bit template `t` placed with its top-left
// corner at `tl` in `frame` (wholly inside; channels pooled, each with its
// own mean), at that one placement.
double NormedCorrelationAt(const cv::Mat& frame, cv::Point tl, const cv::Mat& t) {
  MONOCAP_CHECK(frame.type() == t.type() && frame.depth() == CV_8U && t.channels() <= 4,
                "template type");
  const int c = t.channels();
  // Per channel: sums of a, b, a^2, b^2, ab (exact in 64-bit integers).
  int64_t sa[4] = {}, sb[4] = {}, saa[4] = {}, sbb[4] = {}, sab[4] = {};
  for (int y = 0; y < t.rows; ++y) {
    const uint8_t* a = t.ptr<uint8_t>(y);
    const uint8_t* b = frame.ptr<uint8_t>(tl.y + y) + tl.x * c;
    for (int x = 0; x < t.cols; ++x, a += c, b += c)
      for (int k = 0; k < c; ++k) {
        const int64_t p = a[k], q = b[k];
        sa[k] += p, sb[k] += q, saa[k] += p * p, sbb[k] += q * q, sab[k] += p * q;
      }
  }
  // n * (centred sums), exact in 64-bit integers: a flat patch has 0
  // variance, not a rounding residue.
  const int64_t n = static_cast<int64_t>(t.rows) * t.cols;
  int64_t tt = 0, ii = 0, ti = 0;
  for (int k = 0; k < c; ++k) {
    tt += n * saa[k] - sa[k] * sa[k];
    ii += n * sbb[k] - sb[k] * sb[k];
    ti += n * sab[k] - sa[k] * sb[k];
  }
  if (tt <= 0 || ii <= 0) return 0.0;  // no texture: no evidence
  return std::clamp(static_cast<double>(ti) /
                        std::sqrt(static_cast<double>(tt) * static_cast<double>(ii)),
                    -1.0, 1.0);
}

// The offset in [-1/2, 1/2] of the vertex of the parabola through (-1, lo),
// (0, mid), (1, hi) when it opens upward (a minimum); 0 otherwise.
double ParabolaMinimumOffset(double lo, double mid, double hi) {
  const double den = lo - 2 * mid + hi;
  return den > 1e-12 && std::isfinite(den) ? std::clamp(0.5 * (lo - hi) / den, -0.5, 0.5) : 0.0;
}

// The size of the best score (sizes ascending) refined by a parabola through
// it and its neighbours' scores; the best size itself at an end.
double RefinedSize(const std::vector<double>& sizes, const std::vector<double>& scores,
                   int best) {
  double size = sizes[best];
  if (best > 0 && best + 1 < static_cast<int>(sizes.size())) {
    const double t = ParabolaMinimumOffset(-scores[best - 1], -scores[best], -scores[best + 1]);
    size += t * (t < 0 ? sizes[best] - sizes[best - 1] : sizes[best + 1] - sizes[best]);
  }
  return size;
}

}  // namespace

void Tracker::TrackRoot(const cv::Mat& frame, TrackedFrame* out) {
  template_scale_step_ = 0;
  const TrackedFrame& last = history_.back();
  const Eigen::Vector2d p_last = last.lifted.joints[kPelvis].image;
  Eigen::Vector2d pred = p_last;
  const double floor_px = search_factor_ * options_.root_search_floor_px;
  const double ceiling_px = search_factor_ * options_.root_search_ceiling_px;
  double h = floor_px;
  if (history_.size() >= 2) {
    const Eigen::Vector2d d = p_last - history_[history_.size() - 2].lifted.joints[kPelvis].image;
    if (options_.root_velocity_prediction) pred += d;
    h = options_.search_gain * std::max(std::abs(d.x()), std::abs(d.y()));
  }
  h = std::clamp(h, floor_px, ceiling_px);
  const int R = static_cast<int>(std::ceil(h));
  const double u = options_.root_template_update;

  // Template size relative to the first frame's (1 / relative scale factor).
  const double current = body_.root_scale / root_scale_;
  std::vector<double> sizes = {current};
  if (options_.root_scale_tracking == RootScaleTracking::kTemplate) {
    sizes.clear();
    for (double q : options_.root_scale_steps) sizes.push_back(current * q);
    std::sort(sizes.begin(), sizes.end());
  }
  struct Match {
    bool ok = false;
    double score = -2;
    Eigen::Vector2d px = Eigen::Vector2d::Zero();
    cv::Mat res;                 // the response over the window
    cv::Point loc;               // its peak
    Eigen::Vector2d origin;      // the root's pixel for res(0, 0)
  };
  std::vector<Match> matches(sizes.size());
  auto resized = [](const cv::Mat& t, double size) {
    if (std::abs(size - 1.0) < 1e-9) return t;
    cv::Mat out;
    const int tw = std::max(5, static_cast<int>(std::lround(t.cols * size)));
    const int th = std::max(5, static_cast<int>(std::lround(t.rows * size)));
    cv::resize(t, out, cv::Size(tw, th), 0, 0, size < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    return out;
  };
  for (size_t k = 0; k < sizes.size(); ++k) {
    const double size = sizes[k];
    const cv::Mat t0 = resized(root_template_, size);
    const Eigen::Vector2d offset(root_template_offset_.x() * t0.cols / root_template_.cols,
                                 root_template_offset_.y() * t0.rows / root_template_.rows);
    const Eigen::Vector2d tl = pred - offset;
    // The template is placed only where at least half of it lies inside the
    // image along each axis (its top-left corner in [x_lo, x_hi] x [y_lo,
    // y_hi]); the predicted place is clamped into that range, so the root
    // keeps searching at the border, and the window is padded there by
    // replicating the edge pixels.
    const int x_lo = -t0.cols / 2, x_hi = frame.cols - (t0.cols + 1) / 2;
    const int y_lo = -t0.rows / 2, y_hi = frame.rows - (t0.rows + 1) / 2;
    if (x_lo > x_hi || y_lo > y_hi) continue;  // a template over twice the frame
    const int tx = std::clamp(static_cast<int>(std::lround(tl.x())), x_lo, x_hi);
    const int ty = std::clamp(static_cast<int>(std::lround(tl.y())), y_lo, y_hi);
    const cv::Rect roi(tx - R, ty - R, t0.cols + 2 * R, t0.rows + 2 * R);
    const cv::Mat window = PaddedWindow(frame, roi);
    cv::Mat res;
    cv::matchTemplate(window, t0, res, cv::TM_CCOEFF_NORMED);
    if (u > 0) {
      cv::Mat res_last;
      cv::matchTemplate(window, resized(root_last_, size), res_last, cv::TM_CCOEFF_NORMED);
      cv::addWeighted(res, 1.0 - u, res_last, u, 0.0, res);
    }
    // Placements less than half inside score below any match.
    for (int y = 0; y < res.rows; ++y)
      for (int x = 0; x < res.cols; ++x)
        if (roi.x + x < x_lo || roi.x + x > x_hi || roi.y + y < y_lo || roi.y + y > y_hi)
          res.at<float>(y, x) = -2.0f;
    double mx;
    cv::Point loc;
    cv::minMaxLoc(res, nullptr, &mx, nullptr, &loc);
    // Sub-pixel peak: a parabola through the neighbours.
    auto peak = [](double a, double b, double c) {
      const double den = a - 2 * b + c;
      return std::abs(den) > 1e-12 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
    };
    double sx = 0, sy = 0;
    if (loc.x > 0 && loc.x + 1 < res.cols)
      sx = peak(res.at<float>(loc.y, loc.x - 1), res.at<float>(loc.y, loc.x),
                res.at<float>(loc.y, loc.x + 1));
    if (loc.y > 0 && loc.y + 1 < res.rows)
      sy = peak(res.at<float>(loc.y - 1, loc.x), res.at<float>(loc.y, loc.x),
                res.at<float>(loc.y + 1, loc.x));
    matches[k] = {true, mx, Eigen::Vector2d(roi.x + loc.x + sx, roi.y + loc.y + sy) + offset, res,
                  loc, Eigen::Vector2d(roi.x, roi.y) + offset};
  }
  int best = -1;
  for (size_t k = 0; k < matches.size(); ++k)
    if (matches[k].ok && (best < 0 || matches[k].score > matches[best].score)) best = static_cast<int>(k);
  // No match (only for a template larger than twice the frame): the last
  // position, not the prediction, which would carry the body away.
  Eigen::Vector2d px = p_last;
  double score = -1;
  if (best >= 0) {
    px = matches[best].px;
    score = matches[best].score;
    // Refine the size by a parabola through the neighbouring scores.
    std::vector<double> scores(matches.size());
    for (size_t k = 0; k < matches.size(); ++k) scores[k] = matches[k].score;
    const bool neighbours = best > 0 && best + 1 < static_cast<int>(sizes.size()) &&
                            matches[best - 1].ok && matches[best + 1].ok;
    const double size = neighbours ? RefinedSize(sizes, scores, best) : sizes[best];
    root_scale_ = body_.root_scale / size;
  }
  root_matched_ = best >= 0;
  if (options_.root_scale_tracking == RootScaleTracking::kTemplateAndBody && best >= 0) {
    // The template's change of size, one cue of two (FitRootScaleToBody):
    // its response at root_scale_steps of the size, each placed on the
    // match (a size changes about the root's pixel), a parabola through the
    // best and its neighbours.
    std::vector<double> steps = options_.root_scale_steps;
    std::sort(steps.begin(), steps.end());
    std::vector<double> cue_sizes, scores;
    for (double q : steps) {
      const double size = current * q;
      cue_sizes.push_back(size);
      const cv::Mat t0 = resized(root_template_, size);
      const double ox = root_template_offset_.x() * t0.cols / root_template_.cols;
      const double oy = root_template_offset_.y() * t0.rows / root_template_.rows;
      const cv::Point tl(static_cast<int>(std::lround(px.x() - ox)),
                         static_cast<int>(std::lround(px.y() - oy)));
      const cv::Rect placed(tl, t0.size());
      if ((placed & cv::Rect(0, 0, frame.cols, frame.rows)) != placed) break;  // border: no cue
      double r = NormedCorrelationAt(frame, tl, t0);
      if (u > 0) r = (1.0 - u) * r + u * NormedCorrelationAt(frame, tl, resized(root_last_, size));
      scores.push_back(r);
    }
    if (scores.size() == steps.size()) {
      const int k =
          static_cast<int>(std::max_element(scores.begin(), scores.end()) - scores.begin());
      template_scale_step_ = std::log(current / RefinedSize(cue_sizes, scores, k));
    }
  }
  if (best >= 0) {
    root_response_ = matches[best].res;
    root_peak_ = matches[best].loc;
    root_response_origin_ = matches[best].origin;
  }
  // The template's rectangle at the match wholly inside the image (the
  // body refinement is not used at the border, where the segments leave it).
  root_inside_ = false;
  if (best >= 0) {
    const double size = sizes[best];
    const Eigen::Vector2d corner = px - root_template_offset_ * size;
    root_inside_ = corner.x() >= 0 && corner.y() >= 0 &&
                   corner.x() + root_template_.cols * size <= frame.cols &&
                   corner.y() + root_template_.rows * size <= frame.rows;
  }
  JointEstimate& e = out->lifted.joints[kPelvis];
  e.valid = true;
  e.image = px;
  e.scale = root_scale_;
  e.camera = camera_.Backproject(px, root_scale_);
  e.rule = "root";
  out->lifted.root_scale = root_scale_;
  JointTrack& t = out->tracks[kPelvis];
  t.match_distance = 1.0 - score;
  t.cost = t.match_distance;
  t.search_radius = h;
  t.candidates = static_cast<int>(sizes.size()) * (2 * R + 1) * (2 * R + 1);
}

// The patch at the root found, at the first frame's size, for the next frame.
void Tracker::UpdateRootPatch(const cv::Mat& frame, const Eigen::Vector2d& px) {
  if (options_.root_template_update > 0 && root_matched_) {
    const double size = body_.root_scale / root_scale_;
    const int tw = std::max(5, static_cast<int>(std::lround(root_template_.cols * size)));
    const int th = std::max(5, static_cast<int>(std::lround(root_template_.rows * size)));
    const Eigen::Vector2d corner = px - root_template_offset_ * size;
    cv::Rect r(static_cast<int>(std::lround(corner.x())), static_cast<int>(std::lround(corner.y())),
               tw, th);
    // Only a patch wholly inside the image (a padded one would favour
    // matches at the same distance from the border).
    if ((r & cv::Rect(0, 0, frame.cols, frame.rows)) == r)
      cv::resize(frame(r), root_last_, root_template_.size(), 0, 0,
                 size > 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
}

void Tracker::FitRootScaleToBody(const internal::MatchFrame& v, TrackedFrame* out) {
  JointEstimate& e = out->lifted.joints[kPelvis];
  const double cue_template = template_scale_step_;
  template_scale_step_ = 0;
  const double dead = options_.root_body_scale_dead_zone;
  // The scale moves only where both cues pass the dead zone: the fit is
  // needed only where the template's does.
  if (!(std::abs(cue_template) > dead)) return;
  const bool want_temporal = options_.temporal_weight > 0;
  const bool want_pixel = options_.pixel_weight > 0 || want_temporal;
  auto end_of = [&](int sg, const Eigen::Vector3d& P) {
    return Eigen::Vector3d(P + last_world_[sg] * (body_.skeleton.Length(sg) * RestDirection(sg)));
  };
  // The torso chain's mean cost with the root at this frame's image position
  // and scale factor s (the scaled-orthographic samples take s as well).
  auto cost_at = [&](double s) {
    internal::MatchFrame w = v;
    w.root_scale = static_cast<float>(s);
    auto seg_cost = [&](int sg, const Eigen::Vector3d& P) {
      const Eigen::Matrix3d& R = last_world_[sg];
      const SegmentScore sc = ScoreSegment(fine_samples_[sg], w, R, P, want_pixel, want_temporal);
      const double c = SegmentTerms(options_, sc, want_temporal, [&] {
        return SurroundExcess(coarse_samples_[sg], fine_samples_[sg], w, R, P);
      });
      const bool hip = sg == kRightHipSegment || sg == kLeftHipSegment;
      return hip ? options_.hip_segment_weight * c : c;  // as the refinement's
    };
    const Eigen::Vector3d P = camera_.Backproject(e.image, s);
    const Eigen::Vector3d chest = end_of(kLowerTorso, P);
    const Eigen::Vector3d neck = end_of(kUpperTorso, chest);
    const double sum = seg_cost(kLowerTorso, P) + seg_cost(kUpperTorso, chest) +
                       seg_cost(kNeck, neck) + seg_cost(kRightClavicle, neck) +
                       seg_cost(kLeftClavicle, neck) + seg_cost(kRightHipSegment, P) +
                       seg_cost(kLeftHipSegment, P) +
                       seg_cost(kRightThigh, end_of(kRightHipSegment, P)) +
                       seg_cost(kLeftThigh, end_of(kLeftHipSegment, P));
    return sum / 9;
  };
  const double s0 = root_scale_, q = options_.root_body_scale_step;
  // The fit's change in steps of q: from the three points around s0, the
  // centre walks downhill by up to kMaxSteps steps, then a parabola through
  // the last three (|change| <= kMaxSteps + 1/2 steps).
  constexpr int kMaxSteps = 2;
  auto cost_of = [&](int k) { return cost_at(s0 * (1 + k * q)); };
  double lo = cost_of(-1), mid = cost_of(0), hi = cost_of(1);
  int centre = 0;
  if (lo < mid && lo <= hi) {
    while (centre > -kMaxSteps && lo < mid) {
      --centre;
      hi = mid;
      mid = lo;
      lo = cost_of(centre - 1);
    }
  } else if (hi < mid && hi < lo) {
    while (centre < kMaxSteps && hi < mid) {
      ++centre;
      lo = mid;
      mid = hi;
      hi = cost_of(centre + 1);
    }
  }
  const double t = centre + ParabolaMinimumOffset(lo, mid, hi);
  const double cue_body = std::log1p(t * q);
  double step = 0;
  if (cue_body > dead && cue_template > dead) step = std::min(cue_body, cue_template);
  if (cue_body < -dead && cue_template < -dead) step = std::max(cue_body, cue_template);
  if (step == 0) return;
  root_scale_ = s0 * std::exp(step);
  e.scale = root_scale_;
  e.camera = camera_.Backproject(e.image, root_scale_);
  out->lifted.root_scale = root_scale_;
}

void Tracker::RefineRootByBody(const internal::MatchFrame& v, TrackedFrame* out) {
  JointEstimate& e = out->lifted.joints[kPelvis];
  const int Rb = static_cast<int>(std::lround(search_factor_ * options_.root_body_radius_px));
  if (Rb < 1) return;
  int segs[kNumSegments];
  int ns = 0;
  for (int s = 0; s < kNumSegments; ++s)
    if (ParentJointOfSegment(s) == kPelvis) segs[ns++] = s;
  const bool want_temporal = options_.temporal_weight > 0;
  const bool want_pixel = options_.pixel_weight > 0 || want_temporal;
  auto cost_at = [&](const Eigen::Vector2d& c) {
    const Eigen::Vector3d P = camera_.Backproject(c, root_scale_);
    double sum = 0;
    for (int i = 0; i < ns; ++i) {
      const int sg = segs[i];
      const Eigen::Matrix3d& R = last_world_[sg];
      const SegmentScore sc = ScoreSegment(fine_samples_[sg], v, R, P, want_pixel, want_temporal);
      const double c1 = SegmentTerms(options_, sc, want_temporal, [&] {
        return SurroundExcess(coarse_samples_[sg], fine_samples_[sg], v, R, P);
      });
      const bool hip = sg == kRightHipSegment || sg == kLeftHipSegment;
      sum += hip ? options_.hip_segment_weight * c1 : c1;
    }
    return sum / ns;
  };
  // The grid of the template's placements around its peak, scored by the
  // body plus the template's own response.
  const Eigen::Vector2d p0 =
      root_response_origin_ + Eigen::Vector2d(root_peak_.x, root_peak_.y);
  const int side = 2 * Rb + 1;
  std::vector<double> costs(static_cast<size_t>(side * side));
  int bx = 0, by = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int dy = -Rb; dy <= Rb; ++dy)
    for (int dx = -Rb; dx <= Rb; ++dx) {
      const int rx = root_peak_.x + dx, ry = root_peak_.y + dy;
      double c = std::numeric_limits<double>::infinity();
      if (rx >= 0 && ry >= 0 && rx < root_response_.cols && ry < root_response_.rows &&
          root_response_.at<float>(ry, rx) > -1.5f) {
        const double m = std::hypot(dx, dy) / Rb;
        c = cost_at(p0 + Eigen::Vector2d(dx, dy)) + options_.root_body_motion_weight * m * m +
            options_.root_template_weight * 0.5 * (1.0 - root_response_.at<float>(ry, rx));
      }
      costs[static_cast<size_t>((dy + Rb) * side + dx + Rb)] = c;
      // Ties go to the offset nearest the template's match.
      if (c < best_cost - 1e-9 ||
          (std::abs(c - best_cost) <= 1e-9 && dx * dx + dy * dy < bx * bx + by * by)) {
        best_cost = c;
        bx = dx;
        by = dy;
      }
    }
  // Sub-pixel: a parabola through the neighbours on each axis.
  auto at = [&](int dx, int dy) { return costs[static_cast<size_t>((dy + Rb) * side + dx + Rb)]; };
  const double sx =
      std::abs(bx) < Rb ? ParabolaMinimumOffset(at(bx - 1, by), at(bx, by), at(bx + 1, by)) : 0.0;
  const double sy =
      std::abs(by) < Rb ? ParabolaMinimumOffset(at(bx, by - 1), at(bx, by), at(bx, by + 1)) : 0.0;
  const Eigen::Vector2d best = p0 + Eigen::Vector2d(bx + sx, by + sy);
  e.image = best;
  e.camera = camera_.Backproject(best, root_scale_);
}

void Tracker::TrackJoint(const internal::MatchFrame& v, int joint, TrackedFrame* out,
                         std::array<Eigen::Matrix3d, kNumSegments>* world) {
  const int seg = SegmentEndingAt(joint);
  const int pj = ParentJoint(joint);
  const int pseg = ParentSegment(seg);
  const JointEstimate& pe = out->lifted.joints[pj];
  const Eigen::Matrix3d Rp = pseg < 0 ? CameraFromBase() : (*world)[pseg];
  const double L = body_.skeleton.Length(seg);
  const Eigen::Vector3d rest = L * RestDirection(seg);
  const TrackedFrame& last = history_.back();
  const TrackedFrame* prev = history_.size() >= 2 ? &history_[history_.size() - 2] : nullptr;
  const bool ortho = options_.model == ProjectionModel::kScaledOrthographic;
  const bool combined = options_.matcher == MatcherKind::kCombined;
  const SegmentRotations& last_world = last_world_;

  // Search centre: last frame's angles, this frame's parent (§5.3); with
  // angle_velocity_prediction, the angles extrapolated by their last change.
  EulerZYX a_pred = last.lifted.angles[seg];
  if (prev && options_.angle_velocity_prediction > 0) {
    const EulerZYX& a1 = last.lifted.angles[seg];
    const EulerZYX& a0 = prev->lifted.angles[seg];
    const double limit = options_.angle_velocity_limit_deg * std::numbers::pi / 180.0;
    auto step = [&](double x1, double x0) {
      double d = std::remainder(x1 - x0, 2 * std::numbers::pi);
      return options_.angle_velocity_prediction * std::clamp(d, -limit, limit);
    };
    a_pred.alpha += step(a1.alpha, a0.alpha);
    a_pred.beta += step(a1.beta, a0.beta);
    a_pred.gamma += step(a1.gamma, a0.gamma);
  }
  auto project = [&](const Eigen::Vector3d& x) {
    return ortho ? Eigen::Vector2d(x.x() / root_scale_ + camera_.cx, x.y() / root_scale_ + camera_.cy)
                 : camera_.Project(x);
  };
  // Two predictions: the segment keeps its last angles relative to its
  // parent (it turns with the parent), or its last orientation in the
  // camera frame (it keeps its direction while the parent turns).
  const Eigen::Vector2d c_rel = project(pe.camera + Rp * RotationFromEulerZYX(a_pred) * rest);
  const Eigen::Vector2d c_world = project(pe.camera + last_world[seg] * rest);
  const Eigen::Vector2d c0 = options_.search_centre == SearchCentre::kWorld ? c_world : c_rel;
  // With kBoth, a second window around the other prediction (offset from
  // c0 in whole pixels), when the two differ by 2 px or more.
  int ox = 0, oy = 0;
  bool two_windows = false;
  if (options_.search_centre == SearchCentre::kBoth) {
    ox = static_cast<int>(std::lround(c_world.x() - c0.x()));
    oy = static_cast<int>(std::lround(c_world.y() - c0.y()));
    two_windows = std::max(std::abs(ox), std::abs(oy)) >= 2;
  }
  const double floor_px = search_factor_ * options_.search_floor_px;
  const double ceiling_px = search_factor_ * options_.search_ceiling_px;
  double h = floor_px;
  if (prev) {
    const Eigen::Vector2d d = last.lifted.joints[joint].image - prev->lifted.joints[joint].image;
    h = options_.search_gain * std::max(std::abs(d.x()), std::abs(d.y()));
  }
  if (combined && options_.recover_poor && last.tracks[joint].poor) h = ceiling_px;
  h = std::clamp(h, floor_px, ceiling_px);
  const int H = static_cast<int>(std::floor(h));

  // Depth continuity: the last dz plus half its last change.
  const double dz_last = last.lifted.joints[joint].dz;
  const double dz_pred = prev ? dz_last + 0.5 * (dz_last - prev->lifted.joints[joint].dz) : dz_last;

  // Child segments, placed with last frame's relative angles.
  auto children_of = [&](int j, int* list) {
    int n = 0;
    const bool hip_joint = j == ChildJoint(kRightHipSegment) || j == ChildJoint(kLeftHipSegment);
    if (combined && (hip_joint ? options_.hip_child_weight : options_.child_weight) > 0)
      for (int s = 0; s < kNumSegments; ++s)
        if (ParentJointOfSegment(s) == j) list[n++] = s;
    return n;
  };
  int children[3];
  const int num_children = children_of(joint, children);
  // Rigid pelvis: the left hip keeps the marked frame's angle to the right
  // hip at the pelvis (a rigid girdle); its turn about the pelvis-to-right-
  // hip axis is the last frame's (nearest to the last left hip) during the
  // right hip's search, then searched over girdle_twists about it.
  const bool rigid_pelvis = combined && options_.rigid_pelvis && joint == kRightHip;
  const int partner_seg = kLeftHipSegment;
  const double partner_length = body_.skeleton.Length(kLeftHipSegment);
  int partner_children[3];
  const int num_partner_children = rigid_pelvis ? children_of(kLeftHip, partner_children) : 0;
  const Eigen::Vector3d last_left =
      last.lifted.joints[kLeftHip].camera - last.lifted.joints[kPelvis].camera;
  const double girdle_sin = std::sqrt(std::max(0.0, 1.0 - girdle_cos_ * girdle_cos_));
  // The left hip's camera point for the right hip at `right` (camera frame),
  // turned by `twist` radians about the pelvis-to-right-hip axis.
  auto left_hip_of = [&](const Eigen::Vector3d& right, double twist) {
    const Eigen::Vector3d a = (right - pe.camera).normalized();
    Eigen::Vector3d e = last_left - last_left.dot(a) * a;
    if (e.norm() < 1e-9 * std::max(1.0, last_left.norm())) e = a.unitOrthogonal();
    e.normalize();
    if (twist != 0) e = std::cos(twist) * e + std::sin(twist) * a.cross(e);
    return Eigen::Vector3d(pe.camera + partner_length * (girdle_cos_ * a + girdle_sin * e));
  };

  const Eigen::Vector2d puv = camera_.Centre(pe.image);
  const std::vector<Samples>* set = &coarse_samples_;
  const bool want_temporal = combined && options_.temporal_weight > 0;
  auto score = [&](int s, const Eigen::Matrix3d& R, const Eigen::Vector3d& P, bool want_pixel,
                   const std::vector<Samples>* which) {
    return ScoreSegment((*which)[s], v, R, P, want_pixel, want_temporal);
  };
  auto surround = [&](int s, const Eigen::Matrix3d& R, const Eigen::Vector3d& P) {
    return SurroundExcess(coarse_samples_[s], fine_samples_[s], v, R, P);
  };
  const bool want_pixel = combined && (options_.pixel_weight > 0 || want_temporal);
  int evaluated = 0;

  // A segment's terms, and its children's placed with last frame's
  // angles (predictions: the coarse samples are enough for them).
  auto segment_cost = [&](int sg, const SegmentScore& sc, const Eigen::Matrix3d& R,
                          const Eigen::Vector3d& P, const Eigen::Vector3d& end,
                          const int* kids, int num_kids) {
    const bool hip = sg == kRightHipSegment || sg == kLeftHipSegment;
    double c = SegmentTerms(options_, sc, want_temporal, [&] { return surround(sg, R, P); });
    if (hip) c *= options_.hip_segment_weight;
    const double child_weight = hip ? options_.hip_child_weight : options_.child_weight;
    if (num_kids > 0) {
      double sum = 0;
      for (int i = 0; i < num_kids; ++i) {
        const int cs = kids[i];
        auto child_term = [&](const Eigen::Matrix3d& Rc) {
          const SegmentScore ch = score(cs, Rc, end, want_pixel, &coarse_samples_);
          return SegmentTerms(options_, ch, want_temporal, [&] { return surround(cs, Rc, end); });
        };
        // Relative: the child keeps its last angles relative to the
        // candidate's segment (it swings with it); world: it keeps
        // its last orientation in the camera frame (it stays put).
        double t = std::numeric_limits<double>::infinity();
        if (options_.child_placement != ChildPlacement::kWorld)
          t = child_term(R * RotationFromEulerZYX(last.lifted.angles[cs]));
        if (options_.child_placement != ChildPlacement::kRelative)
          t = std::min(t, child_term(last_world[cs]));
        sum += t;
      }
      c += child_weight * sum / num_kids;
    }
    return c;
  };

  // One grid point: both depth roots (only_sign 0) or one of them.
  auto evaluate = [&](const Eigen::Vector2d& c, int only_sign) {
    Candidate best;
    const Eigen::Vector2d cuv = camera_.Centre(c);
    const DepthRoots roots = ortho ? SolveChildDepthOrthographic(puv, cuv, L, root_scale_)
                                   : SolveChildDepth(puv, pe.scale, cuv, L, camera_.k);
    const int nroots = roots.clamped ? 1 : 2;
    for (int r = 0; r < nroots; ++r) {
      Candidate cand;
      cand.valid = true;
      cand.sign = roots.clamped ? 0 : (r == 0 ? -1 : 1);
      if (only_sign != 0 && !roots.clamped && cand.sign != only_sign) continue;
      cand.clamped = roots.clamped;
      cand.dz = roots.clamped ? roots.nearer : roots.ForSign(cand.sign);
      Eigen::Vector3d X;
      if (ortho) {
        X = Eigen::Vector3d(root_scale_ * cuv.x(), root_scale_ * cuv.y(), pe.camera.z() + cand.dz);
      } else {
        X = camera_.Backproject(c, pe.scale + camera_.k * cand.dz);
      }
      if (roots.clamped) {
        const Eigen::Vector3d d = X - pe.camera;
        if (d.norm() > 0) X = pe.camera + L * d.normalized();
      }
      cand.angles = SegmentAnglesFromDirection(seg, Rp.transpose() * (X - pe.camera));
      cand.world = Rp * RotationFromEulerZYX(cand.angles);
      cand.camera = pe.camera + cand.world * rest;
      cand.dz = cand.camera.z() - pe.camera.z();
      cand.scale = ortho ? root_scale_ : camera_.ScaleAtDepth(cand.camera.z());
      cand.image = ortho ? Eigen::Vector2d(cand.camera.x() / root_scale_ + camera_.cx,
                                           cand.camera.y() / root_scale_ + camera_.cy)
                         : camera_.Project(cand.camera);
      const SegmentScore own = score(seg, cand.world, pe.camera, want_pixel, set);
      cand.distance = own.distance;
      if (!combined) {
        cand.cost = own.distance;
      } else {
        double cost = segment_cost(seg, own, cand.world, pe.camera, cand.camera, children,
                                   num_children);
        if (rigid_pelvis) {
          const Eigen::Vector3d Xl = left_hip_of(cand.camera, 0.0);
          const EulerZYX al = SegmentAnglesFromDirection(partner_seg, Rp.transpose() * (Xl - pe.camera));
          const Eigen::Matrix3d Rl = Rp * RotationFromEulerZYX(al);
          const SegmentScore so = score(partner_seg, Rl, pe.camera, want_pixel, set);
          cost = 0.5 * (cost + segment_cost(partner_seg, so, Rl, pe.camera, Xl, partner_children,
                                            num_partner_children));
          cand.distance = 0.5 * (own.distance + so.distance);
        }
        const double ddz = (cand.dz - dz_pred) / L;
        cost += options_.depth_weight * ddz * ddz;
        const double fold = std::abs(cand.dz) / L - options_.foreshortening_free;
        if (fold > 0) cost += options_.foreshortening_weight * fold * fold;
        const double dm =
            (two_windows ? std::min((c - c0).norm(), (c - c_world).norm()) : (c - c0).norm()) /
            std::max(1.0, h);
        cost += options_.motion_weight * dm * dm;
        cand.cost = cost;
      }
      ++evaluated;
      if (!best.valid) {
        best = cand;
      } else if (cand.cost < best.cost - 1e-9 ||
                 (!combined && std::abs(cand.cost - best.cost) <= 1e-9 &&
                  std::abs(cand.dz - dz_last) < std::abs(best.dz - dz_last))) {
        // The paper's matcher breaks exact ties by continuity of dz.
        cand.other_root_cost = best.cost;
        best = cand;
      } else {
        best.other_root_cost = cand.cost;
      }
    }
    return best;
  };

  // Grid search, stage 1: step `step` over A with the coarse samples.
  const int step = H >= 2 ? options_.coarse_step : 1;
  const int side = 2 * H + 1;
  struct Scored {
    Candidate c;
    int i = 0, j = 0;
  };
  std::vector<Scored> stage1;
  stage1.reserve(static_cast<size_t>((2 * (H / step) + 1) * (2 * (H / step) + 1)));
  const int M = H / step;
  for (int w = 0; w < (two_windows ? 2 : 1); ++w)
    for (int j = -M; j <= M; ++j)
      for (int i = -M; i <= M; ++i) {
        const int pi = i * step + (w ? ox : 0), pj = j * step + (w ? oy : 0);
        if (w && std::abs(pi) <= M * step && std::abs(pj) <= M * step && pi % step == 0 && pj % step == 0)
          continue;  // already scored in the first window
        Candidate c = evaluate(c0 + Eigen::Vector2d(pi, pj), 0);
        if (c.valid) stage1.push_back({c, pi, pj});
      }
  MONOCAP_CHECK(!stage1.empty());
  auto in_windows = [&](int i, int j) {
    return (std::abs(i) <= H && std::abs(j) <= H) ||
           (two_windows && std::abs(i - ox) <= H && std::abs(j - oy) <= H);
  };
  // Exact ties (flat cost, e.g. a uniform limb) go to the point nearest the
  // search centre.
  auto better = [](const Scored& a, const Scored& b) {
    if (a.c.cost < b.c.cost - 1e-7) return true;
    if (a.c.cost > b.c.cost + 1e-7) return false;
    return a.i * a.i + a.j * a.j < b.i * b.i + b.j * b.j;
  };
  Scored win = *std::min_element(stage1.begin(), stage1.end(), better);
  const bool same_sets = options_.pixel_budget == options_.refine_pixel_budget;
  const int K = std::min<int>(options_.refine_candidates, static_cast<int>(stage1.size()));
  if (K > 0 && (step > 1 || !same_sets)) {
    // Stage 2: the neighbourhoods of the K best, with the fine samples.
    std::partial_sort(stage1.begin(), stage1.begin() + K, stage1.end(), better);
    set = &fine_samples_;
    const int r2 = std::max(1, step - 1);
    // Bookkeeping over the bounding box of the window(s).
    const int bx0 = std::min(-H, ox - H), by0 = std::min(-H, oy - H);
    const int bw = std::max(H, ox + H) - bx0 + 1, bh = std::max(H, oy + H) - by0 + 1;
    visited_.assign(static_cast<size_t>(two_windows ? bw * bh : side * side), 0);
    const int vx0 = two_windows ? bx0 : -H, vy0 = two_windows ? by0 : -H, vw = two_windows ? bw : side;
    bool have = false;
    for (int q = 0; q < K; ++q) {
      for (int dj = -r2; dj <= r2; ++dj)
        for (int di = -r2; di <= r2; ++di) {
          const int i = stage1[q].i + di, j = stage1[q].j + dj;
          if (!in_windows(i, j)) continue;
          uint8_t& v = visited_[static_cast<size_t>(j - vy0) * vw + (i - vx0)];
          if (v) continue;
          v = 1;
          // The root (sign) that won at the stage-1 point.
          Scored s2{evaluate(c0 + Eigen::Vector2d(i, j), stage1[q].c.sign), i, j};
          if (s2.c.valid && (!have || better(s2, win))) {
            win = s2;
            have = true;
          }
        }
    }
  }
  Candidate best = win.c;
  MONOCAP_CHECK(best.valid);

  JointEstimate& e = out->lifted.joints[joint];
  e.valid = true;
  e.image = best.image;
  e.camera = best.camera;
  e.scale = best.scale;
  e.dz = best.dz;
  e.sign = best.sign;
  e.clamped = best.clamped;
  e.rule = combined ? "combined" : "histogram";
  e.margin = std::isfinite(best.other_root_cost) ? best.other_root_cost - best.cost : 0.0;
  out->lifted.angles[seg] = best.angles;
  (*world)[seg] = best.world;
  JointTrack& t = out->tracks[joint];
  t.match_distance = best.distance;
  t.cost = best.cost;
  t.search_radius = h;
  t.candidates = evaluated;
  if (rigid_pelvis) {
    // The left hip: the girdle's twist about the right hip's axis, searched
    // around the last frame's (twist 0) with the fine samples; ties go to
    // the smallest twist.
    const double step_rad = options_.girdle_twist_step_deg * std::numbers::pi / 180.0;
    double best_twist = 0, best_cost = std::numeric_limits<double>::infinity(), best_distance = 0;
    for (int k = 0; k <= 2 * options_.girdle_twists; ++k) {
      const int q = (k + 1) / 2 * (k % 2 ? 1 : -1);  // 0, 1, -1, 2, -2, ...
      const double tw = q * step_rad;
      const Eigen::Vector3d Xl = left_hip_of(best.camera, tw);
      const EulerZYX al = SegmentAnglesFromDirection(partner_seg, Rp.transpose() * (Xl - pe.camera));
      const Eigen::Matrix3d Rl = Rp * RotationFromEulerZYX(al);
      const SegmentScore so = score(partner_seg, Rl, pe.camera, want_pixel, &fine_samples_);
      const double c = segment_cost(partner_seg, so, Rl, pe.camera, Xl, partner_children,
                                    num_partner_children);
      ++evaluated;
      if (c < best_cost - 1e-9) {
        best_cost = c;
        best_twist = tw;
        best_distance = so.distance;
      }
    }
    t.candidates = evaluated;
    const Eigen::Vector3d Xl = left_hip_of(best.camera, best_twist);
    const EulerZYX al = SegmentAnglesFromDirection(partner_seg, Rp.transpose() * (Xl - pe.camera));
    const Eigen::Matrix3d Rl = Rp * RotationFromEulerZYX(al);
    JointEstimate& l = out->lifted.joints[kLeftHip];
    l = JointEstimate();
    l.valid = true;
    l.camera = pe.camera + Rl * (partner_length * RestDirection(partner_seg));
    l.dz = l.camera.z() - pe.camera.z();
    l.scale = ortho ? root_scale_ : camera_.ScaleAtDepth(l.camera.z());
    l.image = ortho ? Eigen::Vector2d(l.camera.x() / root_scale_ + camera_.cx,
                                      l.camera.y() / root_scale_ + camera_.cy)
                    : camera_.Project(l.camera);
    // The root of Eq. 5 the rigid girdle's depth is nearer to.
    const DepthRoots lr =
        ortho ? SolveChildDepthOrthographic(puv, camera_.Centre(l.image), partner_length, root_scale_)
              : SolveChildDepth(puv, pe.scale, camera_.Centre(l.image), partner_length, camera_.k);
    l.clamped = lr.clamped;
    l.sign = lr.clamped ? 0 : (std::abs(l.dz - lr.ForSign(-1)) <= std::abs(l.dz - lr.ForSign(1)) ? -1 : 1);
    l.rule = "rigid pelvis (the marked frame's girdle)";
    out->lifted.angles[partner_seg] = al;
    (*world)[partner_seg] = Rl;
    JointTrack& tl = out->tracks[kLeftHip];
    tl = t;
    tl.match_distance = best_distance;
    tl.cost = best_cost;
    tl.candidates = 2 * options_.girdle_twists + 1;
  }
}

void Tracker::Finish(TrackedFrame* out, const std::array<Eigen::Matrix3d, kNumSegments>& world) {
  out->rectangles.resize(kNumSegments);
  for (int seg = 0; seg < kNumSegments; ++seg) {
    SegmentPlacement pl;
    pl.world_rotation = world[seg];
    pl.parent = out->lifted.joints[ParentJointOfSegment(seg)].camera;
    pl.orthographic = options_.model == ProjectionModel::kScaledOrthographic;
    pl.root_scale = root_scale_;
    out->rectangles[seg] = MorphedQuad(model_.segment(seg), pl, camera_);
  }
  // Poor matches: absolute threshold or much worse than the running median.
  for (int j = 0; j < kNumJoints; ++j) {
    JointTrack& t = out->tracks[j];
    std::deque<double>& w = distances_[j];
    double median = 0;
    if (!w.empty()) {
      std::vector<double> tmp(w.begin(), w.end());
      std::nth_element(tmp.begin(), tmp.begin() + tmp.size() / 2, tmp.end());
      median = tmp[tmp.size() / 2];
    }
    t.poor = t.match_distance > options_.poor_distance ||
             (w.size() >= 5 && median > 0.02 && t.match_distance > options_.poor_median_factor * median);
    w.push_back(t.match_distance);
    if (static_cast<int>(w.size()) > options_.poor_median_window) w.pop_front();
    summary_.poor_joints += t.poor;
    summary_.candidates += t.candidates;
  }
  double sum = 0;
  for (int j = 0; j < kNumJoints; ++j) sum += out->tracks[j].match_distance;
  summary_.mean_match_distance =
      (summary_.mean_match_distance * summary_.frames + sum / kNumJoints) / (summary_.frames + 1);
  summary_.frames += 1;
}

void Tracker::SetBackground(const cv::Mat& background) {
  if (background.empty()) {
    background_given_ = false;
    background_.release();
    background_known_.release();
    return;
  }
  if (background.type() != CV_8UC3 || background.cols != camera_.width ||
      background.rows != camera_.height)
    ThrowInputError("background: expected an 8-bit BGR image of ", camera_.width, "x",
                    camera_.height, ", got ", background.cols, "x", background.rows);
  background_ = background.clone();
  background_known_ = cv::Mat(background.size(), CV_8U, cv::Scalar(255));
  background_given_ = true;
}

cv::Mat Tracker::BodyMask(const std::vector<SegmentQuad>& rectangles) const {
  cv::Mat mask(camera_.height, camera_.width, CV_8U, cv::Scalar(0));
  for (int seg = 0; seg < static_cast<int>(rectangles.size()); ++seg) {
    const SegmentQuad& q = rectangles[seg];
    // q: two corners at the parent end, two at the far end.
    const Eigen::Vector2d a = 0.5 * (q[0] + q[1]), b = 0.5 * (q[2] + q[3]);
    const double w = std::max((q[0] - q[1]).norm(), (q[2] - q[3]).norm());
    const double grow = options_.background_margin * w + 4.0;
    Eigen::Vector2d e = b - a;
    const double len = e.norm();
    e = len > 1e-9 ? Eigen::Vector2d(e / len) : Eigen::Vector2d(0, 1);
    const Eigen::Vector2d n(-e.y(), e.x());
    const double half = 0.5 * w + grow;
    const Eigen::Vector2d p0 = a - grow * e, p1 = b + grow * e;
    const cv::Point pts[4] = {
        cv::Point(static_cast<int>(std::lround((p0 + half * n).x())), static_cast<int>(std::lround((p0 + half * n).y()))),
        cv::Point(static_cast<int>(std::lround((p0 - half * n).x())), static_cast<int>(std::lround((p0 - half * n).y()))),
        cv::Point(static_cast<int>(std::lround((p1 - half * n).x())), static_cast<int>(std::lround((p1 - half * n).y()))),
        cv::Point(static_cast<int>(std::lround((p1 + half * n).x())), static_cast<int>(std::lround((p1 + half * n).y())))};
    cv::fillConvexPoly(mask, pts, 4, cv::Scalar(255));
  }
  return mask;
}

void Tracker::UpdateBackground(const cv::Mat& frame, const std::vector<SegmentQuad>& rectangles) {
  if (background_given_) return;
  if (!background_.empty() && !options_.background_fill && options_.background_rate <= 0) return;
  const cv::Mat body = BodyMask(rectangles);
  if (background_.empty()) {
    background_ = frame.clone();
    background_known_ = 255 - body;
    previous_frame_ = frame.clone();
    return;
  }
  const int rate = static_cast<int>(std::lround(256 * options_.background_rate));
  const int still = static_cast<int>(options_.background_threshold / 2);
  for (int y = 0; y < frame.rows; ++y) {
    const uint8_t* f = frame.ptr<uint8_t>(y);
    const uint8_t* p = previous_frame_.ptr<uint8_t>(y);
    const uint8_t* m = body.ptr<uint8_t>(y);
    uint8_t* b = background_.ptr<uint8_t>(y);
    uint8_t* k = background_known_.ptr<uint8_t>(y);
    for (int x = 0; x < frame.cols; ++x) {
      if (m[x]) continue;
      const int i = 3 * x;
      if (k[x]) {
        if (rate == 0) continue;
        for (int c = 0; c < 3; ++c) b[i + c] = static_cast<uint8_t>(b[i + c] + (((f[i + c] - b[i + c]) * rate) >> 8));
      } else if (options_.background_fill && std::abs(f[i] - p[i]) <= still && std::abs(f[i + 1] - p[i + 1]) <= still &&
                 std::abs(f[i + 2] - p[i + 2]) <= still) {
        b[i] = f[i];
        b[i + 1] = f[i + 1];
        b[i + 2] = f[i + 2];
        k[x] = 255;
      }
    }
  }
  frame.copyTo(previous_frame_);
}

cv::Mat MedianBackground(const std::vector<cv::Mat>& frames) {
  if (frames.empty()) ThrowInputError("background: no frames to take the median of");
  const cv::Size size = frames[0].size();
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].size() != size || frames[i].type() != CV_8UC3)
      ThrowInputError("background: frame ", i, " is not an 8-bit BGR image of ", size.width, "x",
                      size.height);
  cv::Mat out(size, CV_8UC3);
  const size_t n = frames.size();
  std::vector<uint8_t> v(n);
  for (int y = 0; y < size.height; ++y) {
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < 3 * size.width; ++x) {
      for (size_t i = 0; i < n; ++i) v[i] = frames[i].ptr<uint8_t>(y)[x];
      std::nth_element(v.begin(), v.begin() + n / 2, v.end());
      o[x] = v[n / 2];
    }
  }
  return out;
}

void Tracker::UpdateLastGreys(const cv::Mat& img, const TrackedFrame& out,
                              const std::array<Eigen::Matrix3d, kNumSegments>& world) {
  const bool ortho = options_.model == ProjectionModel::kScaledOrthographic;
  const uint8_t* data = img.ptr<uint8_t>(0);
  for (std::vector<Samples>* set : {&coarse_samples_, &fine_samples_}) {
    for (int seg = 0; seg < kNumSegments; ++seg) {
      Samples& S = (*set)[seg];
      S.last_offset.resize(S.n);
      ProjectNearest(S.x.data(), S.y.data(), S.n, world[seg],
                     out.lifted.joints[ParentJointOfSegment(seg)].camera,
                     static_cast<int>(img.step[0]), img.cols, img.rows,
                     static_cast<float>(camera_.k), static_cast<float>(camera_.cx),
                     static_cast<float>(camera_.cy), ortho, static_cast<float>(root_scale_),
                     S.last_offset.data());
      for (int i = 0; i < S.n; ++i) {
        const int32_t o = S.last_offset[i];
        // Outside the image: the model's own grey level.
        S.last_grey[i] = o < 0 ? S.grey[i] : PixelGrey(data + o);
      }
    }
  }
}

void Tracker::ForgetStaticGreys(const uint8_t* data) {
  const float threshold = static_cast<float>(options_.temporal_static_threshold);
  for (std::vector<Samples>* set : {&coarse_samples_, &fine_samples_})
    for (Samples& S : *set)
      for (size_t i = 0; i < S.last_offset.size(); ++i) {
        const int32_t o = S.last_offset[i];
        if (o >= 0 && std::abs(PixelGrey(data + o) - S.last_grey[i]) < threshold)
          S.last_grey[i] = S.grey[i];
      }
}

TrackedFrame Tracker::Track(const cv::Mat& frame, int index) {
  if (frame.empty() || frame.type() != CV_8UC3)
    ThrowInputError("frame ", index, ": expected an 8-bit BGR image");
  if (frame.cols != camera_.width || frame.rows != camera_.height)
    ThrowInputError("frame ", index, ": size ", frame.cols, "x", frame.rows, " differs from the first ",
                    camera_.width, "x", camera_.height);
  cv::Mat img = frame.isContinuous() ? frame : frame.clone();
  TrackedFrame out;
  out.lifted.index = index;
  TrackRoot(img, &out);

  internal::MatchFrame v;
  const bool use_background = !background_.empty() &&
                              options_.matcher == MatcherKind::kCombined &&
                              options_.background_weight > 0;
  if (use_background) {
    // 255 where the pixel looks like the (known) background, soft in between.
    background_map_.create(img.rows, img.cols, CV_8U);
    const float t0 = 0.5f * static_cast<float>(options_.background_threshold);
    const float t1 = 1.5f * static_cast<float>(options_.background_threshold);
    uint8_t ramp[256];
    for (int d = 0; d < 256; ++d)
      ramp[d] = static_cast<uint8_t>(std::lround(255.0f * std::clamp((t1 - d) / (t1 - t0), 0.0f, 1.0f)));
    for (int y = 0; y < img.rows; ++y) {
      const uint8_t* a = img.ptr<uint8_t>(y);
      const uint8_t* b = background_.ptr<uint8_t>(y);
      const uint8_t* k = background_known_.ptr<uint8_t>(y);
      uint8_t* m = background_map_.ptr<uint8_t>(y);
      for (int x = 0; x < img.cols; ++x) {
        const int d0 = std::abs(a[3 * x] - b[3 * x]), d1 = std::abs(a[3 * x + 1] - b[3 * x + 1]),
                  d2 = std::abs(a[3 * x + 2] - b[3 * x + 2]);
        m[x] = ramp[std::max(d0, std::max(d1, d2))] & k[x];
      }
    }
    v.background = background_map_.ptr<uint8_t>(0);
  }
  v.data = img.ptr<uint8_t>(0);
  v.step = img.step[0];
  v.width = img.cols;
  v.height = img.rows;
  v.lut = model_.quantizer().Table();
  v.outside_bin = model_.quantizer().OutsideBin();
  v.num_bins = model_.quantizer().NumBins();
  v.k = static_cast<float>(camera_.k);
  v.cx = static_cast<float>(camera_.cx);
  v.cy = static_cast<float>(camera_.cy);
  v.orthographic = options_.model == ProjectionModel::kScaledOrthographic;
  v.root_scale = static_cast<float>(root_scale_);
  v.bilinear = options_.bilinear;

  std::array<Eigen::Matrix3d, kNumSegments> world;
  last_world_ = WorldRotations(history_.back().lifted.angles);
  const bool temporal = options_.matcher == MatcherKind::kCombined && options_.temporal_weight > 0;
  // The temporal term's reference: a pixel the same in this frame as under
  // last frame's placement (the static background a misplaced segment
  // covered, or a still, flat limb) says nothing about the motion; there
  // the reference is the model's grey level.
  if (temporal) ForgetStaticGreys(v.data);
  if (options_.matcher == MatcherKind::kCombined && options_.rigid_pelvis &&
      options_.root_body_radius_px > 0 && root_inside_)
    RefineRootByBody(v, &out);
  // The template's rectangle wholly inside the image, as for the refinement.
  if (options_.root_scale_tracking == RootScaleTracking::kTemplateAndBody && root_inside_) {
    FitRootScaleToBody(v, &out);
    v.root_scale = static_cast<float>(root_scale_);
  }
  UpdateRootPatch(img, out.lifted.joints[kPelvis].image);
  const bool rigid_pelvis =
      options_.matcher == MatcherKind::kCombined && options_.rigid_pelvis;
  for (int joint : DepthFirstJoints()) {
    if (joint == kPelvis) continue;
    if (joint == kLeftHip && rigid_pelvis) continue;  // placed with the right hip
    TrackJoint(v, joint, &out, &world);
  }
  Finish(&out, world);
  if (temporal) UpdateLastGreys(img, out, world);
  if (options_.matcher == MatcherKind::kCombined && options_.online_background &&
      options_.background_weight > 0)
    UpdateBackground(img, out.rectangles);
  history_.push_back(out);
  while (history_.size() > 2) history_.pop_front();
  return out;
}

}  // namespace monocap
