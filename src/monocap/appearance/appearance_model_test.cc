#include "monocap/appearance/appearance_model.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "monocap/tracking/stick_figure.h"
#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A figure standing parallel to the image, 640x480, f = 850 px, 3.5 m.
StickFigureSequence StandingFigure() {
  const Skeleton sk = Skeleton().WithHeightMetres(1.75);
  const Camera cam = Camera::FromFocalPx(640, 480, 850);
  SegmentAngles a{};
  a[kRightUpperArm].alpha = -20 * kDeg;  // arms a little away from the body
  a[kLeftUpperArm].alpha = 20 * kDeg;
  a[kRightThigh].alpha = -5 * kDeg;
  a[kLeftThigh].alpha = 5 * kDeg;
  return MakeStickFigureSequence({Eigen::Vector3d(0, 0.04, 3.5)}, {a}, sk, cam);
}

TEST(AppearanceColorQuantizer, ShadingKeepsChromaticBins) {
  const ColorQuantizer q;
  EXPECT_EQ(q.NumBins(), 12 * 3 + 6 + 1);
  EXPECT_EQ(q.OutsideBin(), q.NumBins() - 1);
  // A saturated red lit at 100% and 60% falls in the same hue/saturation bin.
  EXPECT_EQ(q.Bin(cv::Vec3b(20, 20, 220)), q.Bin(cv::Vec3b(12, 12, 132)));
  // Greys go to value bins, different from any chromatic bin.
  EXPECT_GE(q.Bin(cv::Vec3b(128, 128, 128)), 36);
  EXPECT_LT(q.Bin(cv::Vec3b(128, 128, 128)), q.OutsideBin());
  EXPECT_NE(q.Bin(cv::Vec3b(20, 20, 220)), q.Bin(cv::Vec3b(220, 20, 20)));
}

TEST(AppearanceBhattacharyya, Eq16) {
  const ColorHistogram a = NormalizedHistogram({1, 1, 0, 0});
  const ColorHistogram b = NormalizedHistogram({0, 0, 2, 2});
  const ColorHistogram c = NormalizedHistogram({3, 1, 0, 0});
  EXPECT_NEAR(BhattacharyyaDistance(a, a), 0.0, 1e-7);
  EXPECT_NEAR(BhattacharyyaDistance(a, b), 1.0, 1e-12);
  const double bc = std::sqrt(0.5 * 0.75) + std::sqrt(0.5 * 0.25);
  EXPECT_NEAR(BhattacharyyaDistance(a, c), std::sqrt(1 - bc), 1e-12);
  EXPECT_EQ(BhattacharyyaDistance(a, NormalizedHistogram({0, 0, 0, 0})), 1.0);
}

TEST(AppearanceInitialBody, ParallelBodyOneScale) {
  const StickFigureSequence seq = StandingFigure();
  const InitialBody body = BodyFromInit(seq.init, seq.camera);
  const double s = body.root_scale;
  const double l5 = (seq.init.joints[kRightWrist] - seq.init.joints[kRightElbow]).norm();
  EXPECT_NEAR(s, 24.0 / l5, 1e-12);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_DOUBLE_EQ(body.frame.joints[j].scale, s);
    EXPECT_NEAR(body.frame.joints[j].camera.z(), s / seq.camera.k, 1e-9);
  }
  for (int seg = 0; seg < kNumSegments; ++seg) {
    const double img = (seq.init.joints[ChildJoint(seg)] -
                        seq.init.joints[ParentJointOfSegment(seg)]).norm();
    EXPECT_NEAR(body.skeleton.Length(seg), s * img, 1e-9) << SegmentName(seg);
    EXPECT_NEAR(body.frame.angles[seg].beta, 0, 1e-9);
    EXPECT_NEAR(body.frame.angles[seg].gamma, 0, 1e-9);
  }
}

