#include "monocap/render/body_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "monocap/render/procedural.h"
#include "monocap/util/error.h"

namespace monocap {
namespace {

using Eigen::Vector3d;
using procedural::Bands;
using procedural::Fbm;
using procedural::SmoothStep;
using procedural::ValueNoise;

constexpr double kPi = std::numbers::pi;

enum class Material {
  kLowerTorso,
  kUpperTorso,
  kShirt,
  kSleeve,
  kSkin,
  kHips,
  kTrousers,
  kHead,
  kNeck,
  kShoe
};

// One solid: a sphere-swept tapered cylinder from a to b with an elliptical
// cross-section (scales sx along `side`, sz along `front`) and end caps
// stretched by cap_a, cap_b along the axis.
struct Solid {
  Vector3d a, b;
  Vector3d side, front;  // unit, perpendicular to the axis and to each other
  double ra = 0, rb = 0;
  double sx = 1, sz = 1;
  double cap_a = 1, cap_b = 1;
  Material material = Material::kSkin;
  double t_offset = 0;  // texture coordinate along the axis at a, metres
  double param = 0;     // per material: sleeve end, belt height, foot length
  int around = 24;      // vertices around
};

// The radii of the body, skeleton units, fixed by the skeleton's lengths.
struct BodyRadii {
  double shoulder, elbow, wrist, hip, knee, ankle;
  double pelvis_hw, chest_hw, neck_hw, depth_ratio;
  double clavicle, neck, head, head_sx;
  double hand_length, foot_length, stature;
  double sleeve_end_fraction, belt_height;
};

// Leg length (hip joint to ankle) over stature, anthropometric.
constexpr double kLegOverStature = 0.47;

BodyRadii RadiiFor(const Skeleton& sk, const BodyAppearance& ap) {
  BodyRadii r{};
  auto mean = [&](int a, int b) { return 0.5 * (sk.Length(a) + sk.Length(b)); };
  const double clavicle = mean(kRightClavicle, kLeftClavicle);
  const double upper_arm = mean(kRightUpperArm, kLeftUpperArm);
  const double lower_arm = mean(kRightLowerArm, kLeftLowerArm);
  const double hip = mean(kRightHipSegment, kLeftHipSegment);
  const double thigh = mean(kRightThigh, kLeftThigh);
  const double leg = mean(kRightLeg, kLeftLeg);
  const double stature = (thigh + leg) / kLegOverStature;
  const double cap = ap.max_radius_of_segment;
  auto joint = [&](double fraction, std::initializer_list<double> segments) {
    return std::min(fraction * stature, cap * std::min(segments));
  };
  r.shoulder = joint(ap.shoulder_radius, {clavicle, upper_arm});
  r.elbow = joint(ap.elbow_radius, {upper_arm, lower_arm});
  r.wrist = joint(ap.wrist_radius, {lower_arm});
  r.hip = joint(ap.hip_radius, {hip, thigh});
  r.knee = joint(ap.knee_radius, {thigh, leg});
  r.ankle = joint(ap.ankle_radius, {leg});
  r.pelvis_hw = ap.pelvis_half_width * stature;
  r.chest_hw = ap.chest_half_width * stature;
  r.neck_hw = std::min(ap.neck_base_half_width * stature, 0.85 * clavicle);
  r.depth_ratio = ap.torso_depth_ratio;
  r.clavicle = joint(ap.clavicle_radius, {clavicle});
  r.neck = ap.neck_radius * stature;
  r.head = ap.head_radius * stature;
  r.head_sx = 0.85;
  r.hand_length = ap.hand_length * stature;
  r.foot_length = ap.foot_length * stature;
  r.stature = stature;
  r.sleeve_end_fraction = ap.sleeve_end;
  r.belt_height = ap.belt_height * stature;
  return r;
}

// Foot solid geometry, fractions of the stature.
constexpr double kFootDrop = 0.022;     // axis below the ankle, along the leg
constexpr double kFootHeel = 0.035;     // heel behind the ankle
constexpr double kFootRadius = 0.0235;  // side-to-side half width
constexpr double kFootHeight = 0.80;    // top-to-bottom / side-to-side

Vector3d Unit(const Vector3d& v, const Vector3d& fallback) {
  const double n = v.norm();
  return n > 1e-12 ? Vector3d(v / n) : fallback;
}

// v without its component along `axis` (unit), normalised; `fallback` (also
// orthogonalised) when v is (nearly) parallel to the axis.
Vector3d Orthogonal(const Vector3d& v, const Vector3d& axis, const Vector3d& fallback) {
  Vector3d w = v - v.dot(axis) * axis;
  if (w.norm() > 1e-6 * std::max(1.0, v.norm())) return w.normalized();
  w = fallback - fallback.dot(axis) * axis;
  if (w.norm() > 1e-9) return w.normalized();
  return axis.unitOrthogonal();
}

// `front` carried from a segment with axis `from` to one with axis `to` by
// the smallest rotation (no twist), then made exactly perpendicular to `to`.
Vector3d Transport(const Vector3d& front, const Vector3d& from, const Vector3d& to) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(from, to);
  return Orthogonal(q * front, to, front);
}

struct BodyFrames {
  std::array<Vector3d, kNumSegments> axis;   // unit, parent joint to child joint
  std::array<Vector3d, kNumSegments> front;  // unit, perpendicular to the axis
};

BodyFrames FramesFor(const JointPositions& j) {
  BodyFrames f;
  const Vector3d toward_camera(0, 0, -1);
  for (int s = 0; s < kNumSegments; ++s) {
    const Vector3d d = j[ChildJoint(s)] - j[ParentJointOfSegment(s)];
    f.axis[s] = Unit(d, IsVerticalSegment(s) ? Vector3d(0, 1, 0) : Vector3d(1, 0, 0));
  }
  // The torso faces where the hips and the shoulders say (left x up = forward).
  const Vector3d hips_left = Unit(j[kLeftHip] - j[kRightHip], Vector3d(1, 0, 0));
  const Vector3d shoulders_left = Unit(j[kLeftShoulder] - j[kRightShoulder], hips_left);
  f.front[kLowerTorso] =
      Orthogonal(hips_left.cross(f.axis[kLowerTorso]), f.axis[kLowerTorso], toward_camera);
  f.front[kUpperTorso] = Orthogonal(shoulders_left.cross(f.axis[kUpperTorso]),
                                    f.axis[kUpperTorso], f.front[kLowerTorso]);
  for (int s : {kRightClavicle, kLeftClavicle, kNeck})
    f.front[s] = Orthogonal(f.front[kUpperTorso], f.axis[s], toward_camera);
  for (int s : {kRightHipSegment, kLeftHipSegment})
    f.front[s] = Orthogonal(f.front[kLowerTorso], f.axis[s], toward_camera);
  // Limbs: carried from their parent segment.
  for (int s : {kRightUpperArm, kRightLowerArm, kLeftUpperArm, kLeftLowerArm, kRightThigh,
                kRightLeg, kLeftThigh, kLeftLeg}) {
    const int p = ParentSegment(s);
    f.front[s] = Transport(f.front[p], f.axis[p], f.axis[s]);
  }
  return f;
}

Solid MakeSolid(const Vector3d& a, const Vector3d& b, const Vector3d& front_hint, double ra,
                double rb, Material m) {
  Solid s;
  s.a = a;
  s.b = b;
  const Vector3d axis = Unit(b - a, Vector3d(0, -1, 0));
  s.front = Orthogonal(front_hint, axis, Vector3d(0, 0, -1));
  s.side = axis.cross(s.front).normalized();
  s.ra = ra;
  s.rb = rb;
  s.material = m;
  return s;
}

std::vector<Solid> BuildSolids(const JointPositions& j, const BodyRadii& r,
                               const Skeleton& sk) {
  const BodyFrames f = FramesFor(j);
  std::vector<Solid> out;
  out.reserve(22);
  auto add = [&](int segment, double ra, double rb, Material m) -> Solid& {
    out.push_back(MakeSolid(j[ParentJointOfSegment(segment)], j[ChildJoint(segment)],
                            f.front[segment], ra, rb, m));
    return out.back();
  };
  // Torso: elliptical, flattened caps where the two halves and the shoulders meet.
  {
    Solid& s = add(kLowerTorso, r.pelvis_hw, r.chest_hw, Material::kLowerTorso);
    s.sz = r.depth_ratio;
    s.cap_a = 0.55;
    s.cap_b = 0.35;
    s.param = r.belt_height;
    s.around = 36;
  }
  {
    Solid& s = add(kUpperTorso, r.chest_hw, r.neck_hw, Material::kUpperTorso);
    s.sz = r.depth_ratio;
    s.cap_a = 0.35;
    s.cap_b = 0.25;
    s.t_offset = (j[kChest] - j[kPelvis]).norm();
    s.param = r.neck;
    s.around = 36;
  }
  // Clavicles: a little flatter top to bottom than front to back, so the
  // shoulders do not hide the neck.
  add(kRightClavicle, r.clavicle, r.shoulder, Material::kShirt).sx = 0.8;
  add(kLeftClavicle, r.clavicle, r.shoulder, Material::kShirt).sx = 0.8;
  for (int s : {kRightUpperArm, kLeftUpperArm}) {
    Solid& solid = add(s, r.shoulder, r.elbow, Material::kSleeve);
    solid.param = r.sleeve_end_fraction * (solid.b - solid.a).norm();
  }
  add(kRightLowerArm, r.elbow, r.wrist, Material::kSkin);
  add(kLeftLowerArm, r.elbow, r.wrist, Material::kSkin);
  add(kRightHipSegment, r.hip, r.hip, Material::kHips);
  add(kLeftHipSegment, r.hip, r.hip, Material::kHips);
  add(kRightThigh, r.hip, r.knee, Material::kTrousers);
  add(kLeftThigh, r.hip, r.knee, Material::kTrousers);
  add(kRightLeg, r.knee, r.ankle, Material::kTrousers).t_offset = sk.Length(kRightThigh);
  add(kLeftLeg, r.knee, r.ankle, Material::kTrousers).t_offset = sk.Length(kLeftThigh);

  // Neck and head along the neck segment. The head's top is at the head
  // joint, or higher when the neck is too short for a whole head (mocap
  // skeletons put the head joint at the base of the skull).
  {
    const Vector3d base = j[kNeckBase];
    const Vector3d axis = f.axis[kNeck];
    const Vector3d front = f.front[kNeck];
    const double head_height = 2.3 * r.head;
    const double top = std::max((j[kHead] - base).norm(), 0.04 * r.stature + head_height);
    const double bottom = top - head_height;
    Solid neck = MakeSolid(base, base + axis * (bottom + 0.9 * r.head), front, r.neck,
                           0.92 * r.neck, Material::kNeck);
    neck.param = 0.02 * r.stature;  // collar height above the neck base
    out.push_back(neck);
    const Vector3d forward = front * (0.12 * r.head);
    Solid head = MakeSolid(base + axis * (bottom + r.head) + forward,
                           base + axis * (top - r.head) + forward, front, r.head, r.head,
                           Material::kHead);
    head.sx = r.head_sx;
    head.around = 36;
    out.push_back(head);
  }
  // Hands: flat (thin side to side when hanging), continuing the forearm.
  for (int s : {kRightLowerArm, kLeftLowerArm}) {
    const Vector3d w = j[ChildJoint(s)];
    Solid hand = MakeSolid(w + f.axis[s] * (0.25 * r.wrist), w + f.axis[s] * (r.hand_length * 0.6),
                           f.front[s], 1.25 * r.wrist, 1.15 * r.wrist, Material::kSkin);
    hand.sx = 0.6;
    hand.cap_b = 1.5;
    out.push_back(hand);
  }
  // Feet: shoes pointing along the leg's forward direction, under the ankle.
  for (int s : {kRightLeg, kLeftLeg}) {
    const double H = r.stature;
    const Vector3d ankle = j[ChildJoint(s)];
    const Vector3d forward = f.front[s];
    const Vector3d centre = ankle + f.axis[s] * (kFootDrop * H);
    const double radius = kFootRadius * H;
    constexpr double kCapHeel = 0.8, kCapToe = 1.0, kToeTaper = 0.95;
    const Vector3d a = centre - forward * (kFootHeel * H - kCapHeel * radius);
    const Vector3d b =
        centre + forward * (r.foot_length - kFootHeel * H - kCapToe * kToeTaper * radius);
    Solid foot = MakeSolid(a, b, -f.axis[s], radius, kToeTaper * radius, Material::kShoe);
    foot.sz = kFootHeight;
    foot.cap_a = kCapHeel;
    foot.cap_b = kCapToe;
    foot.param = (b - a).norm();
    out.push_back(foot);
  }
  return out;
}

// ---------------------------------------------------------------------------
// Tessellation.

struct Vertex {
  Vector3d p;  // camera axes
  Vector3d n;  // unit normal
  float phi, t, r;
};

struct Ring {
  double y, rho, radial, axial;
};

void Tessellate(const Solid& s, std::vector<Vertex>* verts, std::vector<std::array<int, 3>>* tris) {
  const Vector3d d = s.b - s.a;
  const double h = d.norm();
  const Vector3d axis = h > 1e-12 ? Vector3d(d / h) : s.side.cross(s.front);
  constexpr int kCapRings = 6;
  std::vector<Ring> rings;
  for (int k = 0; k <= kCapRings; ++k) {
    const double theta = 0.5 * kPi * k / kCapRings;
    rings.push_back({-s.cap_a * s.ra * std::cos(theta), s.ra * std::sin(theta), std::sin(theta),
                     -std::cos(theta) / s.cap_a});
  }
  const double slope = h > 1e-12 ? (s.rb - s.ra) / h : 0.0;
  rings.push_back({0.0, s.ra, 1.0, -slope});
  rings.push_back({h, s.rb, 1.0, -slope});
  for (int k = kCapRings; k >= 0; --k) {
    const double theta = 0.5 * kPi * k / kCapRings;
    rings.push_back({h + s.cap_b * s.rb * std::cos(theta), s.rb * std::sin(theta),
                     std::sin(theta), std::cos(theta) / s.cap_b});
  }
  const int n = s.around;
  const int base = static_cast<int>(verts->size());
  const double mean_scale = 0.5 * (s.sx + s.sz);
  std::vector<double> sin_phi(n + 1), cos_phi(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double phi = -kPi + 2 * kPi * i / n;
    sin_phi[i] = std::sin(phi);
    cos_phi[i] = std::cos(phi);
  }
  for (const Ring& ring : rings) {
    for (int i = 0; i <= n; ++i) {
      Vertex v;
      v.p = s.a + axis * ring.y + s.side * (s.sx * ring.rho * sin_phi[i]) +
            s.front * (s.sz * ring.rho * cos_phi[i]);
      const Vector3d normal = s.side * (ring.radial * sin_phi[i] / s.sx) + axis * ring.axial +
                              s.front * (ring.radial * cos_phi[i] / s.sz);
      v.n = Unit(normal, axis);
      v.phi = static_cast<float>(-kPi + 2 * kPi * i / n);
      v.t = static_cast<float>(ring.y + s.t_offset);
      v.r = static_cast<float>(ring.rho * mean_scale);
      verts->push_back(v);
    }
  }
  const int num_rings = static_cast<int>(rings.size());
  for (int k = 0; k + 1 < num_rings; ++k) {
    for (int i = 0; i < n; ++i) {
      const int v00 = base + k * (n + 1) + i, v01 = v00 + 1;
      const int v10 = v00 + (n + 1), v11 = v10 + 1;
      tris->push_back({v00, v10, v11});
      tris->push_back({v00, v11, v01});
    }
  }
}

// ---------------------------------------------------------------------------
// Rasterisation into a supersampled G-buffer over a region of the image.

struct GBuffer {
  int w = 0, h = 0;
  std::vector<float> z;
  std::vector<int16_t> id;
  std::vector<float> phi, t, r, nx, ny, nz;
  void Resize(int width, int height) {
    w = width;
    h = height;
    const size_t n = static_cast<size_t>(w) * h;
    z.assign(n, std::numeric_limits<float>::infinity());
    id.assign(n, -1);
    phi.assign(n, 0);
    t.assign(n, 0);
    r.assign(n, 0);
    nx.assign(n, 0);
    ny.assign(n, 0);
    nz.assign(n, 0);
  }
};

struct ScreenVertex {
  double x, y, inv_z;
};

void RasteriseTriangle(const std::array<const Vertex*, 3>& v,
                       const std::array<ScreenVertex, 3>& sv, int16_t id, GBuffer* g) {
  const double x0 = sv[0].x, y0 = sv[0].y, x1 = sv[1].x, y1 = sv[1].y, x2 = sv[2].x, y2 = sv[2].y;
  const double area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
  if (std::abs(area) < 1e-12) return;
  const int min_x = std::max(0, static_cast<int>(std::ceil(std::min({x0, x1, x2}))));
  const int max_x = std::min(g->w - 1, static_cast<int>(std::floor(std::max({x0, x1, x2}))));
  const int min_y = std::max(0, static_cast<int>(std::ceil(std::min({y0, y1, y2}))));
  const int max_y = std::min(g->h - 1, static_cast<int>(std::floor(std::max({y0, y1, y2}))));
  if (min_x > max_x || min_y > max_y) return;
  const double inv_area = 1.0 / area;
  // Barycentric weights as linear functions of (x, y): w_i = A_i x + B_i y + C_i.
  const double a0 = (y1 - y2) * inv_area, b0 = (x2 - x1) * inv_area,
               c0 = (x1 * y2 - x2 * y1) * inv_area;
  const double a1 = (y2 - y0) * inv_area, b1 = (x0 - x2) * inv_area,
               c1 = (x2 * y0 - x0 * y2) * inv_area;
  constexpr double kEps = -1e-9;
  for (int y = min_y; y <= max_y; ++y) {
    for (int x = min_x; x <= max_x; ++x) {
      const double w0 = a0 * x + b0 * y + c0;
      const double w1 = a1 * x + b1 * y + c1;
      const double w2 = 1.0 - w0 - w1;
      if (w0 < kEps || w1 < kEps || w2 < kEps) continue;
      // Perspective-correct: weights over depth.
      const double q0 = w0 * sv[0].inv_z, q1 = w1 * sv[1].inv_z, q2 = w2 * sv[2].inv_z;
      const double q = q0 + q1 + q2;
      if (!(q > 0)) continue;
      const float z = static_cast<float>(1.0 / q);
      const size_t k = static_cast<size_t>(y) * g->w + x;
      if (z >= g->z[k]) continue;
      const double p0 = q0 / q, p1 = q1 / q, p2 = q2 / q;
      g->z[k] = z;
      g->id[k] = id;
      g->phi[k] = static_cast<float>(p0 * v[0]->phi + p1 * v[1]->phi + p2 * v[2]->phi);
      g->t[k] = static_cast<float>(p0 * v[0]->t + p1 * v[1]->t + p2 * v[2]->t);
      g->r[k] = static_cast<float>(p0 * v[0]->r + p1 * v[1]->r + p2 * v[2]->r);
      const Vector3d n = p0 * v[0]->n + p1 * v[1]->n + p2 * v[2]->n;
      g->nx[k] = static_cast<float>(n.x());
      g->ny[k] = static_cast<float>(n.y());
      g->nz[k] = static_cast<float>(n.z());
    }
  }
}

// ---------------------------------------------------------------------------
// Materials.

struct Rgb {
  float b, g, r;
};
Rgb FromVec(const cv::Vec3b& c) { return {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f}; }
Rgb MixRgb(const Rgb& x, const Rgb& y, float t) {
  return {x.b + (y.b - x.b) * t, x.g + (y.g - x.g) * t, x.r + (y.r - x.r) * t};
}
Rgb Scale(const Rgb& x, float k) { return {x.b * k, x.g * k, x.r * k}; }

struct Palette {
  Rgb shirt, check, line, skin, trousers, seam, belt, hair, shoes, soles, lips, eyes, buckle;
  explicit Palette(const BodyAppearance& a)
      : shirt(FromVec(a.shirt)),
        check(FromVec(a.shirt_check)),
        line(FromVec(a.shirt_line)),
        skin(FromVec(a.skin)),
        trousers(FromVec(a.trousers)),
        seam(FromVec(a.seam)),
        belt(FromVec(a.belt)),
        hair(FromVec(a.hair)),
        shoes(FromVec(a.shoes)),
        soles(FromVec(a.soles)),
        lips(MixRgb(FromVec(a.skin), Rgb{0.30f, 0.28f, 0.62f}, 0.55f)),
        eyes(Rgb{0.16f, 0.12f, 0.10f}),
        buckle(Rgb{0.55f, 0.62f, 0.66f}) {}
};

// Plaid in cloth coordinates (metres around, metres along).
Rgb Plaid(const Palette& p, float s, float t) {
  constexpr float kPeriod = 0.12f;
  const float band_s = Bands(s, kPeriod, 0.0f, 0.022f, 0.003f);
  const float band_t = Bands(t, kPeriod, 0.0f, 0.022f, 0.003f);
  const float line_s = Bands(s, kPeriod, 0.5f, 0.0045f, 0.0015f);
  const float line_t = Bands(t, kPeriod, 0.5f, 0.0045f, 0.0015f);
  Rgb c = p.shirt;
  c = MixRgb(c, p.check, 0.5f * band_s);
  c = MixRgb(c, p.check, 0.5f * band_t);
  c = MixRgb(c, p.line, 0.75f * std::max(line_s, line_t));
  const float weave = 0.90f + 0.10f * ValueNoise(s * 260.0f, t * 260.0f, 7u);
  const float folds = 0.92f + 0.08f * Fbm(s * 9.0f, t * 5.0f, 11u, 2);
  return Scale(c, weave * folds);
}

Rgb Denim(const Palette& p, float s, float t, float phi, float r, bool seams) {
  const float streaks = 0.80f + 0.32f * Fbm(s * 20.0f, t * 3.0f, 21u, 3);
  const float twill = 0.92f + 0.08f * ValueNoise((s + t) * 320.0f, (s - t) * 30.0f, 23u);
  Rgb c = Scale(p.trousers, streaks * twill);
  if (seams) {
    // Side seams at phi = +-90 degrees, dashed stitching.
    const float d = std::abs(std::abs(phi) - 0.5f * static_cast<float>(kPi)) * r;
    const float stitch = (1.0f - SmoothStep(0.003f, 0.006f, d)) *
                         Bands(t, 0.014f, 0.0f, 0.0045f, 0.001f);
    const float fold = 1.0f - 0.25f * (1.0f - SmoothStep(0.0f, 0.012f, d));
    c = MixRgb(Scale(c, fold), p.seam, 0.65f * stitch);
  }
  return c;
}

Rgb Skin(const Palette& p, float s, float t) {
  return Scale(p.skin, 0.95f + 0.06f * ValueNoise(s * 90.0f, t * 90.0f, 31u));
}

Rgb Head(const Palette& p, float phi, float t, float r, double height, double bottom) {
  const float tr = static_cast<float>((t - bottom) / height);  // 0 chin .. 1 crown
  const float hairline = 0.50f + 0.27f * std::cos(phi);       // high at the front, low behind
  const float s = phi * r;
  if (tr > hairline || (std::abs(phi) > 2.2f && tr > 0.22f)) {
    const float strands = 0.75f + 0.45f * ValueNoise(s * 400.0f, t * 25.0f, 41u);
    return Scale(p.hair, strands);
  }
  Rgb c = Skin(p, s, t);
  const float face = std::abs(phi);
  // Eyes, eyebrows, mouth, on the front of the face.
  if (face < 1.0f) {
    for (float side : {-1.0f, 1.0f}) {
      const float ex = (phi - side * 0.36f) * r / 0.014f;
      const float ey = (tr - 0.58f) / 0.035f;
      if (ex * ex + ey * ey < 1.0f) return p.eyes;
      const float bx = (phi - side * 0.36f) * r / 0.022f;
      const float by = (tr - 0.665f) / 0.016f;
      if (bx * bx + by * by < 1.0f) return p.hair;
    }
    const float mx = phi * r / 0.028f, my = (tr - 0.27f) / 0.022f;
    if (mx * mx + my * my < 1.0f) return p.lips;
    // A shadow under the nose.
    const float nx = phi * r / 0.012f, ny = (tr - 0.38f) / 0.02f;
    if (nx * nx + ny * ny < 1.0f) return Scale(c, 0.82f);
  }
  return c;
}

Rgb Albedo(const Solid& solid, const Palette& p, float phi, float t, float r) {
  const float s = phi * r;
  switch (solid.material) {
    case Material::kShirt: return Plaid(p, s, t);
    case Material::kUpperTorso: {
      // Skin where the neck leaves the shirt (mostly hidden by the neck).
      const float top = static_cast<float>(solid.t_offset + (solid.b - solid.a).norm());
      if (t > top && r < 1.2f * static_cast<float>(solid.param)) return Skin(p, s, t);
      return Plaid(p, s, t);
    }
    case Material::kNeck: {
      // A collar around the bottom of the neck.
      const float collar = static_cast<float>(solid.param);
      if (t < collar) return Scale(Plaid(p, s, t), t > collar - 0.006f ? 0.6f : 0.85f);
      return Skin(p, s, t);
    }
    case Material::kLowerTorso: {
      const float belt = static_cast<float>(solid.param);
      const float belt_width = 0.035f;
      if (t < belt) {
        Rgb c = Denim(p, s, t, phi, r, false);
        // The fly: a stitched line down the front.
        const float fly = (1.0f - SmoothStep(0.002f, 0.004f, std::abs(s - 0.02f))) *
                          Bands(t, 0.014f, 0.0f, 0.0045f, 0.001f);
        return MixRgb(c, p.seam, 0.5f * fly);
      }
      if (t < belt + belt_width) {
        if (std::abs(s) < 0.024f && t > belt + 0.004f && t < belt + belt_width - 0.004f)
          return p.buckle;
        return Scale(p.belt, 0.9f + 0.1f * ValueNoise(s * 200.0f, t * 200.0f, 51u));
      }
      return Plaid(p, s, t);
    }
    case Material::kSleeve: {
      const float end = static_cast<float>(solid.param);
      if (t < end - 0.018f) return Plaid(p, s, t);
      if (t < end) return Scale(Plaid(p, s, t), 0.72f);  // the hem
      return Skin(p, s, t);
    }
    case Material::kSkin: return Skin(p, s, t);
    case Material::kHips: return Denim(p, s, t, phi, r, false);
    case Material::kTrousers: return Denim(p, s, t, phi, r, true);
    case Material::kHead: {
      const double height = (solid.b - solid.a).norm() + solid.ra + solid.rb;
      return Head(p, phi, t, r, height, -solid.ra);
    }
    case Material::kShoe: {
      if (std::abs(phi) > 2.25f) return p.soles;
      const float len = static_cast<float>(solid.param);
      Rgb c = Scale(p.shoes, 0.9f + 0.15f * ValueNoise(s * 120.0f, t * 120.0f, 61u));
      // Laces across the top of the instep.
      if (std::abs(phi) < 0.45f && t > 0.30f * len && t < 0.62f * len &&
          Bands(t, 0.018f, 0.0f, 0.003f, 0.001f) > 0.5f)
        return Rgb{0.75f, 0.75f, 0.72f};
      return c;
    }
  }
  return p.skin;
}

void CheckImage(const cv::Mat& background, const Camera& camera, const char* what) {
  if (background.empty() || background.type() != CV_8UC3 || background.cols != camera.width ||
      background.rows != camera.height)
    ThrowInputError(what, ": the background must be an 8-bit BGR image of the camera's size ",
                    camera.width, "x", camera.height, ", got ", background.cols, "x",
                    background.rows, " with ", background.channels(), " channels");
}

Skeleton SkeletonFromJoints(const JointPositions& j) {
  std::array<double, kNumSegments> lengths{};
  for (int s = 0; s < kNumSegments; ++s)
    lengths[s] = (j[ChildJoint(s)] - j[ParentJointOfSegment(s)]).norm();
  Skeleton sk(lengths, true);
  if (const std::string e = sk.Validate(); !e.empty()) ThrowInputError("body renderer: joints: ", e);
  return sk;
}

}  // namespace

