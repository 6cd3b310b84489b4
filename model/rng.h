#pragma once

// A small seeded random generator: every random draw in the policy core comes from one
// of these, passed in explicitly. Streams derived from (seed, stream) are independent,
// so per-sample and per-step generators need no shared state.

#include <cstdint>
#include <random>

namespace sgad {

/// Seeded pseudo-random generator (mt19937_64 seeded through SplitMix64).
/// Deterministic for a given (seed, stream) with this standard library.
/// Not thread-safe: use one per thread or per sample.
class Rng {
 public:
  /// A generator for stream `stream` of `seed`; distinct pairs give unrelated sequences.
  explicit Rng(uint64_t seed = 0, uint64_t stream = 0) : engine_(Mix(seed, stream)) {}

  /// A standard normal draw N(0, 1).
  double Normal() { return normal_(engine_); }
  /// A uniform draw in [0, 1).
  double Uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(engine_); }
  /// A uniform integer in [0, n); n must be >= 1.
  int64_t UniformInt(int64_t n) {
    return std::uniform_int_distribution<int64_t>(0, n - 1)(engine_);
  }

  /// SplitMix64 of seed and stream: a well-mixed 64-bit seed for the engine.
  static uint64_t Mix(uint64_t seed, uint64_t stream) {
    uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

 private:
  std::mt19937_64 engine_;
  std::normal_distribution<double> normal_;
};

}  // namespace sgad
