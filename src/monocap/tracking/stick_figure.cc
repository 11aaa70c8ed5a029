#include "monocap/tracking/stick_figure.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <opencv2/imgproc.hpp>

#include "monocap/appearance/appearance_model.h"
#include "monocap/util/error.h"

namespace monocap {

StickFigureStyle StickFigureStyle::Default() {
  StickFigureStyle s;
  const std::array<cv::Vec3b, kNumSegments> c = {
      cv::Vec3b(40, 160, 40),   // lower torso: green
      cv::Vec3b(40, 120, 200),  // upper torso: orange
      cv::Vec3b(200, 80, 80),   // right clavicle: blue
      cv::Vec3b(30, 30, 200),   // right upper arm: red
      cv::Vec3b(200, 200, 40),  // right lower arm: cyan
      cv::Vec3b(180, 60, 160),  // left clavicle: purple
      cv::Vec3b(40, 200, 200),  // left upper arm: yellow
      cv::Vec3b(200, 40, 200),  // left lower arm: magenta
      cv::Vec3b(120, 60, 30),   // right hip
      cv::Vec3b(160, 40, 40),   // right thigh
      cv::Vec3b(60, 180, 120),  // right leg
      cv::Vec3b(30, 90, 150),   // left hip
      cv::Vec3b(40, 60, 150),   // left thigh
      cv::Vec3b(150, 150, 30),  // left leg
      cv::Vec3b(120, 170, 230), // neck / head: skin
  };
  s.colour = c;
  return s;
}

cv::Mat StickFigureBackground(int width, int height, unsigned seed) {
  std::mt19937 rng(seed);
  cv::Mat noise(height / 8 + 2, width / 8 + 2, CV_8UC3);
  std::uniform_int_distribution<int> u(70, 190);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x)
      for (int c = 2; c >= 0; --c)  // a fixed order (GCC's of the former
        noise.at<cv::Vec3b>(y, x)[c] = static_cast<uint8_t>(u(rng));  // constructor call)
  cv::Mat bg;
  cv::resize(noise, bg, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(bg, bg, cv::Size(0, 0), 2.0);
  // Greyish: pull toward the mean so the figure's colours stand out.
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      cv::Vec3b& p = bg.at<cv::Vec3b>(y, x);
      const int m = (p[0] + p[1] + p[2]) / 3;
      for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>((p[k] + 2 * m) / 3);
    }
  return bg;
}

