#pragma once

// Portable random draws from an explicitly passed generator (docs/reliability.md,
// "Determinism"). std::mt19937_64's raw output is specified by the standard, the
// distributions of <random> are not: these helpers use only the raw output, so the same seed
// gives the same numbers with every standard library.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include <Eigen/Core>

namespace cfverify {

// A stable 64-bit mix (splitmix64's finalizer), for deriving independent seeds from a seed and
// a task's identity. Never std::hash: it differs between libraries.
inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from the generator's top 53 bits.
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Uniform on the unit sphere (z uniform in [-1, 1], azimuth uniform).
inline Eigen::Vector3d RandomUnitVector(std::mt19937_64& rng) {
  const double z = 2.0 * Uniform01(rng) - 1.0;
  const double phi = 2.0 * std::numbers::pi * Uniform01(rng);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace cfverify
