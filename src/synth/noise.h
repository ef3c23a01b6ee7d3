// Deterministic hashing, random numbers and band-limited value noise for the synthetic scene.
// Everything is computed here rather than with <random> so that a seed gives the same bytes with
// every standard library.
#pragma once

#include <cmath>
#include <cstdint>

namespace matchloc::synth {

// splitmix64's finaliser: a good 64-bit mix, used for seeds and per-object hashes.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline std::uint64_t hash_combine(std::uint64_t a, std::uint64_t b) { return mix64(a ^ mix64(b)); }

template <typename... Rest>
std::uint64_t hash_combine(std::uint64_t a, std::uint64_t b, Rest... rest) {
  return hash_combine(hash_combine(a, b), static_cast<std::uint64_t>(rest)...);
}

// A uniform number in [0, 1) from a hash.
inline double unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// A cheap 32-bit lattice hash for noise (called millions of times per frame): a linear mix of
// the coordinates, then a finaliser.
constexpr std::uint32_t kHashX = 0x8da6b343u, kHashY = 0xd8163841u, kHashSalt = 0xcb1ab31fu;

inline std::uint32_t finalise(std::uint32_t h) {
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  return h ^ (h >> 15);
}

inline std::uint32_t lattice_hash(std::int64_t x, std::int64_t y, std::uint32_t salt) {
  return finalise(static_cast<std::uint32_t>(x) * kHashX ^ static_cast<std::uint32_t>(y) * kHashY ^
                  salt * kHashSalt);
}

inline float to_unit_float(std::uint32_t h) {
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  double uniform() { return unit(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {  // Box-Muller; one value per call keeps the stream simple
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  bool chance(double p) { return uniform() < p; }

 private:
  std::uint64_t next() { return mix64(state_++); }
  std::uint64_t state_;
};

inline float smooth(float t) { return t * t * (3.0f - 2.0f * t); }
inline float clamp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }

// Value noise in [0, 1) with unit lattice spacing. Coordinates are doubles because the scene spans
// kilometres while the finest texture detail is a centimetre.
inline float value_noise(double x, double y, std::uint32_t salt) {
  const double fx = std::floor(x), fy = std::floor(y);
  const float tx = smooth(static_cast<float>(x - fx)), ty = smooth(static_cast<float>(y - fy));
  // The four corners' linear mixes differ by the x and y constants (unsigned wrap-around).
  const std::uint32_t base = static_cast<std::uint32_t>(static_cast<std::int64_t>(fx)) * kHashX;
  const std::uint32_t row = static_cast<std::uint32_t>(static_cast<std::int64_t>(fy)) * kHashY;
  const std::uint32_t s = salt * kHashSalt;
  const float a = to_unit_float(finalise(base ^ row ^ s));
  const float b = to_unit_float(finalise((base + kHashX) ^ row ^ s));
  const float c = to_unit_float(finalise(base ^ (row + kHashY) ^ s));
  const float d = to_unit_float(finalise((base + kHashX) ^ (row + kHashY) ^ s));
  const float bottom = a + (b - a) * tx, top = c + (d - c) * tx;
  return bottom + (top - bottom) * ty;
}

// Zero-mean fractal noise from `wavelength` (metres) down through `octaves` halvings, each
// `persistence` times as strong as the one before. Octaves finer than two footprints (the size
// of a pixel on the surface) fade out, so distant surfaces do not alias and keep the same mean
// brightness as near ones.
inline float fractal_noise(double x, double y, double wavelength, int octaves, double footprint,
                           std::uint32_t salt, float persistence = 0.6f) {
  float sum = 0.0f, amplitude = 1.0f;
  for (int k = 0; k < octaves; ++k, wavelength *= 0.5, amplitude *= persistence) {
    const float fade = clamp01(static_cast<float>(wavelength / footprint - 2.0) * 0.5f);
    if (fade <= 0.0f) break;
    const double f = 1.0 / wavelength;
    sum +=
        amplitude * fade * (value_noise(x * f, y * f, salt + static_cast<std::uint32_t>(k)) - 0.5f);
  }
  return sum;
}

// Coverage of the interval [lo, hi] by a pixel of width `footprint` centred at x: a box-filtered
// step that anti-aliases stripes, frames and markings.
inline float coverage(double x, double lo, double hi, double footprint) {
  const double inside = std::fmin(x - lo, hi - x);
  return clamp01(static_cast<float>(inside / footprint + 0.5));
}

// The same for a periodic pattern: coverage of [lo, hi] within each period, fading to the
// pattern's mean as the footprint approaches the period.
inline float periodic_coverage(double x, double period, double lo, double hi, double footprint) {
  const float mean = static_cast<float>((hi - lo) / period);
  const float blur = clamp01(static_cast<float>(footprint / period - 0.25) * 2.0f);
  if (blur >= 1.0f) return mean;
  const double r = x - period * std::floor(x / period);
  const float exact = coverage(r, lo, hi, footprint) + coverage(r - period, lo, hi, footprint) +
                      coverage(r + period, lo, hi, footprint);
  return exact + (mean - exact) * blur;
}

}  // namespace matchloc::synth
