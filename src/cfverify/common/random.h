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
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "cfverify/common/hash.h"

namespace cfverify {

// A stable 64-bit mix (splitmix64's finalizer), for deriving independent seeds from a seed and
// a task's identity. Never std::hash: it differs between libraries.
inline std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The seeds of the tasks' own random streams, derived from the run's seed and the task's
// identity, so that a task draws the same numbers whatever thread or order it runs in. Two
// forms, kept because every graph and verdict so far was drawn with them:
// - MixSeed(seed, a, b): verification, a task named by integers (node id; from id, to id).
// - StreamSeed(seed, what, x, y): generation, a task named by strings (a kind of task and the
//   CFs or indices it is about); each string ends with a 0xff separator, so that ("ab", "c")
//   and ("a", "bc") differ.
inline std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0) {
  return SplitMix64(SplitMix64(SplitMix64(seed) ^ a) ^ b);
}

inline std::uint64_t StreamSeed(std::uint64_t seed, std::string_view what, std::string_view x,
                                std::string_view y = {}) {
  const std::string seed_text = std::to_string(seed);
  Fnv1aHash h;
  for (const std::string_view part : {std::string_view(seed_text), what, x, y}) {
    h.AddBytes(part);
    h.AddByte(0xff);
  }
  return SplitMix64(h.value());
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
