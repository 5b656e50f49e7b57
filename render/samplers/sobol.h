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

 private:
  // The two scramble seeds of a dimension depend on (seed, pixel, dimension)
  // alone, and a pixel's samples are traced one after another: computed for a
  // pixel's first sample, they serve the rest. An entry is valid while its
  // stamp is that of the current pixel.
  struct Seeds {
    uint32_t shuffle = 0, scramble = 0, stamp = 0;
  };
  Seeds seeds(uint32_t dimension);
  // The same, where the entry is not yet valid (kept out of line).
  [[gnu::noinline]] Seeds freshSeeds(uint32_t dimension);
  // The sample index as the pair sees it (pairs after the first shuffle it).
  uint32_t pairIndex(uint32_t pair, uint32_t shuffle) const;
  static float point(uint32_t pairIndex, uint32_t dimension, uint32_t scramble);
  static constexpr uint32_t kCachedDimensions = 64;
  std::array<Seeds, kCachedDimensions> seeds_{};
  uint32_t stamp_ = 0, stampPixel_ = ~0u;
  // The last shuffled index and what it is a function of: two 1-D requests
  // in a row take the two values of one pair and shuffle its index once.
  struct LastPair {
    uint64_t index = ~0ull;
    uint32_t pixel = ~0u, pair = ~0u, shuffled = 0;
  } last_;
};

// The building blocks, exposed for the tests.
uint32_t sobolDimension(uint32_t index, int dim);  // dim 0 or 1, unscrambled
uint32_t nestedUniformScramble(uint32_t x, uint32_t seed);

}  // namespace kiln
