#include "render/samplers/stratified.h"

#include <cmath>

namespace kiln {

StratifiedSampler::StratifiedSampler(uint64_t seed, int spp) : Sampler(seed, spp) {
  sx_ = std::max(1u, uint32_t(std::floor(std::sqrt(double(spp_)))));
  sy_ = (uint32_t(spp_) + sx_ - 1) / sx_;
}

std::unique_ptr<Sampler> StratifiedSampler::clone() const {
  return std::make_unique<StratifiedSampler>(seed_, spp_);
}

float StratifiedSampler::get1D() {
  return nextStratified1D();
}

Vec2 StratifiedSampler::get2D() {
  const uint32_t d = dimension_;
  dimension_ += 2;
  const uint64_t pass = index_ / uint64_t(spp_);
  const uint32_t k = uint32_t(index_ % uint64_t(spp_));
  const uint32_t cells = sx_ * sy_;
  const uint32_t cell = permuteIndex(k, cells, uint32_t(pixelDimensionHash(d, pass)));
  const uint64_t h = hashCombine(sampleHash_, d);
  const float jx = toUnitFloat(h), jy = toUnitFloat(mix64(h));
  return {std::min((float(cell % sx_) + jx) / float(sx_), 0x1.fffffep-1f),
          std::min((float(cell / sx_) + jy) / float(sy_), 0x1.fffffep-1f)};
}

}  // namespace kiln
