// The procedural room: every pixel's ray meets the floor, the back wall or
// the ceiling; each surface is painted in its own metric coordinates, so
// the pattern has the perspective of the virtual camera.
//
// Colours are kept low in saturation (greys, a muted sage, a grey-washed
// wood floor) apart from two small framed pictures, so that the body's
// clothes (red shirt, blue denim, skin) stand out in colour histograms as
// they would against a typical indoor background.
#include "monocap/render/background.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Geometry>

#include "monocap/render/procedural.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

using Eigen::Vector3d;
using procedural::Bands;
using procedural::Fbm;
using procedural::Hash01;
using procedural::Mix;
using procedural::SmoothStep;
using procedural::ValueNoise;

struct Bgr {
  float b, g, r;
};
Bgr Scale(const Bgr& c, float k) { return {c.b * k, c.g * k, c.r * k}; }
Bgr MixBgr(const Bgr& x, const Bgr& y, float t) {
  return {Mix(x.b, y.b, t), Mix(x.g, y.g, t), Mix(x.r, y.r, t)};
}

constexpr float kSkirting = 0.12f;   // metres above the floor
constexpr float kDado = 0.92f;
constexpr float kDadoTop = 0.97f;
constexpr float kCeiling = 2.7f;

struct Picture {
  float u, h, half_w, half_h;  // centre and half sizes on the wall, metres
  Bgr sky, ground, sun;
};

struct Scene {
  uint32_t seed;
  Picture pictures[2];
};

Scene MakeScene(unsigned seed) {
  Scene s;
  s.seed = seed;
  for (int i = 0; i < 2; ++i) {
    const float side = i == 0 ? -1.0f : 1.0f;
    Picture& p = s.pictures[i];
    p.u = side * (1.15f + 0.6f * Hash01(i, 1, seed));
    p.h = 1.55f + 0.25f * Hash01(i, 2, seed);
    p.half_w = 0.28f + 0.12f * Hash01(i, 3, seed);
    p.half_h = 0.20f + 0.08f * Hash01(i, 4, seed);
    const float hue = Hash01(i, 5, seed);
    p.sky = {0.80f - 0.2f * hue, 0.62f + 0.1f * hue, 0.40f + 0.3f * hue};
    p.ground = {0.20f + 0.1f * hue, 0.42f - 0.1f * hue, 0.30f + 0.25f * hue};
    p.sun = {0.45f, 0.80f, 0.95f};
  }
  return s;
}

