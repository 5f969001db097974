// Counter-based random numbers (as in HOOMD-blue): a value is a pure function of
// (seed, stream, counter, grain id), so results do not depend on the order in
// which threads draw them and a run is fixed by its seed.
//
// The mixing function is SplitMix64 (Steele, Lea, Flood 2014), applied to a
// combination of the four keys; it passes BigCrush when used as a counter hash.
#pragma once

#include <cmath>
#include <cstdint>

namespace packwave {

/// Named streams so that different uses of one seed never share numbers.
enum class RngStream : std::uint64_t {
  GasPositions = 1,
  GasRadii = 2,
  MixingVelocities = 3,
  LaboratoryDiameters = 4,
  LaboratoryPositions = 5,
  Test = 99,
};

[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31U);
}

/// 64 random bits keyed by (seed, stream, counter, id).
[[nodiscard]] constexpr std::uint64_t random_bits(std::uint64_t seed, RngStream stream, std::uint64_t counter,
                                                  std::uint64_t id) {
  std::uint64_t h = splitmix64(seed);
  h = splitmix64(h ^ static_cast<std::uint64_t>(stream));
  h = splitmix64(h ^ counter);
  return splitmix64(h ^ id);
}

/// Uniform double in [0, 1) with 53 random bits.
[[nodiscard]] inline double random_uniform(std::uint64_t seed, RngStream stream, std::uint64_t counter,
                                           std::uint64_t id) {
  return double(random_bits(seed, stream, counter, id) >> 11U) * 0x1.0p-53;
}

/// Standard normal deviate (Box-Muller on two keyed uniforms).
[[nodiscard]] inline double random_normal(std::uint64_t seed, RngStream stream, std::uint64_t counter,
                                          std::uint64_t id) {
  const double u1 = 1.0 - random_uniform(seed, stream, 2 * counter, id);  // (0,1]
  const double u2 = random_uniform(seed, stream, 2 * counter + 1, id);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace packwave
