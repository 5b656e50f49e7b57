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
  float value(uint32_t dimension) const;
};

// The building blocks, exposed for the tests.
uint32_t sobolDimension(uint32_t index, int dim);  // dim 0 or 1, unscrambled
uint32_t nestedUniformScramble(uint32_t x, uint32_t seed);

}  // namespace kiln
