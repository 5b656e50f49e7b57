// Sample generators. A sampler is told which (pixel, sample index) it serves and
// hands out successive dimensions; the values are a pure function of
// (seed, pixel, sample index, dimension) so the image is reproducible bitwise.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hash.h"
#include "math.h"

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
  }
  virtual float get1D() = 0;
  virtual Vec2 get2D() = 0;

  uint64_t seed() const { return seed_; }

 protected:
  explicit Sampler(uint64_t seed) : seed_(seed) {}
  uint64_t seed_;
  uint32_t pixel_ = 0;
  uint64_t index_ = 0;
  uint32_t dimension_ = 0;
  uint64_t sampleHash_ = 0;  // of (seed, pixel, index): dimensions hash from it
};

// Uniform random numbers: each dimension hashed independently.
class IndependentSampler final : public Sampler {
 public:
  explicit IndependentSampler(uint64_t seed) : Sampler(seed) {}
  std::unique_ptr<Sampler> clone() const override;
  std::string name() const override { return "independent"; }
  float get1D() override;
  Vec2 get2D() override;
};

std::vector<std::string> samplerNames();
// Throws kiln::Error for an unknown name, listing the known ones.
std::unique_ptr<Sampler> createSampler(const std::string& name, uint64_t seed);

// Which half buffer a sample belongs to, decided by its index alone so that it
// survives adaptive sampling and sharding: the parity of the index's popcount
// (Thue-Morse). Each aligned block of 2^k samples splits evenly, and for
// (0,m,2)-sequences each half of such a block is itself stratified, which plain
// even/odd parity is not.
inline int halfOfSample(uint64_t sampleIndex) {
  return __builtin_popcountll(sampleIndex) & 1;
}

}  // namespace kiln