TEST(AppearanceInitialBody, RejectsWrongImageSize) {
  StickFigureSequence seq = StandingFigure();
  seq.init.width = 320;
  EXPECT_THROW(BodyFromInit(seq.init, seq.camera), InputError);
}

TEST(AppearanceModel, ZeroRotationMorphReproducesPixelsExactly) {
  const StickFigureSequence seq = StandingFigure();
  const InitialBody body = BodyFromInit(seq.init, seq.camera);
  const AppearanceModel model =
      AppearanceModel::Build(seq.frames[0], body, seq.init.widths, seq.camera);
  const SegmentRotations world = WorldRotations(body.frame.angles);
  for (int seg = 0; seg < kNumSegments; ++seg) {
    const SegmentModel& sm = model.segment(seg);
    ASSERT_GT(sm.pixels.size(), 20u) << SegmentName(seg);
    SegmentPlacement pl;
    pl.world_rotation = world[seg];
    pl.parent = body.frame.joints[ParentJointOfSegment(seg)].camera;
    const std::vector<Eigen::Vector2d> px = MorphSegment(sm, pl, seq.camera);
    ASSERT_EQ(px.size(), sm.pixels.size());
    // Every model pixel lands on itself: its colour is the frame's there.
    double max_offset = 0;
    for (size_t i = 0; i < px.size(); ++i) {
      const int x = static_cast<int>(std::lround(px[i].x()));
      const int y = static_cast<int>(std::lround(px[i].y()));
      max_offset = std::max(max_offset, (px[i] - Eigen::Vector2d(x, y)).norm());
      ASSERT_TRUE(x >= 0 && y >= 0 && x < 640 && y < 480);
      EXPECT_EQ(seq.frames[0].at<cv::Vec3b>(y, x), sm.pixels[i].bgr) << SegmentName(seg);
    }
    EXPECT_LT(max_offset, 1e-4) << SegmentName(seg);  // on pixel centres (float local coords)
    const ColorHistogram h2 = MorphedHistogram(seq.frames[0], px, model.quantizer());
    EXPECT_NEAR(BhattacharyyaDistance(sm.reference, h2), 0.0, 1e-6) << SegmentName(seg);
    // The quad's corners are the rectangle's.
    const SegmentQuad q = MorphedQuad(sm, pl, seq.camera);
    const Eigen::Vector2d a = body.frame.joints[ParentJointOfSegment(seg)].image;
    EXPECT_NEAR(((q[0] + q[1]) / 2 - a).norm(), 0, 1e-4);
    EXPECT_NEAR((q[0] - q[1]).norm(), sm.width_px, 1e-4);
  }
}

TEST(AppearanceModel, LocalCoordinatesAreScaledImageOffsets) {
  // §4.2: a pixel's local coordinates are (s x, s y, 0).
  const StickFigureSequence seq = StandingFigure();
  const InitialBody body = BodyFromInit(seq.init, seq.camera);
  const AppearanceModel model =
      AppearanceModel::Build(seq.frames[0], body, seq.init.widths, seq.camera);
  const SegmentRotations world = WorldRotations(body.frame.angles);
  const int seg = kLeftLowerArm;
  const SegmentModel& sm = model.segment(seg);
  const Eigen::Vector2d a = body.frame.joints[ParentJointOfSegment(seg)].image;
  for (size_t i = 0; i < sm.pixels.size(); i += 7) {
    const Eigen::Vector3d scene = world[seg] * Eigen::Vector3d(sm.pixels[i].x, sm.pixels[i].y, 0);
    const Eigen::Vector2d px = scene.head<2>() / body.root_scale + a;
    EXPECT_NEAR(scene.z(), 0, 1e-5);
    // The pixel centre is an integer position.
    EXPECT_NEAR(px.x(), std::round(px.x()), 1e-3);
    EXPECT_NEAR(px.y(), std::round(px.y()), 1e-3);
  }
}