// The wall at (u along the wall, metres; h above the floor, metres).
Bgr Wall(const Scene& scene, float u, float h) {
  const uint32_t seed = scene.seed;
  const float blotch = 0.95f + 0.07f * Fbm(u * 0.9f, h * 0.9f, seed + 3u, 3);
  // Light from the upper left: brighter there.
  const float du = u + 1.2f, dh = h - 2.4f;
  const float light = 0.86f + 0.18f * std::exp(-(du * du + dh * dh) / 6.0f);
  Bgr c;
  if (h < kSkirting) {
    c = {0.84f, 0.85f, 0.85f};
    if (h > kSkirting - 0.012f) c = Scale(c, 0.78f);               // top moulding
    if (h < 0.01f) c = Scale(c, 0.55f + 45.0f * h);                  // shadow at the floor
    c = Scale(c, 0.97f + 0.03f * ValueNoise(u * 40.0f, h * 40.0f, seed + 5u));
  } else if (h < kDado) {
    // Sage wainscot panels, 0.6 m wide, with bevelled insets.
    c = {0.46f, 0.57f, 0.52f};
    const float pu = u / 0.6f - std::floor(u / 0.6f);
    const float x = pu * 0.6f;                                      // 0..0.6 in the panel
    const float y = h - kSkirting;                                  // 0..0.8
    const float top = kDado - kSkirting;
    const float m = 0.07f;
    const bool inside = x > m && x < 0.6f - m && y > m && y < top - m;
    const float edge = std::min({std::abs(x - m), std::abs(x - (0.6f - m)), std::abs(y - m),
                                 std::abs(y - (top - m))});
    if (inside) c = Scale(c, 0.96f);
    if (edge < 0.01f) {
      // Bevel: lit from above-left, so the top and left edges are light.
      const bool lit = (std::abs(y - (top - m)) < 0.01f) || (std::abs(x - m) < 0.01f);
      c = Scale(c, lit ? 1.12f : 0.80f);
    }
    if (x < 0.006f || x > 0.594f) c = Scale(c, 0.75f);             // the groove between panels
    c = Scale(c, 0.97f + 0.05f * ValueNoise(u * 25.0f, h * 25.0f, seed + 7u));
  } else if (h < kDadoTop) {
    c = {0.86f, 0.87f, 0.86f};
    const float y = (h - kDado) / (kDadoTop - kDado);
    c = Scale(c, 0.85f + 0.2f * std::sin(y * 3.14159f));
    if (y < 0.1f) c = Scale(c, 0.7f);
  } else if (h < kCeiling) {
    // Wallpaper: warm grey stripes with a faint diamond motif.
    c = {0.70f, 0.75f, 0.78f};
    const float stripe = Bands(u, 0.20f, 0.0f, 0.05f, 0.004f);
    c = Scale(c, 1.0f + 0.05f * stripe);
    const float mu = u / 0.20f - std::floor(u / 0.20f) - 0.5f;
    const float mh = h / 0.24f - std::floor(h / 0.24f) - 0.5f;
    if (std::abs(mu) + std::abs(mh) < 0.16f) c = Scale(c, 0.90f);
    c = Scale(c, 0.97f + 0.04f * ValueNoise(u * 60.0f, h * 60.0f, seed + 9u));
    for (const Picture& p : scene.pictures) {
      const float dx = std::abs(u - p.u), dy = std::abs(h - p.h);
      const float frame = 0.045f;
      if (dx < p.half_w + frame && dy < p.half_h + frame) {
        if (dx > p.half_w || dy > p.half_h) {
          c = {0.10f, 0.16f, 0.24f};                                 // dark wood frame
          c = Scale(c, 0.85f + 0.3f * ValueNoise(u * 80.0f, h * 8.0f, seed + 11u));
        } else {
          // A small landscape: sky, sun, hills.
          const float x = (u - p.u) / p.half_w, y = (h - p.h) / p.half_h;  // -1..1
          const float hill = -0.2f + 0.35f * (Fbm(x * 2.0f + p.u, 0.5f, seed + 13u, 3) - 0.5f);
          if (y < hill) {
            c = Scale(p.ground, 0.8f + 0.4f * Fbm(x * 6.0f, y * 6.0f, seed + 15u, 2));
          } else {
            c = MixBgr(p.sky, Bgr{0.95f, 0.93f, 0.90f}, 0.5f * (1.0f - y));
            const float sx = x - 0.45f, sy = y - 0.45f;
            if (sx * sx + sy * sy < 0.03f) c = p.sun;
          }
        }
      } else if (dx < p.half_w + frame + 0.02f && h < p.h - p.half_h && h > p.h - p.half_h - frame - 0.03f) {
        c = Scale(c, 0.85f);                                         // the frame's shadow
      }
    }
  } else {
    c = {0.88f, 0.89f, 0.90f};
  }
  return Scale(c, blotch * light);
}

// The floor at (x across, z away from the camera), metres.
Bgr Floor(const Scene& scene, float x, float z, float dist_to_wall) {
  const uint32_t seed = scene.seed;
  constexpr float kPlankWidth = 0.15f, kPlankLength = 1.35f;
  const float fi = std::floor(x / kPlankWidth);
  const int i = static_cast<int>(fi);
  const float offset = Hash01(i, 17, seed) * kPlankLength;
  const float fj = std::floor((z + offset) / kPlankLength);
  const int j = static_cast<int>(fj);
  const float tone = 0.82f + 0.30f * Hash01(i, j, seed + 19u);
  const float grain = 0.86f + 0.22f * Fbm(x * 70.0f, z * 3.5f + 13.0f * i, seed + 23u, 3);
  Bgr c = {0.44f, 0.48f, 0.53f};
  c = Scale(c, tone * grain);
  const float ex = (x / kPlankWidth - fi) * kPlankWidth;
  const float ez = ((z + offset) / kPlankLength - fj) * kPlankLength;
  const float gap = std::min({ex, kPlankWidth - ex, ez, kPlankLength - ez});
  if (gap < 0.003f) c = Scale(c, 0.55f);
  // Darker where the floor meets the wall.
  c = Scale(c, 0.75f + 0.25f * SmoothStep(0.0f, 0.35f, dist_to_wall));
  return c;
}

}  // namespace

