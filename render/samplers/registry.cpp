// The sampler table: one row per sample pattern. Every sampler reads the
// scene's <sampler> sample_count and seed (scene.cpp).
#include <memory>

#include "render/samplers/lhs.h"
#include "render/samplers/sampler.h"
#include "render/samplers/sobol.h"
#include "render/samplers/stratified.h"

namespace kiln {

namespace {

template <class T>
std::unique_ptr<Sampler> make(uint64_t seed, int spp) {
  return std::make_unique<T>(seed, spp);
}

const std::vector<ParameterSpec> kShared = {
    {"sample_count", "integer", "4", ">= 1", "samples per pixel (--spp overrides it)"},
    {"seed", "integer", "0", ">= 0", "the random seed (--seed overrides it)"}};

std::vector<ParameterSpec> withJitter() {
  return withParameters(kShared, {{"jitter", "boolean", "true", "true",
                                   "jitter within each cell (Kiln always does)"}});
}

}  // namespace

const PluginTable<SamplerFactory>& samplerTable() {
  static const PluginTable<SamplerFactory> table(
      "sampler",
      {
          {{"independent", "independent uniform numbers (Mitsuba's independent)", kShared},
           make<IndependentSampler>},
          {{"stratified", "jittered strata per pair of dimensions", withJitter()},
           make<StratifiedSampler>},
          {{"lhs", "Latin hypercube: one sample per stratum in every dimension", kShared},
           make<LatinHypercubeSampler>},
          {{"sobol", "Owen-scrambled Sobol points (Mitsuba's ldsampler reads as sobol)", kShared},
           make<SobolSampler>},
      });
  return table;
}

std::vector<std::string> samplerNames() {
  return samplerTable().names();
}

std::unique_ptr<Sampler> createSampler(const std::string& name, uint64_t seed, int spp) {
  return samplerTable().find(name).create(seed, spp);
}

}  // namespace kiln
