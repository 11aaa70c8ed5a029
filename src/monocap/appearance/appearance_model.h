// The appearance model of the performer (paper §3.2, §4.2), its morphing
// under a candidate pose (§5.2), and the colour histograms compared by the
// Bhattacharyya distance (§5.3, Eq. 16). docs/tracking.md explains every
// choice.
//
// Conventions:
// - Pixels: top-left origin, x right, y down; pixel (x, y) of a cv::Mat has
//   its centre at the integer coordinates (x, y). Images are 8-bit BGR.
// - Camera and scale factors as camera.h (centred u, v; s = k Z); segment
//   frames and world rotations (camera_from_segment) as kinematics.h.
// - One rectangle per segment (15): its middle line is the segment, its
//   joints are the middle points of its short edges (Fig. 5). A leaf segment
//   (lower arms, legs, neck) may be extended beyond its end joint by a
//   fraction of its length, to cover the hand, foot or head.
// - Besides its pixels, each segment has "surround" points: two lines
//   parallel to its long sides just outside it (flanks) and, for leaf
//   segments, a band beyond its far end. They carry no colour; matching
//   compares what the frame shows there with the segment's histogram (the
//   combined matcher's contrast term, tracker.h).
// - Every pixel inside a rectangle on the first frame keeps its colour and
//   its local coordinates (x_l, y_l, 0) in the segment's frame at the first
//   frame: the point where the pixel's ray meets the rectangle's plane (the
//   segment frame's z = 0 plane through the parent joint), rotated into the
//   segment's frame. For the paper's initial pose (the body parallel to the
//   image, every joint at the root's scale s, §4.1) this is exactly
//   (s x, s y, 0) of §4.2, with (x, y) the pixel's image offset from the
//   parent joint expressed along the segment's axes.
// - Morphing (Eq. 14-15): for a candidate world rotation R and parent joint
//   position P (camera axes), a model pixel goes to P + R (x_l, y_l, 0); its
//   scale is s_parent + k z_r (perspective: k times its depth) or the root's
//   s (scaled orthographic, §6.4); its image position is (x/s, y/s) plus the
//   principal point.
// - Colour histograms: a fixed quantisation of BGR (ColorQuantizer) into
//   hue x saturation bins for chromatic pixels and value bins for
//   achromatic ones, plus one bin for samples that fall outside the image.
//   Histograms are normalised before Eq. 16: d = sqrt(1 - sum sqrt(H1 H2)).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "monocap/camera/camera.h"
#include "monocap/io/init_io.h"
#include "monocap/kinematics/kinematics.h"
#include "monocap/lifting/lifter.h"
#include "monocap/render/overlay.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap {

// ---------------------------------------------------------------------------
// Colour quantisation and histograms.

struct ColorBinningOptions {
  // Chromatic pixels (saturation >= min_saturation and value >=
  // min_value): hue_bins x saturation_bins bins; the others (greys, black,
  // white): value_bins bins of brightness. Hue and saturation do not change
  // when a surface is lit more or less brightly, so most shading on coloured
  // clothes stays in its bin (docs/tracking.md).
  int hue_bins = 12;
  int saturation_bins = 3;
  int value_bins = 6;
  double min_saturation = 0.18;  // HSV saturation in [0, 1]
  double min_value = 0.12;       // HSV value in [0, 1]
  std::string Check() const;
};

// Maps a BGR colour to its histogram bin through a 32768-entry table (5 bits
// per channel), so binning a sample costs one memory read.
class ColorQuantizer {
 public:
  explicit ColorQuantizer(const ColorBinningOptions& options = {});
  // Colour bins plus the "outside the image" bin (the last one).
  int NumBins() const { return num_bins_; }
  int OutsideBin() const { return num_bins_ - 1; }
  int Bin(const uint8_t* bgr) const {
    return lut_[((bgr[0] >> 3) << 10) | ((bgr[1] >> 3) << 5) | (bgr[2] >> 3)];
  }
  int Bin(const cv::Vec3b& bgr) const { return Bin(&bgr[0]); }
  const uint8_t* Table() const { return lut_.data(); }
  const ColorBinningOptions& options() const { return options_; }

 private:
  ColorBinningOptions options_;
  int num_bins_ = 0;
  std::vector<uint8_t> lut_;
};

// A normalised colour histogram (sums to 1, or all zero when empty).
struct ColorHistogram {
  std::vector<double> p;
};