void DrawStickFigure(cv::Mat& image, const std::array<Eigen::Vector2d, kNumJoints>& joints,
                     const StickFigureStyle& style) {
  MONOCAP_CHECK(image.type() == CV_8UC3);
  static const int order[kNumSegments] = {kLowerTorso,  kUpperTorso,      kRightHipSegment,
                                          kLeftHipSegment, kRightThigh,   kRightLeg,
                                          kLeftThigh,   kLeftLeg,         kNeck,
                                          kRightClavicle, kLeftClavicle,  kRightUpperArm,
                                          kRightLowerArm, kLeftUpperArm,  kLeftLowerArm};
  // Hands and feet: rectangles continuing the lower arms and legs.
  struct Part {
    int seg;
    Eigen::Vector2d a, b;
    double w;
    cv::Vec3b colour;
  };
  std::vector<Part> parts;
  for (int seg : order) {
    const Eigen::Vector2d a = joints[ParentJointOfSegment(seg)], b = joints[ChildJoint(seg)];
    parts.push_back({seg, a, b, style.width_px[seg], style.colour[seg]});
    const bool arm = seg == kRightLowerArm || seg == kLeftLowerArm;
    const bool leg = seg == kRightLeg || seg == kLeftLeg;
    if (arm || leg) {
      const double f = arm ? style.hand_length : style.foot_length;
      parts.push_back({seg, b, b + f * (b - a), style.width_px[seg] * (arm ? 0.9 : 1.1),
                       arm ? style.hand_colour : style.foot_colour});
    }
  }
  for (const Part& part : parts) {
    const Eigen::Vector2d a = part.a, b = part.b;
    const double len = (b - a).norm();
    const double w = part.w;
    if (!(len > 1e-6) || !(w > 0)) continue;
    const Eigen::Vector2d e = (b - a) / len, n(-e.y(), e.x());
    const Eigen::Vector2d c[4] = {a + 0.5 * w * n, a - 0.5 * w * n, b - 0.5 * w * n,
                                  b + 0.5 * w * n};
    double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
    for (const auto& p : c) {
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
    const int ix0 = std::max(0, static_cast<int>(std::floor(x0)));
    const int ix1 = std::min(image.cols - 1, static_cast<int>(std::ceil(x1)));
    const int iy0 = std::max(0, static_cast<int>(std::floor(y0)));
    const int iy1 = std::min(image.rows - 1, static_cast<int>(std::ceil(y1)));
    const cv::Vec3b base = part.colour;
    for (int y = iy0; y <= iy1; ++y)
      for (int x = ix0; x <= ix1; ++x) {
        const Eigen::Vector2d q(x, y);
        const double al = (q - a).dot(e), ac = (q - a).dot(n);
        if (al < 0 || al > len || std::abs(ac) > 0.5 * w) continue;
        // Texture in the segment's own coordinates: bands along it and a
        // stripe across, so it foreshortens with the segment.
        const double t = al / len, r = ac / w + 0.5;
        const double tex = std::sin(2 * std::numbers::pi * style.texture_bands * t) *
                               (0.6 + 0.4 * std::cos(2 * std::numbers::pi * r)) +
                           (r > 0.35 && r < 0.65 && t > 0.2 && t < 0.8 ? 0.4 : 0.0);
        const double g = 1.0 + style.texture_contrast * tex;
        cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k)
          p[k] = static_cast<uint8_t>(std::clamp(base[k] * g, 0.0, 255.0));
      }
  }
}

StickFigureSequence MakeStickFigureSequence(const std::vector<Eigen::Vector3d>& pelvis,
                                            const std::vector<SegmentAngles>& angles,
                                            const Skeleton& skeleton, const Camera& camera,
                                            StickFigureStyle style, unsigned background_seed) {
  MONOCAP_CHECK(pelvis.size() == angles.size() && !pelvis.empty());
  StickFigureSequence seq;
  seq.camera = camera;
  seq.skeleton = skeleton;
  const cv::Mat bg = StickFigureBackground(camera.width, camera.height, background_seed);
  for (size_t f = 0; f < pelvis.size(); ++f) {
    const JointPositions J = ForwardKinematics(pelvis[f], angles[f], skeleton);
    std::array<Eigen::Vector2d, kNumJoints> px;
    for (int j = 0; j < kNumJoints; ++j) px[j] = camera.Project(J[j]);
    if (f == 0) {
      for (int s = 0; s < kNumSegments; ++s) {
        const double len = (px[ChildJoint(s)] - px[ParentJointOfSegment(s)]).norm();
        // The figure's parts are as wide as the appearance model's default
        // rectangles, a little wider (the model stays inside).
        style.width_px[s] = std::max(4.0, 1.15 * DefaultWidthFractions()[s] * len);
        seq.init.widths[s] = 0.9 * style.width_px[s];
      }
      seq.init.width = camera.width;
      seq.init.height = camera.height;
      seq.init.frame = 0;
      seq.init.joints = px;
    }
    cv::Mat img = bg.clone();
    DrawStickFigure(img, px, style);
    seq.frames.push_back(img);
    seq.truth.push_back(px);
  }
  return seq;
}

SegmentAngles StickFigureBasePose() {
  constexpr double kDeg = std::numbers::pi / 180.0;
  SegmentAngles a{};
  a[kRightUpperArm].alpha = -25 * kDeg;
  a[kLeftUpperArm].alpha = 25 * kDeg;
  a[kRightThigh].alpha = -6 * kDeg;
  a[kLeftThigh].alpha = 6 * kDeg;
  return a;
}

}  // namespace monocap
