// Deterministic random numbers for the simulator. std::mt19937_64 is fully
// specified by the C++ standard, but the std:: distributions are not, so the
// simulator draws uniforms and Gaussians itself: the same seed gives the same
// numbers with any standard library, which keeps recorded data sets
// byte-identical across toolchains.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace signmap::sim {

// splitmix64 finaliser: a well-mixed 64-bit hash, used to derive independent
// streams (per sensor, per frame) from one user seed.
inline uint64_t MixSeed(uint64_t a, uint64_t b = 0, uint64_t c = 0) {
  uint64_t z = a + 0x9E3779B97F4A7C15ULL * (b + 1) + 0xBF58476D1CE4E5B9ULL * (c + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// A seeded generator (named apart from textures.h's Rng, which the camera
// uses). Not thread-safe; make one per thread or per call.
class SeededRng {
 public:
  explicit SeededRng(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Standard normal (Box–Muller; the second value is cached).
  double Gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

  // Normal with the given standard deviation (0 → exactly 0).
  double Gaussian(double stddev) { return stddev > 0.0 ? stddev * Gaussian() : 0.0; }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace signmap::sim