// Normalises counts into a histogram.
ColorHistogram NormalizedHistogram(const std::vector<double>& counts);
// Eq. 16 with both histograms normalised: sqrt(1 - sum sqrt(H1 H2)), in
// [0, 1]; 1 when either histogram is empty.
double BhattacharyyaDistance(const ColorHistogram& h1, const ColorHistogram& h2);

// ---------------------------------------------------------------------------
// The initial body: the marked first frame lifted to 3D (§4.1).

struct InitialBodyOptions {
  // Segment lengths. Unset: the paper's §4.1 — the body is parallel to the
  // image, every joint has the root's scale s = L_ref / |ref'| (Table 2's
  // length of `reference_segment`), and L_i = s |L_i'|. Set (a skeleton
  // file): these lengths, the root's scale from all segments' least squares
  // fit, and each joint's depth by Eq. 5 taking the root of smaller |dz|
  // (the segment closest to parallel with the image).
  std::optional<Skeleton> skeleton;
  int reference_segment = kRightLowerArm;
  // Average left and right lengths (§4.1 variant; only without a skeleton).
  bool symmetric = false;
  // The performer's standing height: the lengths estimated from the marked
  // frame scaled to it (Skeleton::WithHeightMetres), so the 3D comes out in
  // metres (only without a skeleton; scale a skeleton file itself).
  std::optional<double> height_m;
  std::string Check() const;
};

struct InitialBody {
  Skeleton skeleton;
  LiftedFrame frame;  // 3D of the marked frame (index = init.frame)
  double root_scale = 0.0;
};

// InputError naming the file/joint when marks are missing or coincide.
InitialBody BodyFromInit(const InitFile& init, const Camera& camera,
                         const InitialBodyOptions& options = {});

// ---------------------------------------------------------------------------
// The appearance model.

// Default rectangle width of each segment as a fraction of the segment's
// image length on the first frame, when INIT.json gives none. From adult
// anthropometry (widths of the body part across the segment, taken a little
// narrower than the part so that the rectangle stays on the body):
//   lower torso 1.30 (hip width ~26 over pelvis-chest 20), upper torso 0.85
//   (chest ~29 over 34), clavicles 0.45 (shoulder depth ~9.5 over 21), upper
//   arms 0.40 (~8.5 over 21), lower arms 0.28 (~6.7 over 24), hips 1.0
//   (~10 over 10), thighs 0.42 (~12.6 over 30), legs 0.26 (~9.4 over 36),
//   neck (neck base to head) 0.60 (~12 over 20).
const std::array<double, kNumSegments>& DefaultWidthFractions();

// Widths of the limbs (upper and lower arms, thighs, legs) and the neck
// measured on a frame from the joints marked on it, pixels; the torso,
// clavicles and hips are left unset (their rectangles are not bounded by
// the body's outline across them). For each, the frame's colour is averaged
// along the middle half of the segment at each signed distance across it,
// and the half-width is where both sides' colour changes most together
// (the outline, the joints marked on the middle line), searched within
// 0.25-0.8 of the segment's default width (DefaultWidthFractions), at
// distances where at least half the segment's pixels are inside the frame.
// An estimate outside 0.7-1.4 of the default is refused (left unset); a
// left-right pair takes the mean of its two ratios to their defaults, or the
// one nearer its default when they differ by more than 0.3 (each side its
// own on a tie). `joints` are inside `frame` (an 8-bit BGR image); a segment
// shorter than a pixel is left unset.
std::array<std::optional<double>, kNumSegments> EstimateSegmentWidths(
    const cv::Mat& frame, const std::array<Eigen::Vector2d, kNumJoints>& joints);

struct AppearanceModelOptions {
  ColorBinningOptions binning;
  // Widths the initialisation leaves out: measured on the first frame
  // (EstimateSegmentWidths) where it can, else DefaultWidthFractions.
  bool estimate_missing_widths = false;
  // Leaf segments extend this fraction of their image length beyond the end
  // joint (0: the paper's rectangles): lower arms (the hand), legs (the
  // foot), neck (the head).
  double hand_extension = 0.0;
  double foot_extension = 0.0;
  double head_extension = 0.0;
  // Surround points: flanks at flank_offset x the width beyond each long
  // side (at least 2 px), flank_points per side; for leaf segments an end
  // band of end_points points across, end_offset x the width beyond the
  // (extended) end.
  double flank_offset = 0.3;
  int flank_points = 12;
  double end_offset = 0.3;
  int end_points = 5;
  // Segments whose width gets multiplied by this factor (1: as given).
  double width_scale = 1.0;
  std::string Check() const;
};

