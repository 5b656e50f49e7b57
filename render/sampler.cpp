#include "sampler.h"

#include "error.h"
#include "hash.h"

namespace kiln {

std::unique_ptr<Sampler> IndependentSampler::clone() const {
  return std::make_unique<IndependentSampler>(seed_);
}

float IndependentSampler::get1D() {
  return toUnitFloat(hashCombine(sampleHash_, dimension_++));
}

Vec2 IndependentSampler::get2D() {
  const float a = get1D();
  const float b = get1D();
  return {a, b};
}

std::vector<std::string> samplerNames() {
  return {"independent"};
}

std::unique_ptr<Sampler> createSampler(const std::string& name, uint64_t seed) {
  if (name == "independent") return std::make_unique<IndependentSampler>(seed);
  std::string known;
  for (auto& n : samplerNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown sampler \"" + name + "\"; known samplers: " + known);
}

}  // namespace kiln
