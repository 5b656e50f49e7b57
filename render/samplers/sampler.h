// Sample generators. A sampler is told which (pixel, sample index) it serves and
// hands out successive dimensions; every value is a pure function of
// (seed, pixel, sample index, dimension), so the image is reproducible bitwise
// whatever the thread count, tile order or sharding.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/core/hash.h"
#include "render/core/math.h"
#include "render/core/plugin_table.h"

namespace kiln {

class Sampler {
 public:
  virtual ~Sampler() = default;
  // A fresh sampler of the same kind and settings, for another thread.
  virtual std::unique_ptr<Sampler> clone() const = 0;
  virtual std::string name() const = 0;

  void startSample(uint32_t pixelIndex, uint64_t sampleIndex) {
    pixel_ = pixelIndex;
    index_ = sampleIndex;
    dimension_ = 0;
    sampleHash_ = hash4(seed_, pixelIndex, sampleIndex, 0);
    currentSampleKey = sampleHash_;
  }
  virtual float get1D() = 0;
  virtual Vec2 get2D() = 0;

  uint64_t seed() const { return seed_; }
  // The per-pixel sample count the pattern is built for (stratified, lhs).
  int samplesPerPixel() const { return spp_; }

 protected:
  Sampler(uint64_t seed, int spp) : seed_(seed), spp_(spp < 1 ? 1 : spp) {}
  // A hash of (seed, pixel, dimension, extra), the same for every sample.
  uint64_t pixelDimensionHash(uint32_t dimension, uint64_t extra = 0) const {
    return dimensionHash(pixelHash(), dimension, extra);
  }
  // The same in two steps, hash4's first levels and its last two, for a
  // sampler that draws many dimensions of one pixel.
  uint64_t pixelHash() const {
    return hashCombine(mix64((seed_ ^ 0x5bd1e995ULL) + 0x632be59bd9b4e019ULL), pixel_);
  }
  static uint64_t dimensionHash(uint64_t pixelHash, uint32_t dimension, uint64_t extra) {
    return hashCombine(hashCombine(pixelHash, (uint64_t(dimension) << 32) | 0x9e37U), extra);
  }
  // The next dimension, one sample per stratum of width 1/spp in each pass of
  // spp samples: a hashed permutation of the strata, jittered.
  float nextStratified1D();
  uint64_t seed_;
  int spp_;
  uint32_t pixel_ = 0;
  uint64_t index_ = 0;
  uint32_t dimension_ = 0;
  uint64_t sampleHash_ = 0;  // of (seed, pixel, index): dimensions hash from it
};

// Uniform random numbers: each dimension hashed independently.
class IndependentSampler final : public Sampler {
 public:
  IndependentSampler(uint64_t seed, int spp) : Sampler(seed, spp) {}
  std::unique_ptr<Sampler> clone() const override;
  std::string name() const override { return "independent"; }
  float get1D() override;
  Vec2 get2D() override;
};

// The sampler table (samplers/registry.cpp).
using SamplerFactory = std::unique_ptr<Sampler> (*)(uint64_t seed, int spp);
const PluginTable<SamplerFactory>& samplerTable();
std::vector<std::string> samplerNames();
// What `--sampler best` names: the sampler with the lowest error per second of
// whole render on every shared scene where one ranks the samplers
// (docs/speed.md).
inline constexpr const char* kBestSampler = "sobol";
// Throws kiln::Error for an unknown name, listing the known ones. `spp` is the
// per-pixel sample count that stratified patterns are built for.
std::unique_ptr<Sampler> createSampler(const std::string& name, uint64_t seed, int spp);

// Bits j of the sample index with j mod 3 != 2. Their parity splits the samples
// into the two half buffers (see halfOfSample).
inline constexpr uint64_t kHalfMask = 0xb6db6db6db6db6dbULL;

// Which half buffer a sample belongs to, decided by its index alone so that it
// survives adaptive sampling and sharding: the parity of (index & kHalfMask).
// Bit 0 is in the mask, so every aligned block of 2^k >= 2 samples splits
// evenly. Chosen so that for the Sobol (0,2)-sequence each half of every
// aligned block of 2^m points is a (1, m-1, 2)-net (checked for m <= 13 in
// tests/test_sampler.cpp), where even/odd parity leaves every x below 1/2 in
// one half and popcount parity degrades to t = m - 1.
inline int halfOfSample(uint64_t sampleIndex) {
  return __builtin_popcountll(sampleIndex & kHalfMask) & 1;
}

// Kensler's hashed permutation of [0, n): element i of the permutation
// selected by `seed`, by cycle-walking a bijection on the next power of two.
uint32_t permuteIndex(uint32_t i, uint32_t n, uint32_t seed);

}  // namespace kiln
