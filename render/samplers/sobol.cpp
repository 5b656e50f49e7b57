#include "render/samplers/sobol.h"

#include <immintrin.h>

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

// A value from its dimension's Sobol point bit-reversed, x: the scramble of
// sobolDimension(idx, k) is reverse(laineKarras(reverse of it)), and the two
// reversals in a row cancel, so they are left out.
KILN_HOT float scrambledPoint(uint32_t x, uint32_t scramble) {
  return float(reverseBits(laineKarras(x, scramble)) >> 8) * 0x1p-24f;
}

KILN_HOT float point(uint32_t idx, uint32_t d, uint32_t scramble) {
  return scrambledPoint(d % 2 == 0 ? idx : sobolSecondReversed(idx), scramble);
}

// The values of kBlock dimensions from their seeds (kBlock / 2 shuffles, one
// per pair): pairIndex and point for each, in loops without branches that the
// compiler vectorises; the first pair of the first block keeps the index.
// Built for AVX2 as well, chosen at load time where the processor has it (its
// 32-bit vector multiply); the integer results are the same on both.
[[gnu::target_clones("avx2", "default")]] void blockValues(uint32_t idx, bool firstBlock,
                                                           const uint32_t* shuffle,
                                                           const uint32_t* scramble, float* out) {
  constexpr uint32_t kPairs = SobolSampler::kBlock / 2;
  const uint32_t reversed = reverseBits(idx);
  uint32_t even[kPairs], odd[kPairs];
  for (uint32_t p = 0; p < kPairs; ++p) even[p] = reverseBits(laineKarras(reversed, shuffle[p]));
  if (firstBlock) even[0] = idx;
  for (uint32_t p = 0; p < kPairs; ++p) odd[p] = sobolSecondReversed(even[p]);
  for (uint32_t p = 0; p < kPairs; ++p) {
    out[2 * p] = scrambledPoint(even[p], scramble[2 * p]);
    out[2 * p + 1] = scrambledPoint(odd[p], scramble[2 * p + 1]);
  }
}

// The same with GFNI, whose affine byte transform reverses the bits of every
// byte in one instruction (a 32-bit reversal is then that and a byte
// shuffle), and AVX2's 32-bit multiplies: eight lanes at once.
#define KILN_GFNI [[gnu::target("avx2,gfni"), gnu::always_inline]] inline

KILN_GFNI __m256i splat(uint32_t v) {
  return _mm256_set1_epi32(int(v));
}

KILN_GFNI __m256i reverseBits8(__m256i x) {
  const __m256i byteOrder = _mm256_setr_epi8(3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12,
                                             3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12);
  return _mm256_gf2p8affine_epi64_epi8(_mm256_shuffle_epi8(x, byteOrder),
                                       _mm256_set1_epi64x(0x8040201008040201LL), 0);
}

KILN_GFNI __m256i laineKarras8(__m256i x, __m256i seed) {
  x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, splat(0x3d20adeau)));
  x = _mm256_add_epi32(x, seed);
  x = _mm256_mullo_epi32(x, _mm256_or_si256(_mm256_srli_epi32(seed, 16), splat(1)));
  x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, splat(0x05526c56u)));
  return _mm256_xor_si256(x, _mm256_mullo_epi32(x, splat(0x53a22864u)));
}

KILN_GFNI __m256i sobolSecondReversed8(__m256i x) {
  x = _mm256_xor_si256(x, _mm256_and_si256(_mm256_srli_epi32(x, 1), splat(0x55555555u)));
  x = _mm256_xor_si256(x, _mm256_and_si256(_mm256_srli_epi32(x, 2), splat(0x33333333u)));
  x = _mm256_xor_si256(x, _mm256_and_si256(_mm256_srli_epi32(x, 4), splat(0x0f0f0f0fu)));
  x = _mm256_xor_si256(x, _mm256_and_si256(_mm256_srli_epi32(x, 8), splat(0x00ff00ffu)));
  return _mm256_xor_si256(x, _mm256_and_si256(_mm256_srli_epi32(x, 16), splat(0x0000ffffu)));
}

