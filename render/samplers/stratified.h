// Jittered stratification per pair of dimensions. For N samples per pixel the
// pair's unit square is cut into sx x sy cells, sx = floor(sqrt N),
// sy = ceil(N / sx); the N samples of a pass take N distinct cells, chosen by
// a hashed permutation that differs per pixel, dimension pair and pass, so
// dimensions do not correlate. When N is not sx * sy, fewer than sx cells stay
// empty per pass. Sample indices beyond N start a new pass (progressive and
// adaptive rendering). 1-D requests use N strata.
#pragma once

#include "render/samplers/sampler.h"

namespace kiln {

class StratifiedSampler final : public Sampler {
 public:
  StratifiedSampler(uint64_t seed, int spp);
  std::unique_ptr<Sampler> clone() const override;
  std::string name() const override { return "stratified"; }
  float get1D() override;
  Vec2 get2D() override;

 private:
  uint32_t sx_, sy_;
};

}  // namespace kiln
