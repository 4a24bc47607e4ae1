// Counter-based random streams for the sampler.
//
// Every random draw of a run comes from a stream identified by (seed, purpose, index), so a
// run is reproducible from its seed alone, parallel chains never share a stream, and a
// checkpoint needs only the counters, not a generator state. The generator is xoshiro256**
// (Blackman & Vigna 2018) seeded through splitmix64; the normal deviates use the polar
// Box-Muller method. Written here (not <random> distributions) because the standard library
// leaves the distribution algorithms implementation-defined, and a resumed run must repeat
// the same numbers bit for bit.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace sublens::sampler {

// ln L of a rejected point, and the start of every running maximum (a double, unlike INFINITY).
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// What a stream is used for; part of its identity so that streams never collide.
enum class StreamPurpose : std::uint64_t {
  kInitialLivePoints = 1,
  kChain = 2,
  kBound = 3,
  kResampleError = 4,
  kEqualWeight = 5,
  kCluster = 6,
  kScreen = 7,  // pipeline: an optimised search's screening draws
  kEnsemble = 8,  // sampler/ensemble.hpp: the posterior refinement
};

class Random {
 public:
  Random(std::uint64_t seed, StreamPurpose purpose, std::uint64_t index) {
    std::uint64_t mix = seed;
    mix = splitmix(mix) ^ (static_cast<std::uint64_t>(purpose) * 0x9e3779b97f4a7c15ULL);
    mix = splitmix(mix) ^ (index * 0xbf58476d1ce4e5b9ULL + 0x94d049bb133111ebULL);
    for (auto& word : state_) word = splitmix(mix);
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t shifted = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= shifted;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in (0, 1): safe to take the logarithm of.
  double uniform_open() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  // Uniform integer in [0, n) (n > 0), by rejection so every value is equally likely.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
    std::uint64_t value;
    do value = next();
    while (value >= limit);
    return value % n;
  }
  // Standard normal deviate (polar Box-Muller, the second deviate is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double x, y, s;
    do {
      x = 2.0 * uniform() - 1.0;
      y = 2.0 * uniform() - 1.0;
      s = x * x + y * y;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = y * factor;
    has_spare_ = true;
    return x * factor;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::uint64_t state_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace sublens::sampler
