// Small deterministic noise and pattern helpers for the procedural textures
// of the synthetic renders (body_renderer.cc, background.cc).
//
// Conventions: inputs are texture coordinates in metres times a frequency
// (cycles per metre); outputs are in [0, 1]. Everything is a pure function of
// its arguments and a 32-bit seed, so renders are reproducible bit for bit.
#pragma once

#include <cmath>
#include <cstdint>

namespace monocap::procedural {

// A well-mixed 32-bit hash of two integers and a seed.
inline uint32_t Hash(int32_t x, int32_t y, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B9u;
  h ^= static_cast<uint32_t>(x) * 0x85EBCA6Bu;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<uint32_t>(y) * 0xC2B2AE35u;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

// Uniform in [0, 1).
inline float Hash01(int32_t x, int32_t y, uint32_t seed) {
  return static_cast<float>(Hash(x, y, seed) >> 8) * (1.0f / 16777216.0f);
}

inline float SmoothStep(float edge0, float edge1, float x) {
  float t = (x - edge0) / (edge1 - edge0);
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return t * t * (3 - 2 * t);
}

inline float Mix(float a, float b, float t) { return a + (b - a) * t; }

// Value noise: random values on the integer lattice, smoothly interpolated.
inline float ValueNoise(float x, float y, uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int32_t ix = static_cast<int32_t>(fx), iy = static_cast<int32_t>(fy);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const float a = Hash01(ix, iy, seed), b = Hash01(ix + 1, iy, seed);
  const float c = Hash01(ix, iy + 1, seed), d = Hash01(ix + 1, iy + 1, seed);
  return Mix(Mix(a, b, tx), Mix(c, d, tx), ty);
}

// Two or more octaves of value noise, normalised to [0, 1].
inline float Fbm(float x, float y, uint32_t seed, int octaves = 3) {
  float sum = 0, amplitude = 1, total = 0;
  for (int i = 0; i < octaves; ++i) {
    sum += amplitude * ValueNoise(x, y, seed + 101u * static_cast<uint32_t>(i));
    total += amplitude;
    amplitude *= 0.5f;
    x = x * 2.03f + 17.1f;
    y = y * 2.01f - 9.7f;
  }
  return sum / total;
}

// 1 inside a band of half-width `half` (same units as x) around every
// multiple of `period` shifted by `offset`, 0 outside, with soft edges of
// width `soft`.
inline float Bands(float x, float period, float offset, float half, float soft) {
  const float u = x / period - offset;
  const float d = std::fabs(u - std::floor(u + 0.5f)) * period;  // distance to the band centre
  return 1.0f - SmoothStep(half - soft, half + soft, d);
}

}  // namespace monocap::procedural
