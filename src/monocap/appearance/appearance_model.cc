#include "monocap/appearance/appearance_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "monocap/util/error.h"

namespace monocap {

// ---------------------------------------------------------------------------
// Colour quantisation.

std::string ColorBinningOptions::Check() const {
  if (hue_bins < 1 || saturation_bins < 1 || value_bins < 1)
    return "colour bins: hue, saturation and value bins must each be at least 1";
  if (hue_bins * saturation_bins + value_bins + 1 > 255)
    return StrCat("colour bins: ", hue_bins, " x ", saturation_bins, " + ", value_bins,
                            " + 1 bins do not fit in 255");
  if (!(min_saturation >= 0 && min_saturation < 1)) return "min_saturation must be in [0, 1)";
  if (!(min_value >= 0 && min_value < 1)) return "min_value must be in [0, 1)";
  return {};
}

ColorQuantizer::ColorQuantizer(const ColorBinningOptions& options) : options_(options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError(e);
  const int chroma = options.hue_bins * options.saturation_bins;
  num_bins_ = chroma + options.value_bins + 1;
  lut_.resize(1 << 15);
  for (int b5 = 0; b5 < 32; ++b5)
    for (int g5 = 0; g5 < 32; ++g5)
      for (int r5 = 0; r5 < 32; ++r5) {
        // The centre of the 5-bit cell, in [0, 1].
        const double b = ((b5 << 3) + 4) / 255.0, g = ((g5 << 3) + 4) / 255.0,
                     r = ((r5 << 3) + 4) / 255.0;
        const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
        const double v = mx;
        const double s = mx > 0 ? (mx - mn) / mx : 0.0;
        int bin;
        if (s >= options.min_saturation && v >= options.min_value && mx > mn) {
          double h;  // degrees
          if (mx == r) h = 60.0 * (g - b) / (mx - mn);
          else if (mx == g) h = 60.0 * (b - r) / (mx - mn) + 120.0;
          else h = 60.0 * (r - g) / (mx - mn) + 240.0;
          if (h < 0) h += 360.0;
          const int hb = std::min(options.hue_bins - 1, static_cast<int>(h / 360.0 * options.hue_bins));
          const double sn = (s - options.min_saturation) / (1.0 - options.min_saturation);
          const int sb = std::clamp(static_cast<int>(sn * options.saturation_bins), 0,
                                    options.saturation_bins - 1);
          bin = hb * options.saturation_bins + sb;
        } else {
          bin = chroma + std::clamp(static_cast<int>(v * options.value_bins), 0,
                                    options.value_bins - 1);
        }
        lut_[(b5 << 10) | (g5 << 5) | r5] = static_cast<uint8_t>(bin);
      }
}

ColorHistogram NormalizedHistogram(const std::vector<double>& counts) {
  ColorHistogram h;
  h.p = counts;
  double sum = 0;
  for (double c : counts) sum += c;
  if (sum > 0)
    for (double& v : h.p) v /= sum;
  return h;
}

double BhattacharyyaDistance(const ColorHistogram& h1, const ColorHistogram& h2) {
  MONOCAP_CHECK(h1.p.size() == h2.p.size(), "histograms of different sizes");
  double s1 = 0, s2 = 0, bc = 0;
  for (size_t i = 0; i < h1.p.size(); ++i) {
    s1 += h1.p[i];
    s2 += h2.p[i];
    bc += std::sqrt(h1.p[i] * h2.p[i]);
  }
  if (!(s1 > 0 && s2 > 0)) return 1.0;
  bc /= std::sqrt(s1 * s2);  // normalise (a no-op for normalised input)
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

// ---------------------------------------------------------------------------
// The initial body.

std::string InitialBodyOptions::Check() const {
  if (reference_segment < 0 || reference_segment >= kNumSegments)
    return "reference segment out of range";
  if (skeleton) {
    if (const std::string e = skeleton->Validate(); !e.empty()) return "skeleton: " + e;
  }
  if (height_m) {
    if (skeleton) return "height_m scales the lengths estimated from the marked frame; scale the "
                         "skeleton file itself (its height_m)";
    if (const std::string e = Skeleton::CheckHeightMetres(*height_m); !e.empty())
      return "height_m " + e;
  }
  return {};
}

InitialBody BodyFromInit(const InitFile& init, const Camera& camera,
                         const InitialBodyOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("initial body: ", e);
  if (const std::string e = camera.Validate(); !e.empty()) ThrowInputError("camera: ", e);
  if (init.width != camera.width || init.height != camera.height)
    ThrowInputError("init file: image_size ", init.width, "x", init.height,
                    " differs from the video's ", camera.width, "x", camera.height);
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d& p = init.joints[j];
    if (!p.allFinite())
      ThrowInputError("init file: joint ", JointName(j), " is not a finite position");
  }
  InitialBody body;
  LiftedFrame& f = body.frame;
  f.index = init.frame;
  if (!options.skeleton) {
    // §4.1: the whole body parallel to the image, one scale factor.
    Keypoints2D kp;
    for (int j = 0; j < kNumJoints; ++j) kp[j] = Keypoint{init.joints[j], 1.0};
    for (int seg = 0; seg < kNumSegments; ++seg) {
      if ((init.joints[ChildJoint(seg)] - init.joints[ParentJointOfSegment(seg)]).norm() < 1e-9)
        ThrowInputError("init file, frame ", init.frame, ": segment ", SegmentName(seg),
                        " has zero length (joints ", JointName(ParentJointOfSegment(seg)), " and ",
                        JointName(ChildJoint(seg)), " coincide)");
    }
    LengthsFromFrameOptions lo;
    lo.reference = options.reference_segment;
    lo.symmetric = options.symmetric;
    body.skeleton = EstimateLengthsFromParallelFrame(kp, lo);
    const double ref_image = (init.joints[ChildJoint(options.reference_segment)] -
                              init.joints[ParentJointOfSegment(options.reference_segment)])
                                 .norm();
    body.root_scale = DefaultRelativeLengths()[options.reference_segment] / ref_image;
    if (options.height_m) {
      // The same body in metres: every length and the root's scale factor
      // (a length over its image length) by one factor.
      const double before = body.skeleton.Length(options.reference_segment);
      body.skeleton = body.skeleton.WithHeightMetres(*options.height_m);
      body.root_scale *= body.skeleton.Length(options.reference_segment) / before;
    }
    for (int j = 0; j < kNumJoints; ++j) {
      JointEstimate& e = f.joints[j];
      e.valid = true;
      e.image = init.joints[j];
      e.scale = body.root_scale;
      e.camera = camera.Backproject(init.joints[j], body.root_scale);
      e.dz = 0.0;
      e.sign = 0;
      e.rule = j == kPelvis ? "root" : "init (parallel to the image)";
    }
    f.root_scale = body.root_scale;
    f.angles = InverseKinematics(f.Positions());
    return body;
  }
  // Known lengths: lift the marks by Eq. 5, the smaller-|dz| root.
  body.skeleton = *options.skeleton;
  KeypointSequence seq;
  seq.width = camera.width;
  seq.height = camera.height;
  seq.source = "init file";
  KeypointFrame kf;
  kf.index = init.frame;
  for (int j = 0; j < kNumJoints; ++j) kf.joints[j] = Keypoint{init.joints[j], 1.0};
  seq.frames.push_back(kf);
  LiftOptions lo;
  lo.root_scale = RootScaleMode::kFirstFrameAllSegments;
  Lifter lifter(body.skeleton, camera, lo, std::make_unique<PaperSignPolicy>());
  LiftResult r = lifter.LiftSequence(seq);
  body.frame = r.frames.front();
  body.root_scale = body.frame.root_scale;
  return body;
}

// ---------------------------------------------------------------------------
// The appearance model.

const std::array<double, kNumSegments>& DefaultWidthFractions() {
  static const std::array<double, kNumSegments> w = {
      1.30,  // lower torso
      0.85,  // upper torso
      0.45,  // right clavicle
      0.40,  // right upper arm
      0.28,  // right lower arm
      0.45,  // left clavicle
      0.40,  // left upper arm
      0.28,  // left lower arm
      1.00,  // right hip
      0.42,  // right thigh
      0.26,  // right leg
      1.00,  // left hip
      0.42,  // left thigh
      0.26,  // left leg
      0.60,  // neck
  };
  return w;
}

std::array<std::optional<double>, kNumSegments> EstimateSegmentWidths(
    const cv::Mat& frame, const std::array<Eigen::Vector2d, kNumJoints>& joints) {
  MONOCAP_CHECK(!frame.empty() && frame.type() == CV_8UC3, "EstimateSegmentWidths: a BGR frame");
  constexpr int kMeasured[] = {kRightUpperArm, kRightLowerArm, kLeftUpperArm, kLeftLowerArm,
                               kRightThigh,    kRightLeg,      kLeftThigh,    kLeftLeg, kNeck};
  // Each measured segment's width over its default (NaN: not measured).
  std::array<double, kNumSegments> ratio;
  ratio.fill(std::numeric_limits<double>::quiet_NaN());
  std::array<double, kNumSegments> default_px{};
  for (int seg : kMeasured) {
    const Eigen::Vector2d a = joints[ParentJointOfSegment(seg)], b = joints[ChildJoint(seg)];
    const double length = (b - a).norm();
    if (!(length >= 1)) continue;
    const Eigen::Vector2d e = (b - a) / length, n(-e.y(), e.x());
    const double w0 = DefaultWidthFractions()[seg] * length;
    default_px[seg] = w0;
    const int reach = static_cast<int>(std::ceil(0.9 * w0)) + 2;
    // The mean colour at each signed distance across the segment.
    std::vector<Eigen::Vector3d> profile(2 * reach + 1, Eigen::Vector3d::Zero());
    std::vector<int> samples(2 * reach + 1, 0);  // pixels inside the frame at each distance
    int along = 0;
    for (double t = 0.25 * length; t <= 0.75 * length; t += 1.0) ++along;
    for (int d = -reach; d <= reach; ++d) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (double t = 0.25 * length; t <= 0.75 * length; t += 1.0) {
        const Eigen::Vector2d p = a + t * e + static_cast<double>(d) * n;
        const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
        if (x < 0 || y < 0 || x >= frame.cols || y >= frame.rows) continue;
        const cv::Vec3b& c = frame.at<cv::Vec3b>(y, x);
        sum += Eigen::Vector3d(c[0], c[1], c[2]);
        ++count;
      }
      if (count > 0) profile[d + reach] = sum / count;
      samples[d + reach] = count;
    }
    // Distances with less than half the segment's pixels inside the frame
    // (a limb by the border) give no outline.
    auto seen = [&](int d) { return 2 * samples[d + reach] >= along; };
    auto change = [&](int d) { return (profile[d + 1 + reach] - profile[d - 1 + reach]).norm(); };
    const int lo = std::max(1, static_cast<int>(std::floor(0.25 * w0)));
    const int hi = std::min(reach - 1, static_cast<int>(std::ceil(0.8 * w0)));
    int best = -1;
    double best_change = -1;
    for (int h = lo; h <= hi; ++h) {
      if (!(seen(h - 1) && seen(h + 1) && seen(-h - 1) && seen(-h + 1))) continue;
      const double c = std::min(change(h), change(-h));  // both sides
      if (c > best_change) {
        best_change = c;
        best = h;
      }
    }
    // An outline beyond 0.7-1.4 of the default is not trusted (the default stays).
    const double r = 2.0 * best / w0;
    if (best > 0 && r >= 0.7 && r <= 1.4) ratio[seg] = r;
  }
  std::array<std::optional<double>, kNumSegments> out;
  for (int seg : kMeasured) {
    if (!std::isfinite(ratio[seg])) continue;
    const int m = MirrorSegment(seg);
    double r = ratio[seg];
    if (m != seg && std::isfinite(ratio[m])) {
      const double other = ratio[m];
      r = std::abs(r - other) > 0.3 ? (std::abs(r - 1) <= std::abs(other - 1) ? r : other)
                                    : 0.5 * (r + other);
    }
    out[seg] = r * default_px[seg];
  }
  return out;
}