std::string BodyAppearance::Check() const {
  for (double v : {shoulder_radius, elbow_radius, wrist_radius, hip_radius, knee_radius,
                   ankle_radius, pelvis_half_width, chest_half_width, neck_base_half_width,
                   torso_depth_ratio, clavicle_radius, neck_radius, head_radius, hand_length,
                   foot_length, max_radius_of_segment})
    if (!(std::isfinite(v) && v > 0)) return "every proportion must be positive";
  if (!(sleeve_end >= 0 && sleeve_end <= 1.2)) return "sleeve_end must be within [0, 1.2]";
  if (!(belt_height >= 0 && belt_height < 0.5)) return "belt_height must be within [0, 0.5)";
  if (!light_direction.allFinite() || light_direction.norm() < 1e-9)
    return "light direction must be a non-zero vector";
  for (double v : {ambient, key, fill})
    if (!(std::isfinite(v) && v >= 0)) return "light weights must be >= 0";
  if (supersampling < 1 || supersampling > 8) return "supersampling must be within 1..8";
  return {};
}

BodyRenderer::BodyRenderer(const Skeleton& skeleton, const BodyAppearance& appearance)
    : skeleton_(skeleton), appearance_(appearance) {
  if (const std::string e = appearance.Check(); !e.empty())
    ThrowInputError("body appearance: ", e);
  if (const std::string e = skeleton.Validate(); !e.empty())
    ThrowInputError("body renderer: skeleton: ", e);
}