std::string RoomOptions::Check() const {
  if (!camera_from_world.allFinite() ||
      (camera_from_world * camera_from_world.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6)
    return "camera_from_world must be a rotation";
  if (!camera_centre.allFinite() || !std::isfinite(floor_y)) return "camera and floor must be finite";
  if (!(wall_distance_m > 0 && std::isfinite(wall_distance_m))) return "wall distance must be positive";
  if (supersampling < 1 || supersampling > 8) return "supersampling must be within 1..8";
  if (!(noise_sigma >= 0)) return "noise must be >= 0";
  return {};
}

cv::Mat RenderRoomBackground(const Camera& camera, const RoomOptions& o) {
  if (const std::string e = camera.Validate(); !e.empty()) ThrowInputError("background camera: ", e);
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("room background: ", e);
  const Scene scene = MakeScene(o.seed);
  const Eigen::Matrix3d world_from_camera = o.camera_from_world.transpose();
  const Vector3d up = Vector3d::UnitY();
  Vector3d forward = world_from_camera.col(2);
  forward.y() = 0;
  if (forward.norm() < 1e-6) forward = Vector3d::UnitZ();  // looking straight down or up
  forward.normalize();
  const Vector3d side = forward.cross(up).normalized();   // to the camera's right
  const Vector3d c = o.camera_centre;
  const double f = camera.FocalPx();
  const int ss = o.supersampling;

  cv::Mat out(camera.height, camera.width, CV_8UC3);
  for (int y = 0; y < camera.height; ++y) {
    cv::Vec3b* row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < camera.width; ++x) {
      float sum[3] = {0, 0, 0};
      for (int sy = 0; sy < ss; ++sy) {
        for (int sx = 0; sx < ss; ++sx) {
          const double px = x + (sx + 0.5) / ss - 0.5, py = y + (sy + 0.5) / ss - 0.5;
          const Vector3d d =
              world_from_camera * Vector3d((px - camera.cx) / f, (py - camera.cy) / f, 1.0);
          double t = 1e300;
          int surface = -1;  // 0 floor, 1 wall, 2 ceiling
          if (d.y() < -1e-12) {
            const double tf = (o.floor_y - c.y()) / d.y();
            if (tf > 0 && tf < t) t = tf, surface = 0;
          }
          if (d.y() > 1e-12) {
            const double tc = (o.floor_y + kCeiling - c.y()) / d.y();
            if (tc > 0 && tc < t) t = tc, surface = 2;
          }
          const double dn = d.dot(forward);
          if (dn > 1e-12) {
            const double tw = o.wall_distance_m / dn;
            if (tw > 0 && tw < t) t = tw, surface = 1;
          }
          Bgr colour{0.5f, 0.5f, 0.5f};
          if (surface >= 0) {
            const Vector3d p = c + t * d;
            const Vector3d rel = p - c;
            const float across = static_cast<float>(rel.dot(side));
            const float depth = static_cast<float>(rel.dot(forward));
            const float height = static_cast<float>(p.y() - o.floor_y);
            if (surface == 0)
              colour = Floor(scene, across, depth, static_cast<float>(o.wall_distance_m) - depth);
            else if (surface == 1)
              colour = Wall(scene, across, height);
            else
              colour = Wall(scene, across, kCeiling + 1.0f);
          }
          sum[0] += colour.b;
          sum[1] += colour.g;
          sum[2] += colour.r;
        }
      }
      const float k = 255.0f / static_cast<float>(ss * ss);
      for (int ch = 0; ch < 3; ++ch)
        row[x][ch] = static_cast<uint8_t>(std::clamp(sum[ch] * k + 0.5f, 0.0f, 255.0f));
    }
  }
  if (o.noise_sigma > 0) {
    cv::Mat noise(out.size(), CV_32FC3);
    cv::RNG rng(0x5EED0000ull + o.seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, o.noise_sigma);
    cv::Mat as_float;
    out.convertTo(as_float, CV_32FC3);
    as_float += noise;
    as_float.convertTo(out, CV_8UC3);  // saturating
  }
  return out;
}

cv::Mat MakeRoomBackground(int width, int height, unsigned seed) {
  const Camera camera = Camera::FromFocalPx(width, height, 1.33 * width);
  RoomOptions o;
  o.camera_from_world << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  o.camera_centre = Vector3d(0, 1.0, 0);
  o.floor_y = 0.0;
  o.wall_distance_m = 5.0;
  o.seed = seed;
  return RenderRoomBackground(camera, o);
}

}  // namespace monocap
