// Latin hypercube sampling: in every dimension the N samples of a pass fall
// one per stratum of width 1/N, with an independent hashed permutation per
// pixel, dimension and pass (so pairs of dimensions are decorrelated), jittered
// within the stratum. Works for any N; indices beyond N start a new pass.
#pragma once

#include "render/samplers/sampler.h"

namespace kiln {

class LatinHypercubeSampler final : public Sampler {
 public:
  LatinHypercubeSampler(uint64_t seed, int spp) : Sampler(seed, spp) {}
  std::unique_ptr<Sampler> clone() const override;
  std::string name() const override { return "lhs"; }
  float get1D() override;
  Vec2 get2D() override;
};

}  // namespace kiln