std::string AppearanceModelOptions::Check() const {
  if (const std::string e = binning.Check(); !e.empty()) return e;
  for (double e : {hand_extension, foot_extension, head_extension})
    if (!(e >= 0 && e <= 2)) return "leaf extensions must be in [0, 2]";
  if (!(flank_offset >= 0 && flank_offset <= 2 && end_offset >= 0 && end_offset <= 2))
    return "surround offsets must be in [0, 2]";
  if (flank_points < 0 || end_points < 0 || flank_points > 200 || end_points > 200)
    return "surround point counts must be in [0, 200]";
  if (!(width_scale > 0 && width_scale <= 4)) return "width_scale must be in (0, 4]";
  return {};
}

namespace {

bool IsLeafSegment(int seg) {
  return seg == kRightLowerArm || seg == kLeftLowerArm || seg == kRightLeg || seg == kLeftLeg ||
         seg == kNeck;
}

// Local coordinates (in the segment's frame) of the point where the ray of
// pixel `px` meets the plane z_local = 0 through `parent`.
Eigen::Vector2f LocalOnPlane(const Eigen::Vector2d& px, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& parent, const Camera& camera) {
  const Eigen::Vector2d uv = camera.Centre(px);
  const Eigen::Vector3d d(uv.x(), uv.y(), 1.0 / camera.k);
  const Eigen::Vector3d n = R.col(2);
  const double den = n.dot(d);
  double lambda = parent.z() * camera.k;  // fallback: the parent's depth
  if (std::abs(den) > 1e-9 * d.norm()) lambda = n.dot(parent) / den;
  const Eigen::Vector3d local = R.transpose() * (lambda * d - parent);
  return local.head<2>().cast<float>();
}

}  // namespace

