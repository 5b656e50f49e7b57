// Owen-scrambled Sobol points (Burley 2020, "Practical Hash-based Owen
// Scrambling"). Dimensions are taken in pairs from the first two Sobol
// dimensions, a (0,2)-sequence; each value gets a nested uniform (Owen)
// scramble seeded by (seed, pixel, dimension), which decorrelates pixels and
// keeps every net property. Pairs after the first also shuffle the index by a
// nested uniform scramble seeded per (pixel, pair), so pairs do not correlate;
// the shuffle permutes within aligned power-of-two blocks, so the first 2^m
// samples of any pair are still a (0,m,2)-net. Any sample count works: a count
// that is not a power of two is a prefix of a well-distributed sequence, not a
// net. The first pair (the pixel filter's film position) keeps the index
// order, so its half buffers (halfOfSample) are (1, m-1, 2)-nets.
#pragma once

#include <array>

#include "render/samplers/sampler.h"

namespace kiln {

class SobolSampler final : public Sampler {
 public:
  SobolSampler(uint64_t seed, int spp) : Sampler(seed, spp) {}
  std::unique_ptr<Sampler> clone() const override;
  std::string name() const override { return "sobol"; }
  float get1D() override;
  Vec2 get2D() override;

  // Dimensions whose values are computed together (fillBlock).
  static constexpr uint32_t kBlock = 16;

 private:
  // Dimension d's value for the current sample.
  float value(uint32_t d);
  // The values of the first kCachedDimensions dimensions are computed a block
  // at a time: each is a chain of dependent bit reversals, hashes and
  // multiplies, and a block's chains are independent of one another, so the
  // processor and the compiler's vector units run them side by side. The
  // block of dimensions [block_ * kBlock, + kBlock) holds the values of
  // sample blockIndex_ of pixel blockPixel_.
  [[gnu::noinline]] void fillBlock(uint32_t block);
  // Dimensions past those, one at a time.
  [[gnu::noinline]] float deepValue(uint32_t d);
  // Starts the seeds of a new pixel.
  void newPixel();
  static constexpr uint32_t kCachedDimensions = 64, kBlocks = kCachedDimensions / kBlock;
  std::array<float, kBlock> values_{};
  uint64_t blockIndex_ = ~0ull;
  uint32_t blockPixel_ = ~0u, block_ = ~0u;
  // A dimension's scramble seed and its pair's shuffle seed depend on (seed,
  // pixel, dimension) alone, and a pixel's samples are traced one after
  // another: computed for a pixel's first sample, they serve the rest. A
  // block's seeds are valid while its stamp is the current pixel's.
  std::array<uint32_t, kCachedDimensions / 2> shuffle_{};
  std::array<uint32_t, kCachedDimensions> scramble_{};
  std::array<uint32_t, kBlocks> blockStamp_{};
  uint32_t stamp_ = 0, stampPixel_ = ~0u;
  uint64_t pixelHash_ = 0;  // pixelHash() of stampPixel_
  // The last shuffled index past the cached dimensions and what it is a
  // function of: two 1-D requests in a row take the two values of one pair
  // and shuffle its index once.
  struct LastPair {
    uint64_t index = ~0ull;
    uint32_t pixel = ~0u, pair = ~0u, shuffled = 0;
  } last_;
};

// The building blocks, exposed for the tests.
uint32_t sobolDimension(uint32_t index, int dim);  // dim 0 or 1, unscrambled
uint32_t nestedUniformScramble(uint32_t x, uint32_t seed);
// The values of dimensions [0, kBlock) of a block from the pairs' shuffle
// seeds and the dimensions' scramble seeds, as the sampler computes them (with
// GFNI and AVX2 where the processor has both: sobolUsesGfni) or by the
// portable code.
void sobolBlockValues(uint32_t index, bool firstBlock, const uint32_t* shuffle,
                      const uint32_t* scramble, float* out, bool portable = false);
bool sobolUsesGfni();

}  // namespace kiln
