#pragma once
// The world's random stream: xoshiro256** seeded by splitmix64.
//
// Why our own generator: the standard engines are portable but the standard
// distributions are not (libstdc++ and libc++ draw different numbers from the same
// engine), and the stream must be serialisable into a state blob. This one is tiny,
// fast, and gives the same numbers on every platform.

#include <array>
#include <cstdint>

namespace millipede {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }
  void reseed(std::uint64_t seed);
  std::uint64_t next_u64();
  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  std::array<std::uint64_t, 4> s{};
};

}  // namespace millipede
