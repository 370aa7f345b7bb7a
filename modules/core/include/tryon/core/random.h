#pragma once
// Portable random deviates from raw std::mt19937_64 output: the standard
// library's distributions differ between implementations, so populations
// built from them would differ between machines.
#include <algorithm>
#include <cmath>
#include <random>

namespace tryon {

/// Uniform in [0, 1): the top 53 bits of one engine output.
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Standard normal by Box-Muller, one deviate per call (two engine outputs).
inline double standard_normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

/// mean + sd * N(0, 1), clamped to [lo, hi].
inline double clipped_normal(std::mt19937_64& rng, double mean, double sd, double lo, double hi) {
  return std::clamp(mean + sd * standard_normal(rng), lo, hi);
}

}  // namespace tryon
