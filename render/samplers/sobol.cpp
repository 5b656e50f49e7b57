#include "render/samplers/sobol.h"

namespace kiln {

namespace {

// The helpers are forced inline: GCC keeps them as calls, and they are most
// of a sample's cost.
#define KILN_HOT [[gnu::always_inline]] inline

// The bytes swapped in one instruction, then the bits within each byte.
KILN_HOT uint32_t reverseBits(uint32_t x) {
  x = __builtin_bswap32(x);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  return ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
}

// Sobol's second dimension (primitive polynomial x + 1) bit-reversed: its
// generator is the Pascal matrix mod 2, whose entry (q, j) is 1 when the bits
// of q are a subset of those of j (Lucas' theorem). Bit q of the result is
// then the XOR of the index bits j that contain q: a superset transform in
// five shift-and-mask steps instead of a branch per index bit.
KILN_HOT uint32_t sobolSecondReversed(uint32_t i) {
  i ^= (i >> 1) & 0x55555555u;
  i ^= (i >> 2) & 0x33333333u;
  i ^= (i >> 4) & 0x0f0f0f0fu;
  i ^= (i >> 8) & 0x00ff00ffu;
  i ^= (i >> 16) & 0x0000ffffu;
  return i;
}

// Burley's improved Laine-Karras hash: each output bit depends only on the
// input bits below it, so applied to bit-reversed values it is an Owen scramble.
KILN_HOT uint32_t laineKarras(uint32_t x, uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

KILN_HOT uint32_t owenScramble(uint32_t x, uint32_t seed) {
  return reverseBits(laineKarras(reverseBits(x), seed));
}

}  // namespace

uint32_t sobolDimension(uint32_t index, int dim) {
  return reverseBits(dim == 0 ? index : sobolSecondReversed(index));
}

uint32_t nestedUniformScramble(uint32_t x, uint32_t seed) {
  return owenScramble(x, seed);
}

std::unique_ptr<Sampler> SobolSampler::clone() const {
  return std::make_unique<SobolSampler>(seed_, spp_);
}

SobolSampler::Seeds SobolSampler::freshSeeds(uint32_t d) {
  const auto fresh = [&](uint32_t stamp) -> Seeds {
    return {uint32_t(pixelDimensionHash(d / 2, 0x51)), uint32_t(pixelDimensionHash(d, 0x0e)),
            stamp};
  };
  if (d >= kCachedDimensions) return fresh(0);
  if (pixel_ != stampPixel_) {
    stampPixel_ = pixel_;
    if (++stamp_ == 0) {  // wrapped: no entry may keep an old stamp
      seeds_.fill({});
      stamp_ = 1;
    }
  }
  Seeds& e = seeds_[d];
  if (e.stamp != stamp_) e = fresh(stamp_);
  return e;
}

KILN_HOT SobolSampler::Seeds SobolSampler::seeds(uint32_t d) {
  if (d < kCachedDimensions && pixel_ == stampPixel_ && seeds_[d].stamp == stamp_) return seeds_[d];
  return freshSeeds(d);
}

KILN_HOT uint32_t SobolSampler::pairIndex(uint32_t pair, uint32_t shuffle) const {
  const uint32_t idx = uint32_t(index_);
  return pair > 0 ? owenScramble(idx, shuffle) : idx;
}

// The scramble of sobolDimension(idx, k) is reverse(laineKarras(reverse of
// it)); the two reversals in a row cancel, so they are left out.
KILN_HOT float SobolSampler::point(uint32_t idx, uint32_t d, uint32_t scramble) {
  const uint32_t x = d % 2 == 0 ? idx : sobolSecondReversed(idx);
  return float(reverseBits(laineKarras(x, scramble)) >> 8) * 0x1p-24f;
}

float SobolSampler::get1D() {
  const uint32_t d = dimension_++;
  const Seeds s = seeds(d);
  const uint32_t pair = d / 2;
  if (pair != last_.pair || index_ != last_.index || pixel_ != last_.pixel)
    last_ = {index_, pixel_, pair, pairIndex(pair, s.shuffle)};
  return point(last_.shuffled, d, s.scramble);
}

// Both values of a pair share its shuffled index.
Vec2 SobolSampler::get2D() {
  if (dimension_ % 2) ++dimension_;  // a 2-D request takes a whole pair
  const uint32_t d = dimension_;
  dimension_ += 2;
  const Seeds a = seeds(d), b = seeds(d + 1);
  const uint32_t idx = pairIndex(d / 2, a.shuffle);
  return {point(idx, d, a.scramble), point(idx, d + 1, b.scramble)};
}

#undef KILN_HOT

}  // namespace kiln
