#include "render/samplers/sampler.h"

#include <algorithm>

#include "render/core/error.h"

namespace kiln {

std::unique_ptr<Sampler> IndependentSampler::clone() const {
  return std::make_unique<IndependentSampler>(seed_, spp_);
}

float IndependentSampler::get1D() {
  return toUnitFloat(hashCombine(sampleHash_, dimension_++));
}

Vec2 IndependentSampler::get2D() {
  const float a = get1D();
  const float b = get1D();
  return {a, b};
}

float Sampler::nextStratified1D() {
  const uint32_t d = dimension_++;
  const uint64_t pass = index_ / uint64_t(spp_);
  const uint32_t k = uint32_t(index_ % uint64_t(spp_));
  const uint32_t stratum = permuteIndex(k, uint32_t(spp_), uint32_t(pixelDimensionHash(d, pass)));
  const float jitter = toUnitFloat(hashCombine(sampleHash_, d));
  return std::min((float(stratum) + jitter) / float(spp_), 0x1.fffffep-1f);
}

uint32_t permuteIndex(uint32_t i, uint32_t l, uint32_t p) {
  if (l <= 1) return 0;
  uint32_t w = l - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= p;
    i *= 0xe170893d;
    i ^= p >> 16;
    i ^= (i & w) >> 4;
    i ^= p >> 8;
    i *= 0x0929eb3f;
    i ^= p >> 23;
    i ^= (i & w) >> 1;
    i *= 1 | p >> 27;
    i *= 0x6935fa69;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3;
    i ^= (i & w) >> 2;
    i *= 0xc860a3df;
    i &= w;
    i ^= i >> 5;
  } while (i >= l);
  return (i + p) % l;
}

}  // namespace kiln