TEST(AppearanceModel, InPlaneRotationRotatesTheRegion) {
  const StickFigureSequence seq = StandingFigure();
  const InitialBody body = BodyFromInit(seq.init, seq.camera);
  const AppearanceModel model =
      AppearanceModel::Build(seq.frames[0], body, seq.init.widths, seq.camera);
  SegmentAngles angles = body.frame.angles;
  const SegmentRotations w0 = WorldRotations(angles);
  angles[kRightLowerArm].alpha += 90 * kDeg;
  const SegmentRotations w1 = WorldRotations(angles);
  const SegmentModel& sm = model.segment(kRightLowerArm);
  SegmentPlacement p0, p1;
  p0.world_rotation = w0[kRightLowerArm];
  p1.world_rotation = w1[kRightLowerArm];
  p0.parent = p1.parent = body.frame.joints[kRightElbow].camera;
  const Eigen::Vector2d elbow = body.frame.joints[kRightElbow].image;
  const auto a = MorphSegment(sm, p0, seq.camera), b = MorphSegment(sm, p1, seq.camera);
  for (size_t i = 0; i < a.size(); i += 5) {
    const Eigen::Vector2d da = a[i] - elbow, db = b[i] - elbow;
    // Base Z points at the camera: +alpha turns counter-clockwise as seen
    // by the camera, i.e. (x, y) -> (y, -x) in image axes (y down).
    EXPECT_NEAR(db.x(), da.y(), 1e-6);
    EXPECT_NEAR(db.y(), -da.x(), 1e-6);
  }
}

TEST(AppearanceModel, SpreadSamplesCoverTheRectangle) {
  const StickFigureSequence seq = StandingFigure();
  const InitialBody body = BodyFromInit(seq.init, seq.camera);
  const AppearanceModel model =
      AppearanceModel::Build(seq.frames[0], body, seq.init.widths, seq.camera);
  for (int seg = 0; seg < kNumSegments; ++seg) {
    const SegmentModel& sm = model.segment(seg);
    const std::vector<int> idx = SpreadSamples(sm, 64);
    EXPECT_GE(idx.size(), 40u) << SegmentName(seg);
    EXPECT_LE(idx.size(), 110u) << SegmentName(seg);
    // Spread: samples near both ends and both sides.
    float amin = 1e9, amax = -1e9, cmin = 1e9, cmax = -1e9;
    for (int i : idx) {
      amin = std::min(amin, sm.pixels[i].along);
      amax = std::max(amax, sm.pixels[i].along);
      cmin = std::min(cmin, sm.pixels[i].across);
      cmax = std::max(cmax, sm.pixels[i].across);
    }
    EXPECT_LT(amin, 0.2 * sm.length_px) << SegmentName(seg);
    EXPECT_GT(amax, 0.8 * sm.length_px) << SegmentName(seg);
    EXPECT_LT(cmin, -0.25 * sm.width_px) << SegmentName(seg);
    EXPECT_GT(cmax, 0.25 * sm.width_px) << SegmentName(seg);
    EXPECT_EQ(SpreadSamples(sm, 0).size(), sm.pixels.size());
    // A subset's own histogram against the full one: close but not equal.
    const ColorHistogram h = ModelHistogram(sm, idx, model.quantizer().NumBins());
    EXPECT_LT(BhattacharyyaDistance(h, sm.reference), 0.3) << SegmentName(seg);
  }
}

TEST(AppearanceModel, LeafExtensionLengthensLeaves) {
  const StickFigureSequence seq = StandingFigure();
  const InitialBody body = BodyFromInit(seq.init, seq.camera);
  AppearanceModelOptions o;
  o.hand_extension = 0.25;
  const AppearanceModel plain =
      AppearanceModel::Build(seq.frames[0], body, seq.init.widths, seq.camera);
  const AppearanceModel ext =
      AppearanceModel::Build(seq.frames[0], body, seq.init.widths, seq.camera, o);
  EXPECT_NEAR(static_cast<double>(ext.segment(kLeftLowerArm).pixels.size()) /
                  plain.segment(kLeftLowerArm).pixels.size(),
              1.25, 0.06);
  EXPECT_EQ(ext.segment(kLeftUpperArm).pixels.size(), plain.segment(kLeftUpperArm).pixels.size());
}

