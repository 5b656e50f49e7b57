// The integrator table: one row per integrator. The parameters every
// integrator shares (max_depth and Russian roulette) are read here.
#include <memory>

#include "render/integrators/bdpt.h"
#include "render/integrators/bsdf_sampling.h"
#include "render/integrators/direct.h"
#include "render/integrators/emit_reflect.h"
#include "render/integrators/integrator.h"
#include "render/integrators/mlt.h"
#include "render/integrators/naive.h"
#include "render/integrators/nee.h"
#include "render/integrators/path.h"
#include "render/scene/scene_xml.h"

namespace kiln {

namespace {

template <class T>
std::unique_ptr<Integrator> make(const PluginNode&) {
  return std::make_unique<T>();
}

const std::vector<ParameterSpec> kShared = {
    {"max_depth", "integer", "-1", "-1 or >= 1",
     "longest path in segments (Mitsuba's meaning: 1 = emitters seen directly, 2 = direct "
     "light, -1 = unlimited)"},
    {"rr_depth", "integer", "5", ">= 1", "bounces before throughput Russian roulette starts"},
    {"rr_mode", "string", "throughput", "throughput, threshold",
     "throughput: continue with probability min(max(weight), 1) (pbrt-v4); threshold: "
     "continue with probability weight/rr_threshold once max(weight) < rr_threshold"},
    {"rr_threshold", "float", "0.1", "> 0", "the threshold rule's weight"}};

std::vector<ParameterSpec> withShared(const std::vector<ParameterSpec>& own) {
  return withParameters(kShared, own);
}

const std::vector<ParameterSpec> kMetropolisParameters = {
    {"bootstrap", "integer", "0", ">= 0",
     "independent samples for the normalisation and the chains' starts (0: one per pixel, at "
     "least 1000 per path length)"},
    {"chains", "integer", "64", "even, >= 2", "Markov chains, split into two halves"},
    {"large_step", "float", "0.3", "[0, 1]", "probability of a fresh state"},
    {"sigma", "float", "0.01", "> 0", "width of a small step"},
    {"pilot", "integer", "16", "[0, 4096]",
     "spp of the bdpt pilot that weights the chains' target by relative error (0: off)"}};

}  // namespace

const PluginTable<IntegratorFactory>& integratorTable() {
  static const PluginTable<IntegratorFactory> table(
      "integrator",
      {
          {{"naive", "emit or reflect with probability 1/2 each, uniform hemisphere directions",
            withShared({})},
           make<NaiveIntegrator>},
          {{"emit-reflect", "as naive, but p_emit = 0 where Le = 0, else emit_prob",
            withShared({{"emit_prob", "float", "0.9", "(0, 1)",
                         "probability of taking emission where there is some"}})},
           createEmitReflectIntegrator},
          {{"bsdf", "BSDF importance sampling; emission found by hitting lights", withShared({})},
           make<BSDFIntegrator>},
          {{"nee", "one light sample per non-specular hit, BSDF sampling for indirect light",
            withShared({})},
           make<NEEIntegrator>},
          {{"path", "light and BSDF sampling combined by MIS (power heuristic)", withShared({})},
           make<PathIntegrator>},
          {{"direct",
            "Mitsuba's direct: one light and one BSDF sample combined by MIS, direct light only "
            "(max_depth is always 2)",
            withShared(
                {{"emitter_samples", "integer", "1", ">= 0",
                  "accepted; Kiln takes one light sample per sample"},
                 {"bsdf_samples", "integer", "1", ">= 0", "accepted; Kiln takes one BSDF sample"},
                 {"shading_samples", "integer", "1", ">= 0",
                  "accepted (sets both above in Mitsuba)"},
                 {"hide_emitters", "boolean", "false", "false", "emitters are always visible"}})},
           createDirectIntegrator},
          {{"bdpt", "Veach's bidirectional path tracer, every strategy MIS-weighted",
            withShared({})},
           make<BidirectionalIntegrator>},
          {{"pssmlt", "primary-sample-space Metropolis light transport over bdpt",
            withShared(kMetropolisParameters)},
           [](const PluginNode& node) {
             return createMetropolisIntegrator(MetropolisIntegrator::Kind::PrimarySample, node);
           }},
          {{"mmlt", "multiplexed Metropolis light transport (needs a finite max_depth)",
            withShared(kMetropolisParameters)},
           [](const PluginNode& node) {
             return createMetropolisIntegrator(MetropolisIntegrator::Kind::Multiplexed, node);
           }},
      });
  return table;
}

std::vector<std::string> integratorNames() {
  return integratorTable().names();
}

void readSharedIntegratorParameters(Integrator& it, const PluginNode& node) {
  it.maxDepth = node.getInt("max_depth", -1);
  if (it.maxDepth == 0 || it.maxDepth < -1)
    node.fail("max_depth must be -1 (unlimited) or at least 1");
  it.rr.depth = node.getInt("rr_depth", 5);
  if (it.rr.depth < 1) node.fail("rr_depth must be at least 1");
  const std::string mode = node.getString("rr_mode", "throughput");
  if (mode == "throughput") {
    it.rr.mode = RussianRoulette::Mode::Throughput;
  } else if (mode == "threshold") {
    it.rr.mode = RussianRoulette::Mode::Threshold;
  } else {
    node.fail("rr_mode must be throughput or threshold");
  }
  it.rr.threshold = float(node.getFloat("rr_threshold", 0.1));
  if (!(it.rr.threshold > 0)) node.fail("rr_threshold must be positive");
  for (auto& c : node.children) c->fail("an integrator takes no nested plugins");
}

std::unique_ptr<Integrator> createIntegrator(const std::string& type, const PluginNode& node) {
  std::unique_ptr<Integrator> it = integratorTable().find(type, node.file, node.line).create(node);
  readSharedIntegratorParameters(*it, node);
  node.checkAllRead();
  return it;
}

}  // namespace kiln
