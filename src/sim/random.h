// SPDX-License-Identifier: BSD-3-Clause
//
// Portable, seedable randomness for the simulator. The standard library's
// distributions differ between implementations; these do not, so a seed
// gives the same kitchen and the same bytes everywhere.
#pragma once

#include <cmath>
#include <cstdint>

namespace somkb::sim::internal {

// SplitMix64 finaliser: a good 64-bit hash of one word.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Hash of several words, for per-pixel noise that needs no state.
inline uint64_t Hash(uint64_t a, uint64_t b, uint64_t c = 0, uint64_t d = 0) {
  return Mix64(Mix64(Mix64(Mix64(a) ^ b) ^ c) ^ d);
}

// Uniform in [0, 1) from a hash.
inline double HashUnit(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// Standard normal from two hashes (Box-Muller).
inline double HashGauss(uint64_t h1, uint64_t h2) {
  double u1 = HashUnit(h1);
  double u2 = HashUnit(h2);
  if (u1 < 1e-300) u1 = 1e-300;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// A small sequential generator (SplitMix64 stream).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    state_ += 0x9E3779B97F4A7C15ull;
    return Mix64(state_);
  }
  double Unit() { return HashUnit(Next()); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  // An integer in [0, n).
  int Index(int n) { return n <= 0 ? 0 : static_cast<int>(Next() % static_cast<uint64_t>(n)); }
  bool Chance(double p) { return Unit() < p; }
  double Gauss() { return HashGauss(Next(), Next()); }

 private:
  uint64_t state_;
};

}  // namespace somkb::sim::internal