AppearanceModel AppearanceModel::Build(const cv::Mat& frame, const InitialBody& body,
                                       const std::array<std::optional<double>, kNumSegments>& widths,
                                       const Camera& camera, const AppearanceModelOptions& options) {
  if (const std::string e = options.Check(); !e.empty()) ThrowInputError("appearance model: ", e);
  if (frame.empty() || frame.type() != CV_8UC3)
    ThrowInputError("appearance model: the first frame must be an 8-bit BGR image");
  if (frame.cols != camera.width || frame.rows != camera.height)
    ThrowInputError("appearance model: the first frame is ", frame.cols, "x", frame.rows,
                    " but the camera expects ", camera.width, "x", camera.height);
  AppearanceModel m;
  m.options_ = options;
  m.quantizer_ = ColorQuantizer(options.binning);
  m.camera_ = camera;
  const SegmentRotations world = WorldRotations(body.frame.angles);
  std::array<std::optional<double>, kNumSegments> measured;
  if (options.estimate_missing_widths) {
    std::array<Eigen::Vector2d, kNumJoints> marks;
    for (int j = 0; j < kNumJoints; ++j) marks[j] = body.frame.joints[j].image;
    measured = EstimateSegmentWidths(frame, marks);
  }

  for (int seg = 0; seg < kNumSegments; ++seg) {
    SegmentModel& sm = m.segments_[seg];
    sm.segment = seg;
    const int pj = ParentJointOfSegment(seg), cj = ChildJoint(seg);
    const Eigen::Vector2d a = body.frame.joints[pj].image, b = body.frame.joints[cj].image;
    const Eigen::Vector3d parent = body.frame.joints[pj].camera;
    const Eigen::Matrix3d& R = world[seg];
    sm.length_px = (b - a).norm();
    if (!(sm.length_px > 0))
      ThrowInputError("appearance model: segment ", SegmentName(seg), " has zero image length");
    double w = widths[seg]     ? *widths[seg]
               : measured[seg] ? *measured[seg]
                               : DefaultWidthFractions()[seg] * sm.length_px;
    if (!(std::isfinite(w) && w > 0))
      ThrowInputError("appearance model: segment ", SegmentName(seg), " has width ", w,
                      "; expected a positive number of pixels");
    if (!widths[seg]) sm.measured_width_px = measured[seg];
    w *= options.width_scale;
    sm.width_px = w;
    double extension = 0.0;
    if (seg == kRightLowerArm || seg == kLeftLowerArm) extension = options.hand_extension;
    if (seg == kRightLeg || seg == kLeftLeg) extension = options.foot_extension;
    if (seg == kNeck) extension = options.head_extension;
    sm.extension_px = extension * sm.length_px;
    const Eigen::Vector2d e = (b - a) / sm.length_px;
    const Eigen::Vector2d n(-e.y(), e.x());
    const double along_max = sm.length_px + sm.extension_px;
    const std::array<Eigen::Vector2d, 4> corners = {a + 0.5 * w * n, a - 0.5 * w * n,
                                                    a + along_max * e - 0.5 * w * n,
                                                    a + along_max * e + 0.5 * w * n};
    for (int i = 0; i < 4; ++i) sm.corners[i] = LocalOnPlane(corners[i], R, parent, camera);
    // Surround: flanks along both long sides, and the end band of leaves.
    const double off = std::max(2.0, options.flank_offset * w);
    for (int i = 0; i < options.flank_points; ++i) {
      const double al = (i + 0.5) / options.flank_points * along_max;
      for (double side : {-1.0, 1.0})
        sm.surround.push_back(
            LocalOnPlane(a + al * e + side * (0.5 * w + off) * n, R, parent, camera));
    }
    if (IsLeafSegment(seg)) {
      const double end = along_max + std::max(2.0, options.end_offset * w);
      for (int i = 0; i < options.end_points; ++i) {
        const double ac = options.end_points == 1 ? 0.0 : (i / (options.end_points - 1.0) - 0.5) * w;
        sm.surround.push_back(LocalOnPlane(a + end * e + ac * n, R, parent, camera));
      }
    }

    double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
    for (const auto& c : corners) {
      x0 = std::min(x0, c.x());
      x1 = std::max(x1, c.x());
      y0 = std::min(y0, c.y());
      y1 = std::max(y1, c.y());
    }
    const int ix0 = std::max(0, static_cast<int>(std::ceil(x0)));
    const int ix1 = std::min(frame.cols - 1, static_cast<int>(std::floor(x1)));
    const int iy0 = std::max(0, static_cast<int>(std::ceil(y0)));
    const int iy1 = std::min(frame.rows - 1, static_cast<int>(std::floor(y1)));
    std::vector<double> counts(m.quantizer_.NumBins(), 0.0);
    for (int y = iy0; y <= iy1; ++y) {
      const cv::Vec3b* row = frame.ptr<cv::Vec3b>(y);
      for (int x = ix0; x <= ix1; ++x) {
        const Eigen::Vector2d q(x, y);
        const double al = (q - a).dot(e), ac = (q - a).dot(n);
        if (al < 0 || al > along_max || std::abs(ac) > 0.5 * w) continue;
        ModelPixel p;
        const Eigen::Vector2f l = LocalOnPlane(q, R, parent, camera);
        p.x = l.x();
        p.y = l.y();
        p.bgr = row[x];
        p.bin = static_cast<uint8_t>(m.quantizer_.Bin(p.bgr));
        p.grey = (p.bgr[0] + p.bgr[1] + p.bgr[2]) / 3.0f;
        p.along = static_cast<float>(al);
        p.across = static_cast<float>(ac);
        counts[p.bin] += 1.0;
        sm.pixels.push_back(p);
      }
    }
    if (sm.pixels.empty())
      ThrowInputError("appearance model: the rectangle of segment ", SegmentName(seg),
                      " has no pixel inside the image (frame ", body.frame.index, ")");
    sm.reference = NormalizedHistogram(counts);
  }
  return m;
}

