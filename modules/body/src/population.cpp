#include "tryon/body/population.h"

#include "tryon/core/errors.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace tryon::body {

namespace {

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0); }

// Standard normal by Box-Muller (one deviate per call, deterministic).
double normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

std::vector<PopulationMember> sample_population(int count, std::uint64_t seed) {
  if (count < 1 || count > 10000)
    throw InvalidInput("count = " + std::to_string(count) + " is outside the accepted range [1, 10000]");
  std::mt19937_64 rng(seed);
  std::vector<PopulationMember> out;
  out.reserve(count);
  while (static_cast<int>(out.size()) < count) {
    PopulationMember m;
    BodyParameters& p = m.parameters;
    for (int attempt = 0;; ++attempt) {
      p.height = std::min(1.98, std::max(1.50, 1.72 + 0.09 * normal(rng)));
      p.shoulder_width = p.height * (0.217 + 0.010 * normal(rng));
      p.arm_length = p.height * (0.311 + 0.008 * normal(rng));
      p.leg_length = p.height * (0.480 + 0.012 * normal(rng));
      p.chest_girth = p.height * (0.550 + 0.045 * normal(rng));
      p.waist_girth = p.chest_girth * (0.84 + 0.06 * normal(rng));
      p.hip_girth = p.height * (0.560 + 0.035 * normal(rng));
      try {
        check_body_parameters(p);
        break;
      } catch (const InvalidInput&) {
        if (attempt > 1000) throw;  // cannot happen with these distributions
      }
    }
    m.seed = rng() | 1u;  // non-zero: every member gets its own secondary shape
    out.push_back(m);
  }
  return out;
}

}  // namespace tryon::body