double BodyRenderer::AnkleToSole() const {
  const BodyRadii r = RadiiFor(skeleton_, appearance_);
  return (kFootDrop + kFootRadius * kFootHeight) * r.stature;
}

cv::Mat BodyRenderer::Render(const JointPositions& joints, const Camera& camera,
                             const cv::Mat& background, cv::Mat* coverage) const {
  CheckImage(background, camera, "body renderer");
  for (int j = 0; j < kNumJoints; ++j)
    if (!joints[j].allFinite())
      ThrowInputError("body renderer: joint ", JointName(j), " is not finite");
  cv::Mat out = background.clone();
  if (coverage) *coverage = cv::Mat::zeros(camera.height, camera.width, CV_8U);

  const BodyRadii radii = RadiiFor(skeleton_, appearance_);
  const std::vector<Solid> solids = BuildSolids(joints, radii, skeleton_);
  std::vector<Vertex> verts;
  std::vector<std::array<int, 3>> tris;
  std::vector<int16_t> tri_solid;
  verts.reserve(solids.size() * 600);
  for (size_t i = 0; i < solids.size(); ++i) {
    Tessellate(solids[i], &verts, &tris);
    tri_solid.resize(tris.size(), static_cast<int16_t>(i));
  }

  // Project; the region of interest is the body's bounding box.
  const double f = camera.FocalPx();
  constexpr double kNear = 1e-3;
  std::vector<Eigen::Vector2d> px(verts.size());
  double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
  for (size_t i = 0; i < verts.size(); ++i) {
    const Vector3d& p = verts[i].p;
    if (p.z() <= kNear) {
      px[i] = Eigen::Vector2d(std::nan(""), std::nan(""));
      continue;
    }
    px[i] = Eigen::Vector2d(camera.cx + f * p.x() / p.z(), camera.cy + f * p.y() / p.z());
    min_x = std::min(min_x, px[i].x());
    max_x = std::max(max_x, px[i].x());
    min_y = std::min(min_y, px[i].y());
    max_y = std::max(max_y, px[i].y());
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(min_x)) - 1);
  const int y0 = std::max(0, static_cast<int>(std::floor(min_y)) - 1);
  const int x1 = std::min(camera.width - 1, static_cast<int>(std::ceil(max_x)) + 1);
  const int y1 = std::min(camera.height - 1, static_cast<int>(std::ceil(max_y)) + 1);
  if (!(min_x <= max_x) || x0 > x1 || y0 > y1) return out;
  const int ss = appearance_.supersampling;
  GBuffer g;
  g.Resize((x1 - x0 + 1) * ss, (y1 - y0 + 1) * ss);
  auto to_sample = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d((p.x() - x0 + 0.5) * ss - 0.5, (p.y() - y0 + 0.5) * ss - 0.5);
  };
  for (size_t k = 0; k < tris.size(); ++k) {
    const auto& tri = tris[k];
    std::array<const Vertex*, 3> v{&verts[tri[0]], &verts[tri[1]], &verts[tri[2]]};
    // Back faces of these closed solids are hidden.
    if (v[0]->n.dot(v[0]->p) > 0 && v[1]->n.dot(v[1]->p) > 0 && v[2]->n.dot(v[2]->p) > 0)
      continue;
    std::array<ScreenVertex, 3> sv;
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d& q = px[tri[i]];
      if (!std::isfinite(q.x())) {
        ok = false;
        break;
      }
      const Eigen::Vector2d s = to_sample(q);
      sv[i] = {s.x(), s.y(), 1.0 / v[i]->p.z()};
    }
    if (ok) RasteriseTriangle(v, sv, tri_solid[k], &g);
  }

  // Shade the covered samples and average them into the pixels.
  const Palette palette(appearance_);
  const Vector3d light = appearance_.light_direction.normalized();
  const float ambient = static_cast<float>(appearance_.ambient);
  const float key = static_cast<float>(appearance_.key);
  const float fill = static_cast<float>(appearance_.fill);
  const float inv_samples = 1.0f / static_cast<float>(ss * ss);
  for (int y = y0; y <= y1; ++y) {
    cv::Vec3b* row = out.ptr<cv::Vec3b>(y);
    uint8_t* cov_row = coverage ? coverage->ptr<uint8_t>(y) : nullptr;
    for (int x = x0; x <= x1; ++x) {
      float sum_b = 0, sum_g = 0, sum_r = 0;
      int covered = 0;
      for (int sy = 0; sy < ss; ++sy) {
        for (int sx = 0; sx < ss; ++sx) {
          const size_t k = static_cast<size_t>((y - y0) * ss + sy) * g.w + (x - x0) * ss + sx;
          const int id = g.id[k];
          if (id < 0) continue;
          ++covered;
          const Solid& solid = solids[id];
          const Rgb albedo = Albedo(solid, palette, g.phi[k], g.t[k], g.r[k]);
          Vector3d n(g.nx[k], g.ny[k], g.nz[k]);
          n = Unit(n, Vector3d(0, 0, -1));
          // The sample's view direction: back along its pixel ray.
          const double px_x = x0 + (static_cast<double>((x - x0) * ss + sx) + 0.5) / ss - 0.5;
          const double px_y = y0 + (static_cast<double>((y - y0) * ss + sy) + 0.5) / ss - 0.5;
          const Vector3d view =
              -Vector3d((px_x - camera.cx) / f, (px_y - camera.cy) / f, 1.0).normalized();
          const float diffuse = static_cast<float>(std::max(0.0, n.dot(light)));
          const float facing = static_cast<float>(std::max(0.0, n.dot(view)));
          const float shade = ambient + key * diffuse + fill * facing;
          sum_b += albedo.b * shade;
          sum_g += albedo.g * shade;
          sum_r += albedo.r * shade;
        }
      }
      if (covered == 0) continue;
      const float alpha = covered * inv_samples;
      cv::Vec3b& px_out = row[x];
      const float body[3] = {sum_b * inv_samples * 255.0f, sum_g * inv_samples * 255.0f,
                             sum_r * inv_samples * 255.0f};
      for (int c = 0; c < 3; ++c) {
        const float v = px_out[c] * (1.0f - alpha) + body[c];
        px_out[c] = static_cast<uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
      }
      if (cov_row) cov_row[x] = static_cast<uint8_t>(std::lround(alpha * 255.0f));
    }
  }
  return out;
}

