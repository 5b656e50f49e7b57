#include "render/samplers/lhs.h"

namespace kiln {

std::unique_ptr<Sampler> LatinHypercubeSampler::clone() const {
  return std::make_unique<LatinHypercubeSampler>(seed_, spp_);
}

float LatinHypercubeSampler::get1D() {
  return nextStratified1D();
}

Vec2 LatinHypercubeSampler::get2D() {
  const float a = get1D();
  const float b = get1D();
  return {a, b};
}

}  // namespace kiln
