#pragma once
// A population of mannequins in correspondence: parameter sets sampled around
// an adult distribution, every one accepted by check_body_parameters.
#include "tryon/body/mannequin.h"

#include <cstdint>
#include <vector>

namespace tryon::body {

struct PopulationMember {
  BodyParameters parameters;
  std::uint64_t seed = 0;  ///< the member's MannequinOptions::seed (secondary shape)
};

/// `count` members, deterministic in `seed` (portable: raw mt19937_64 output,
/// own normal deviates). Height ~ N(1.72, 0.09) m clipped to [1.50, 1.98];
/// the other parameters are proportions of the height (or of the chest) with
/// normal variation; a draw outside the accepted ranges is drawn again.
/// Throws InvalidInput unless 1 <= count <= 10000.
std::vector<PopulationMember> sample_population(int count, std::uint64_t seed);

}  // namespace tryon::body