std::array<double, kNumSegments> BodyRenderer::SegmentWidthsPx(const JointPositions& joints,
                                                               const Camera& camera) const {
  const BodyRadii r = RadiiFor(skeleton_, appearance_);
  std::array<double, kNumSegments> width_m{};
  width_m[kLowerTorso] = r.pelvis_hw + r.chest_hw;
  width_m[kUpperTorso] = r.chest_hw + r.neck_hw;
  width_m[kRightClavicle] = width_m[kLeftClavicle] = r.clavicle + r.shoulder;
  width_m[kRightUpperArm] = width_m[kLeftUpperArm] = r.shoulder + r.elbow;
  width_m[kRightLowerArm] = width_m[kLeftLowerArm] = r.elbow + r.wrist;
  width_m[kRightHipSegment] = width_m[kLeftHipSegment] = 2 * r.hip;
  width_m[kRightThigh] = width_m[kLeftThigh] = r.hip + r.knee;
  width_m[kRightLeg] = width_m[kLeftLeg] = r.knee + r.ankle;
  width_m[kNeck] = 2 * r.head * r.head_sx;
  std::array<double, kNumSegments> out{};
  for (int s = 0; s < kNumSegments; ++s) {
    const double z = 0.5 * (joints[ParentJointOfSegment(s)].z() + joints[ChildJoint(s)].z());
    if (!(z > 0)) ThrowInputError("body renderer: segment ", SegmentName(s), " is behind the camera");
    out[s] = width_m[s] * camera.FocalPx() / z;
  }
  return out;
}