// One pixel of the model.
struct ModelPixel {
  float x = 0, y = 0;  // local coordinates (z = 0) in the segment's frame, skeleton units
  cv::Vec3b bgr;       // colour on the first frame
  uint8_t bin = 0;     // its histogram bin
  float grey = 0;      // (B + G + R) / 3
  // Position in the rectangle on the first frame, pixels: along the segment
  // from the parent joint, and across it from the middle line.
  float along = 0, across = 0;
};

struct SegmentModel {
  int segment = 0;
  double width_px = 0.0;    // rectangle width on the first frame
  // The width EstimateSegmentWidths measured for it (estimate_missing_widths,
  // before width_scale); unset when given or the default.
  std::optional<double> measured_width_px;
  double length_px = 0.0;   // segment's image length on the first frame
  double extension_px = 0.0;  // beyond the end joint (leaf segments)
  std::vector<ModelPixel> pixels;   // every pixel inside the rectangle
  ColorHistogram reference;         // H1: the histogram of all pixels
  std::array<Eigen::Vector2f, 4> corners;  // the rectangle in local coordinates
  std::vector<Eigen::Vector2f> surround;   // flanks and end band, local coordinates
};

// A subset of about `budget` model pixels spread evenly over the rectangle
// (one per cell of a square lattice, the pixel nearest the cell's centre),
// as indices into `pixels`; all of them when budget is 0 or exceeds their
// number. Fast matching uses such subsets (tracker.h).
std::vector<int> SpreadSamples(const SegmentModel& model, int budget);
// The normalised histogram of some model pixels (H1 of a subset: the
// subset then matches itself on the first frame with d = 0).
ColorHistogram ModelHistogram(const SegmentModel& model, const std::vector<int>& indices,
                              int num_bins);

class AppearanceModel {
 public:
  // Builds the 15 rectangles on the first frame. `body` is that frame lifted
  // to 3D (BodyFromInit); `widths` the rectangle widths in pixels (missing:
  // DefaultWidthFractions). InputError when the image size differs from the
  // camera's or a rectangle has no pixel inside the image.
  static AppearanceModel Build(const cv::Mat& first_frame, const InitialBody& body,
                               const std::array<std::optional<double>, kNumSegments>& widths,
                               const Camera& camera, const AppearanceModelOptions& options = {});

  const SegmentModel& segment(int s) const { return segments_[s]; }
  const ColorQuantizer& quantizer() const { return quantizer_; }
  const AppearanceModelOptions& options() const { return options_; }
  const Camera& camera() const { return camera_; }

 private:
  AppearanceModelOptions options_;
  ColorQuantizer quantizer_;
  Camera camera_;
  std::array<SegmentModel, kNumSegments> segments_;
};

// How a candidate pose places a segment (Eq. 14-15).
struct SegmentPlacement {
  Eigen::Matrix3d world_rotation = Eigen::Matrix3d::Identity();  // camera_from_segment
  Eigen::Vector3d parent = Eigen::Vector3d::Zero();  // parent joint, camera axes
  // Scaled orthographic (§6.4): every pixel takes `root_scale`.
  bool orthographic = false;
  double root_scale = 0.0;
};

// Image position (pixels) of a point given in a segment's local frame.
Eigen::Vector2d MorphPoint(const Eigen::Vector2f& local, const SegmentPlacement& placement,
                           const Camera& camera);

// The morphed region of a segment (§5.2): the image position of each of its
// model pixels (all of them, or those listed in `indices`).
std::vector<Eigen::Vector2d> MorphSegment(const SegmentModel& model,
                                          const SegmentPlacement& placement,
                                          const Camera& camera);
std::vector<Eigen::Vector2d> MorphSegment(const SegmentModel& model,
                                          const SegmentPlacement& placement, const Camera& camera,
                                          const std::vector<int>& indices);

// The rectangle's four corners morphed, for the overlay.
SegmentQuad MorphedQuad(const SegmentModel& model, const SegmentPlacement& placement,
                        const Camera& camera);

// H2 (§5.3): the colour histogram of `frame` sampled at the morphed pixel
// positions (nearest pixel, or bilinear colour); samples outside the image go
// to the outside bin.
ColorHistogram MorphedHistogram(const cv::Mat& frame, const std::vector<Eigen::Vector2d>& px,
                                const ColorQuantizer& quantizer, bool bilinear = false);

}  // namespace monocap