Eigen::Vector2d MorphPoint(const Eigen::Vector2f& local, const SegmentPlacement& pl,
                           const Camera& camera) {
  const Eigen::Vector3d p = pl.parent + pl.world_rotation.col(0) * static_cast<double>(local.x()) +
                            pl.world_rotation.col(1) * static_cast<double>(local.y());
  const double s = pl.orthographic ? pl.root_scale : camera.k * p.z();
  return {p.x() / s + camera.cx, p.y() / s + camera.cy};
}

std::vector<Eigen::Vector2d> MorphSegment(const SegmentModel& model, const SegmentPlacement& pl,
                                          const Camera& camera) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(model.pixels.size());
  for (const ModelPixel& p : model.pixels) out.push_back(MorphPoint({p.x, p.y}, pl, camera));
  return out;
}

std::vector<Eigen::Vector2d> MorphSegment(const SegmentModel& model, const SegmentPlacement& pl,
                                          const Camera& camera, const std::vector<int>& indices) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(indices.size());
  for (int i : indices) out.push_back(MorphPoint({model.pixels[i].x, model.pixels[i].y}, pl, camera));
  return out;
}

std::vector<int> SpreadSamples(const SegmentModel& sm, int budget) {
  MONOCAP_CHECK(budget >= 0);
  const int n_pix = static_cast<int>(sm.pixels.size());
  std::vector<int> out;
  if (budget == 0 || budget >= n_pix) {
    out.resize(n_pix);
    for (int i = 0; i < n_pix; ++i) out[i] = i;
    return out;
  }
  const double along_max = sm.length_px + sm.extension_px;
  const double w = sm.width_px;
  const double cell = std::sqrt(along_max * w / budget);
  const int na = std::max(1, static_cast<int>(std::ceil(along_max / cell)));
  const int nw = std::max(1, static_cast<int>(std::ceil(w / cell)));
  std::vector<int> best(na * nw, -1);
  std::vector<double> best_d(na * nw, std::numeric_limits<double>::infinity());
  for (int i = 0; i < n_pix; ++i) {
    const double al = sm.pixels[i].along, ac = sm.pixels[i].across + 0.5 * w;
    const int ca = std::clamp(static_cast<int>(al / cell), 0, na - 1);
    const int cw = std::clamp(static_cast<int>(ac / cell), 0, nw - 1);
    const double da = al - (ca + 0.5) * cell, dw = ac - (cw + 0.5) * cell;
    const double d = da * da + dw * dw;
    const int c = ca * nw + cw;
    if (d < best_d[c]) {
      best_d[c] = d;
      best[c] = i;
    }
  }
  for (int i : best)
    if (i >= 0) out.push_back(i);
  return out;
}

