#pragma once
// One random engine type for the whole core, so a run is reproducible from one seed.
#include <cstdint>
#include <random>

namespace rcbc {

using Rng = std::mt19937_64;

// Derives independent, reproducible seeds (splitmix64) for sub-components from one run seed,
// e.g. deriveSeed(seed, 1) for the environment and deriveSeed(seed, 2) for the policy.
inline std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Uniform index in [0, n) from the engine (portable, unlike std::uniform_int_distribution).
inline int uniformIndex(Rng& rng, int n) { return static_cast<int>(rng() % static_cast<std::uint64_t>(n)); }

}  // namespace rcbc