[[gnu::target("avx2,gfni")]] void blockValuesGfni(uint32_t idx, bool firstBlock,
                                                  const uint32_t* shuffle, const uint32_t* scramble,
                                                  float* out) {
  __m256i even = reverseBits8(
      laineKarras8(splat(reverseBits(idx)), _mm256_loadu_si256((const __m256i*)shuffle)));
  if (firstBlock) even = _mm256_blend_epi32(even, splat(idx), 1);
  const __m256i odd = sobolSecondReversed8(even);
  // Interleaved as the dimensions are: pairs 0-3, then 4-7.
  const __m256i lo = _mm256_unpacklo_epi32(even, odd), hi = _mm256_unpackhi_epi32(even, odd);
  const __m256i x[2] = {_mm256_permute2x128_si256(lo, hi, 0x20),
                        _mm256_permute2x128_si256(lo, hi, 0x31)};
  for (int h = 0; h < 2; ++h) {
    const __m256i seed = _mm256_loadu_si256((const __m256i*)(scramble + 8 * h));
    const __m256i v = _mm256_srli_epi32(reverseBits8(laineKarras8(x[h], seed)), 8);
    _mm256_storeu_ps(out + 8 * h, _mm256_mul_ps(_mm256_cvtepi32_ps(v), _mm256_set1_ps(0x1p-24f)));
  }
}

#undef KILN_GFNI

using BlockValues = void (*)(uint32_t, bool, const uint32_t*, const uint32_t*, float*);

bool hasGfni() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("gfni");
}
const BlockValues kBlockValues = hasGfni() ? blockValuesGfni : blockValues;

}  // namespace

bool sobolUsesGfni() {
  return kBlockValues == blockValuesGfni;
}

void sobolBlockValues(uint32_t index, bool firstBlock, const uint32_t* shuffle,
                      const uint32_t* scramble, float* out, bool portable) {
  (portable ? blockValues : kBlockValues)(index, firstBlock, shuffle, scramble, out);
}

uint32_t sobolDimension(uint32_t index, int dim) {
  return reverseBits(dim == 0 ? index : sobolSecondReversed(index));
}

uint32_t nestedUniformScramble(uint32_t x, uint32_t seed) {
  return owenScramble(x, seed);
}

std::unique_ptr<Sampler> SobolSampler::clone() const {
  return std::make_unique<SobolSampler>(seed_, spp_);
}

void SobolSampler::newPixel() {
  stampPixel_ = pixel_;
  pixelHash_ = pixelHash();
  if (++stamp_ == 0) {  // wrapped: no block may keep an old stamp
    blockStamp_.fill(0);
    stamp_ = 1;
  }
}

void SobolSampler::fillBlock(uint32_t block) {
  if (pixel_ != stampPixel_) newPixel();
  const uint32_t first = block * kBlock;
  if (blockStamp_[block] != stamp_) {
    for (uint32_t d = first; d < first + kBlock; ++d)
      scramble_[d] = uint32_t(dimensionHash(pixelHash_, d, 0x0e));
    for (uint32_t p = first / 2; p < (first + kBlock) / 2; ++p)
      shuffle_[p] = uint32_t(dimensionHash(pixelHash_, p, 0x51));
    blockStamp_[block] = stamp_;
  }
  kBlockValues(uint32_t(index_), block == 0, &shuffle_[first / 2], &scramble_[first],
               values_.data());
  block_ = block;
  blockIndex_ = index_;
  blockPixel_ = pixel_;
}

float SobolSampler::deepValue(uint32_t d) {
  if (pixel_ != stampPixel_) newPixel();
  const uint32_t pair = d / 2;
  if (pair != last_.pair || index_ != last_.index || pixel_ != last_.pixel)
    last_ = {index_, pixel_, pair,
             owenScramble(uint32_t(index_), uint32_t(dimensionHash(pixelHash_, pair, 0x51)))};
  return point(last_.shuffled, d, uint32_t(dimensionHash(pixelHash_, d, 0x0e)));
}

KILN_HOT float SobolSampler::value(uint32_t d) {
  if (d >= kCachedDimensions) return deepValue(d);
  if (d / kBlock != block_ || index_ != blockIndex_ || pixel_ != blockPixel_) fillBlock(d / kBlock);
  return values_[d % kBlock];
}

float SobolSampler::get1D() {
  return value(dimension_++);
}

Vec2 SobolSampler::get2D() {
  if (dimension_ % 2) ++dimension_;  // a 2-D request takes a whole pair
  const uint32_t d = dimension_;
  dimension_ += 2;
  return {value(d), value(d + 1)};
}

#undef KILN_HOT

}  // namespace kiln