ColorHistogram ModelHistogram(const SegmentModel& model, const std::vector<int>& indices,
                              int num_bins) {
  std::vector<double> counts(num_bins, 0.0);
  for (int i : indices) {
    MONOCAP_CHECK(model.pixels[i].bin < num_bins);
    counts[model.pixels[i].bin] += 1.0;
  }
  return NormalizedHistogram(counts);
}

SegmentQuad MorphedQuad(const SegmentModel& model, const SegmentPlacement& pl,
                        const Camera& camera) {
  SegmentQuad q;
  for (int i = 0; i < 4; ++i) q[i] = MorphPoint(model.corners[i], pl, camera);
  return q;
}

ColorHistogram MorphedHistogram(const cv::Mat& frame, const std::vector<Eigen::Vector2d>& px,
                                const ColorQuantizer& quantizer, bool bilinear) {
  MONOCAP_CHECK(frame.type() == CV_8UC3);
  std::vector<double> counts(quantizer.NumBins(), 0.0);
  for (const Eigen::Vector2d& p : px) {
    int bin = quantizer.OutsideBin();
    if (bilinear) {
      const double fx = std::floor(p.x()), fy = std::floor(p.y());
      const int x = static_cast<int>(fx), y = static_cast<int>(fy);
      if (x >= 0 && y >= 0 && x + 1 < frame.cols && y + 1 < frame.rows) {
        const double ax = p.x() - fx, ay = p.y() - fy;
        const cv::Vec3b& c00 = frame.at<cv::Vec3b>(y, x);
        const cv::Vec3b& c01 = frame.at<cv::Vec3b>(y, x + 1);
        const cv::Vec3b& c10 = frame.at<cv::Vec3b>(y + 1, x);
        const cv::Vec3b& c11 = frame.at<cv::Vec3b>(y + 1, x + 1);
        uint8_t c[3];
        for (int k = 0; k < 3; ++k)
          c[k] = static_cast<uint8_t>(std::lround((1 - ay) * ((1 - ax) * c00[k] + ax * c01[k]) +
                                                  ay * ((1 - ax) * c10[k] + ax * c11[k])));
        bin = quantizer.Bin(c);
      }
    } else {
      const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
      if (x >= 0 && y >= 0 && x < frame.cols && y < frame.rows)
        bin = quantizer.Bin(frame.at<cv::Vec3b>(y, x));
    }
    counts[bin] += 1.0;
  }
  return NormalizedHistogram(counts);
}

}  // namespace monocap