void BodyRenderer::DrawContactShadow(cv::Mat& image, const JointPositions& joints,
                                     const Camera& camera, const Vector3d& floor_normal,
                                     double floor_offset) const {
  CheckImage(image, camera, "contact shadow");
  const BodyRadii r = RadiiFor(skeleton_, appearance_);
  const Vector3d n = floor_normal.normalized();
  const BodyFrames frames = FramesFor(joints);
  const double sole = AnkleToSole();
  const double L = kLegOverStature * r.stature;  // leg length
  auto ground = [&](const Vector3d& p) { return Vector3d(p - (n.dot(p) - floor_offset) * n); };

  // Soft blobs on the floor: anisotropic Gaussians (metres) under each foot
  // and a wide faint one under the pelvis, fading as they rise.
  struct Blob {
    Vector3d centre, along, across;
    double sigma_along, sigma_across, strength;
  };
  std::vector<Blob> blobs;
  auto add_blob = [&](const Vector3d& centre, const Vector3d& dir_hint, double sa, double sc,
                      double strength) {
    if (strength < 0.02) return;
    const Vector3d along = Orthogonal(dir_hint, n, n.unitOrthogonal());
    blobs.push_back({centre, along, n.cross(along).normalized(), sa, sc, strength});
  };
  for (int s : {kRightLeg, kLeftLeg}) {
    const Vector3d ankle = joints[ChildJoint(s)];
    const double height = std::max(0.0, n.dot(ankle) - floor_offset - sole);
    const Vector3d forward = Orthogonal(frames.front[s], n, n.unitOrthogonal());
    add_blob(ground(ankle) + forward * (0.3 * r.foot_length), forward, 0.42 * r.foot_length,
             0.075 * L, 0.6 * std::exp(-height / (0.3 * L)));
  }
  {
    const Vector3d pelvis = joints[kPelvis];
    const double height = std::max(0.0, n.dot(pelvis) - floor_offset);
    add_blob(ground(pelvis), frames.front[kLowerTorso], 0.3 * L, 0.42 * L,
             0.22 * std::exp(-std::max(0.0, height - 1.2 * L) / (0.6 * L)));
  }
  if (blobs.empty()) return;

  // The image region the blobs can darken: their 3-sigma ellipses, projected.
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Blob& b : blobs) {
    for (int i = 0; i < 24; ++i) {
      const double a = 2 * kPi * i / 24;
      const Vector3d q = b.centre + b.along * (3 * b.sigma_along * std::cos(a)) +
                         b.across * (3 * b.sigma_across * std::sin(a));
      if (q.z() <= 1e-3) {
        x0 = y0 = -1e300;
        x1 = y1 = 1e300;  // reaches behind the camera: the whole image
        break;
      }
      const Eigen::Vector2d p = camera.Project(q);
      x0 = std::min(x0, p.x());
      y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x());
      y1 = std::max(y1, p.y());
    }
  }
  const int ix0 = static_cast<int>(std::clamp(std::floor(x0), 0.0, camera.width - 1.0));
  const int iy0 = static_cast<int>(std::clamp(std::floor(y0), 0.0, camera.height - 1.0));
  const int ix1 = static_cast<int>(std::clamp(std::ceil(x1), 0.0, camera.width - 1.0));
  const int iy1 = static_cast<int>(std::clamp(std::ceil(y1), 0.0, camera.height - 1.0));
  const double f = camera.FocalPx();
  for (int y = iy0; y <= iy1; ++y) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
    for (int x = ix0; x <= ix1; ++x) {
      // Where this pixel's ray meets the floor.
      const Vector3d d((x - camera.cx) / f, (y - camera.cy) / f, 1.0);
      const double nd = n.dot(d);
      if (std::abs(nd) < 1e-12) continue;
      const double t = floor_offset / nd;
      if (!(t > 0)) continue;
      const Vector3d q = t * d;
      double light = 1.0;
      for (const Blob& b : blobs) {
        const Vector3d rel = q - b.centre;
        const double u = rel.dot(b.along) / b.sigma_along, v = rel.dot(b.across) / b.sigma_across;
        const double e = 0.5 * (u * u + v * v);
        if (e < 9) light *= 1.0 - b.strength * std::exp(-e);
      }
      if (light > 0.999) continue;
      const float k = static_cast<float>(std::max(light, 0.3));
      for (int c = 0; c < 3; ++c) row[x][c] = static_cast<uint8_t>(row[x][c] * k + 0.5f);
    }
  }
}

cv::Mat RenderBody(const JointPositions& joints, const Camera& camera, const cv::Mat& background,
                   const BodyAppearance& appearance) {
  return BodyRenderer(SkeletonFromJoints(joints), appearance).Render(joints, camera, background);
}

std::array<double, kNumSegments> BodySegmentWidthsPx(const JointPositions& joints,
                                                     const Camera& camera,
                                                     const BodyAppearance& appearance) {
  return BodyRenderer(SkeletonFromJoints(joints), appearance).SegmentWidthsPx(joints, camera);
}

}  // namespace monocap