// The limbs' and neck's widths measured from the frame, on a figure drawn
// with widths of its own (factors of the default proportions): a pair that
// agrees (lower arms 1.2) gives its widths; a pair that differs by up to
// 0.3 (thighs 1.0 / 1.2) the mean of its ratios; one that differs by more
// (upper arms 0.8 / 1.25) the side nearer the default for both; one beyond
// 1.4 (shins 1.6) is refused; the torso, clavicles and hips are left to the
// defaults.
TEST(AppearanceWidths, MeasuredFromTheFrameWithinAPixelOrTwo) {
  const StickFigureSequence seq = StandingFigure();
  const std::array<Eigen::Vector2d, kNumJoints>& px = seq.truth[0];
  StickFigureStyle style = StickFigureStyle::Default();
  std::array<double, kNumSegments> factor;
  factor.fill(1.0);
  factor[kRightLowerArm] = factor[kLeftLowerArm] = 1.2;
  factor[kRightThigh] = 1.0;
  factor[kLeftThigh] = 1.2;
  factor[kRightUpperArm] = 0.8;
  factor[kLeftUpperArm] = 1.25;
  factor[kRightLeg] = factor[kLeftLeg] = 1.6;
  factor[kNeck] = 1.15;
  std::array<double, kNumSegments> default_px;
  for (int s = 0; s < kNumSegments; ++s) {
    default_px[s] =
        DefaultWidthFractions()[s] * (px[ChildJoint(s)] - px[ParentJointOfSegment(s)]).norm();
    style.width_px[s] = factor[s] * default_px[s];
  }
  cv::Mat img = StickFigureBackground(640, 480);
  DrawStickFigure(img, px, style);
  const auto w = EstimateSegmentWidths(img, px);
  std::array<std::optional<double>, kNumSegments> expected;
  for (int s : {kRightLowerArm, kLeftLowerArm, kNeck}) expected[s] = style.width_px[s];
  for (int s : {kRightThigh, kLeftThigh}) expected[s] = 1.1 * default_px[s];
  for (int s : {kRightUpperArm, kLeftUpperArm}) expected[s] = 0.8 * default_px[s];
  for (int s = 0; s < kNumSegments; ++s) {
    ASSERT_EQ(w[s].has_value(), expected[s].has_value()) << SegmentName(s);
    // Half-widths are whole pixels: the widths come in steps of 2 px.
    if (w[s]) EXPECT_NEAR(*w[s], *expected[s], 2.0) << SegmentName(s);
  }
  // Used for the widths an initialisation leaves out, only when asked.
  const InitialBody body = BodyFromInit(seq.init, seq.camera);
  std::array<std::optional<double>, kNumSegments> none;
  AppearanceModelOptions o;
  const AppearanceModel plain = AppearanceModel::Build(img, body, none, seq.camera, o);
  o.estimate_missing_widths = true;
  const AppearanceModel measured = AppearanceModel::Build(img, body, none, seq.camera, o);
  none[kLeftThigh] = 11.0;
  const AppearanceModel given = AppearanceModel::Build(img, body, none, seq.camera, o);
  EXPECT_NEAR(plain.segment(kLeftThigh).width_px,
              DefaultWidthFractions()[kLeftThigh] * plain.segment(kLeftThigh).length_px, 1e-9);
  EXPECT_DOUBLE_EQ(measured.segment(kLeftThigh).width_px, *w[kLeftThigh]);
  EXPECT_DOUBLE_EQ(given.segment(kLeftThigh).width_px, 11.0);
  EXPECT_DOUBLE_EQ(measured.segment(kLowerTorso).width_px, plain.segment(kLowerTorso).width_px);
}

}  // namespace
}  // namespace monocap
