#include "render/samplers/sobol.h"

#include <array>

namespace kiln {

namespace {

uint32_t reverseBits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

// Direction numbers of Sobol's second dimension (primitive polynomial x + 1):
// m_0 = 1, m_j = m_(j-1) xor 2 m_(j-1); v_j = m_j << (31 - j).
constexpr std::array<uint32_t, 32> makeDirections() {
  std::array<uint32_t, 32> v{};
  uint32_t m = 1;
  for (int j = 0; j < 32; ++j) {
    v[size_t(j)] = m << (31 - j);
    m ^= m << 1;
  }
  return v;
}
constexpr std::array<uint32_t, 32> kDirections = makeDirections();

// Burley's improved Laine-Karras hash: each output bit depends only on the
// input bits below it, so applied to bit-reversed values it is an Owen scramble.
uint32_t laineKarras(uint32_t x, uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

}  // namespace

uint32_t sobolDimension(uint32_t index, int dim) {
  if (dim == 0) return reverseBits(index);
  uint32_t r = 0;
  for (int j = 0; index; index >>= 1, ++j)
    if (index & 1) r ^= kDirections[size_t(j)];
  return r;
}

uint32_t nestedUniformScramble(uint32_t x, uint32_t seed) {
  return reverseBits(laineKarras(reverseBits(x), seed));
}

std::unique_ptr<Sampler> SobolSampler::clone() const {
  return std::make_unique<SobolSampler>(seed_, spp_);
}

float SobolSampler::value(uint32_t d) const {
  const uint32_t pair = d / 2;
  uint32_t idx = uint32_t(index_);
  if (pair > 0) idx = nestedUniformScramble(idx, uint32_t(pixelDimensionHash(pair, 0x51)));
  const uint32_t v =
      nestedUniformScramble(sobolDimension(idx, int(d % 2)), uint32_t(pixelDimensionHash(d, 0x0e)));
  return float(v >> 8) * 0x1p-24f;
}

float SobolSampler::get1D() {
  return value(dimension_++);
}

Vec2 SobolSampler::get2D() {
  if (dimension_ % 2) ++dimension_;  // a 2-D request takes a whole pair
  const Vec2 r{value(dimension_), value(dimension_ + 1)};
  dimension_ += 2;
  return r;
}

}  // namespace kiln
