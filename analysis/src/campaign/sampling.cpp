#include "hinfcon/analysis/campaign/sampling.h"

#include <array>
#include <string>

#include "hinfcon/common/error.h"

namespace hinfcon::campaign {

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t SplitMix64::below(std::uint64_t n) {
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;  // reject the incomplete last block
  for (;;) {
    const std::uint64_t r = next();
    if (r < limit) return r % n;
  }
}

namespace {

void check_dim(const char* design, int n, int dim, int max_dim) {
  if (n < 1) throw ConfigError(std::string(design) + ": expected at least 1 point, got " +
                               std::to_string(n));
  if (dim < 1 || dim > max_dim)
    throw ConfigError(std::string(design) + ": expected 1.." + std::to_string(max_dim) +
                      " dimensions, got " + std::to_string(dim));
}

// Joe–Kuo new-joe-kuo-6.21201, dimensions 2..16: degree s, coefficients a, initial m_1..m_s.
struct SobolRow {
  int s;
  unsigned a;
  std::array<unsigned, 6> m;
};
constexpr SobolRow kSobolRows[kSobolMaxDim - 1] = {
    {1, 0, {1}},          {2, 1, {1, 3}},        {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},    {4, 1, {1, 1, 3, 3}},  {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},   {5, 4, {1, 1, 5, 5, 5}},    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},   {5, 13, {1, 1, 1, 3, 11}},  {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}}, {6, 13, {1, 1, 1, 15, 21, 21}}, {6, 16, {1, 3, 1, 13, 27, 49}}};

constexpr int kSobolBits = 32;

// Direction numbers v_1..v_32 of dimension d (0-based), scaled by 2^32.
std::array<std::uint32_t, kSobolBits> sobol_directions(int d) {
  std::array<std::uint32_t, kSobolBits> v{};
  if (d == 0) {
    for (int i = 0; i < kSobolBits; ++i) v[i] = 1u << (kSobolBits - 1 - i);
    return v;
  }
  const SobolRow& r = kSobolRows[d - 1];
  for (int i = 0; i < r.s; ++i) v[i] = r.m[i] << (kSobolBits - 1 - i);
  for (int i = r.s; i < kSobolBits; ++i) {
    v[i] = v[i - r.s] ^ (v[i - r.s] >> r.s);
    for (int k = 1; k < r.s; ++k)
      if ((r.a >> (r.s - 1 - k)) & 1u) v[i] ^= v[i - k];
  }
  return v;
}

}  // namespace

UnitPoints latin_hypercube(int n, int dim, std::uint64_t seed) {
  check_dim("latin hypercube", n, dim, 1000);
  SplitMix64 rng(seed);
  UnitPoints p(n, std::vector<double>(dim));
  std::vector<int> perm(n);
  for (int d = 0; d < dim; ++d) {
    for (int i = 0; i < n; ++i) perm[i] = i;
    for (int i = n - 1; i > 0; --i)  // Fisher–Yates
      std::swap(perm[i], perm[rng.below(static_cast<std::uint64_t>(i) + 1)]);
    for (int i = 0; i < n; ++i) p[i][d] = (perm[i] + rng.uniform()) / n;
  }
  return p;
}

UnitPoints sobol(int n, int dim, long skip) {
  check_dim("sobol", n, dim, kSobolMaxDim);
  if (skip < 0 || skip + n > (1L << 31))
    throw ConfigError("sobol: the indices must lie in 0..2^31, got skip " + std::to_string(skip));
  std::vector<std::array<std::uint32_t, kSobolBits>> v;
  for (int d = 0; d < dim; ++d) v.push_back(sobol_directions(d));
  UnitPoints p(n, std::vector<double>(dim));
  for (int i = 0; i < n; ++i) {
    const std::uint64_t index = static_cast<std::uint64_t>(skip + i);
    for (int d = 0; d < dim; ++d) {
      std::uint32_t x = 0;  // x = XOR of v_k over the set bits k of the index
      for (int k = 0; k < kSobolBits; ++k)
        if ((index >> k) & 1u) x ^= v[d][k];
      p[i][d] = static_cast<double>(x) * 0x1.0p-32;
    }
  }
  return p;
}

double radical_inverse(std::uint64_t i, int base) {
  double inv = 1.0 / base, f = inv, r = 0.0;
  while (i > 0) {
    r += f * static_cast<double>(i % base);
    i /= base;
    f *= inv;
  }
  return r;
}

UnitPoints halton(int n, int dim, long skip) {
  static constexpr int kPrimes[] = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53,
                                    59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103, 107, 109, 113};
  constexpr int kMax = sizeof kPrimes / sizeof kPrimes[0];
  check_dim("halton", n, dim, kMax);
  if (skip < 0) throw ConfigError("halton: skip must be >= 0, got " + std::to_string(skip));
  UnitPoints p(n, std::vector<double>(dim));
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < dim; ++d)
      p[i][d] = radical_inverse(static_cast<std::uint64_t>(skip + i + 1), kPrimes[d]);
  return p;
}

}  // namespace hinfcon::campaign
