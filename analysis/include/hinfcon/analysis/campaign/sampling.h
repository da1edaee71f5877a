#pragma once
// Deterministic designs on the unit cube [0, 1)^dim for campaigns (issue 19), implemented here so
// that a design is the same on every compiler and machine (no std:: distributions, whose output
// is implementation-defined):
//   latin_hypercube  n strata per axis, one point per stratum, uniform inside it; permutations
//                    and offsets from SplitMix64 seeded with `seed`;
//   sobol            the unscrambled Sobol sequence with the Joe–Kuo (new-joe-kuo-6.21201)
//                    direction numbers, dimensions 1..16, points skip .. skip + n − 1 (point 0 is
//                    the origin);
//   halton           the radical inverses in the first dim primes, indices skip + 1 .. skip + n.
// Each returns n points of dim coordinates. Throws ConfigError for dim out of range.
#include <cstdint>
#include <vector>

namespace hinfcon::campaign {

using UnitPoints = std::vector<std::vector<double>>;

// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit generator fully defined by its seed.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  // Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform on {0, …, n − 1} (n > 0), without modulo bias.
  std::uint64_t below(std::uint64_t n);

 private:
  std::uint64_t state_;
};

inline constexpr int kSobolMaxDim = 16;

UnitPoints latin_hypercube(int n, int dim, std::uint64_t seed);
UnitPoints sobol(int n, int dim, long skip = 0);
UnitPoints halton(int n, int dim, long skip = 0);

// The radical inverse of i in base b (van der Corput): digits of i mirrored about the point.
double radical_inverse(std::uint64_t i, int base);

}  // namespace hinfcon::campaign
