#include "render/integrators/integrator.h"

#include "render/core/error.h"
#include "render/integrators/bdpt.h"
#include "render/integrators/bsdf_sampling.h"
#include "render/integrators/emit_reflect.h"
#include "render/integrators/mlt.h"
#include "render/integrators/naive.h"
#include "render/integrators/nee.h"
#include "render/integrators/path.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"

namespace kiln {

bool RussianRoulette::survive(Color& beta, int bounces, float u) const {
  const float m = maxComponent(beta);
  float q = 1;
  if (mode == Mode::Throughput) {
    if (bounces < depth) return true;
    q = std::min(m, 0.95f);
  } else {
    if (!(m < threshold)) return true;
    q = m / threshold;  // survivors carry weight `threshold`
  }
  if (!(q > 0) || u >= q) return false;
  beta /= q;
  return true;
}

std::vector<std::string> integratorNames() {
  return {"naive", "emit-reflect", "bsdf", "nee", "path", "bdpt", "pssmlt", "mmlt"};
}

std::unique_ptr<Integrator> createIntegrator(const std::string& type, const PluginNode& node) {
  std::unique_ptr<Integrator> it;
  if (type == "naive") {
    it = std::make_unique<NaiveIntegrator>();
  } else if (type == "emit-reflect") {
    auto er = std::make_unique<EmitReflectIntegrator>();
    er->emitProbability = float(node.getFloat("emit_prob", 0.9));
    if (!(er->emitProbability > 0 && er->emitProbability < 1))
      node.fail("emit_prob must lie strictly between 0 and 1");
    it = std::move(er);
  } else if (type == "bsdf") {
    it = std::make_unique<BSDFIntegrator>();
  } else if (type == "nee") {
    it = std::make_unique<NEEIntegrator>();
  } else if (type == "path") {
    it = std::make_unique<PathIntegrator>();
  } else if (type == "bdpt") {
    it = std::make_unique<BidirectionalIntegrator>();
  } else if (type == "pssmlt" || type == "mmlt") {
    auto m = std::make_unique<MetropolisIntegrator>(type == "pssmlt"
                                                        ? MetropolisIntegrator::Kind::PrimarySample
                                                        : MetropolisIntegrator::Kind::Multiplexed);
    // The defaults are the members' own.
    m->bootstrapSamples = node.getInt("bootstrap", m->bootstrapSamples);
    m->chains = node.getInt("chains", m->chains);
    m->largeStep = node.getFloat("large_step", m->largeStep);
    m->sigma = node.getFloat("sigma", m->sigma);
    m->pilotSpp = node.getInt("pilot", m->pilotSpp);
    if (m->bootstrapSamples < 0 || m->chains < 2 || m->chains % 2 || !(m->largeStep >= 0) ||
        !(m->largeStep <= 1) || !(m->sigma > 0) || m->pilotSpp < 0 || m->pilotSpp > 4096)
      throw Error(node.file, node.line,
                  type +
                      " needs bootstrap >= 0, an even chains >= 2, large_step in [0, 1], "
                      "sigma > 0 and pilot in [0, 4096]");
    it = std::move(m);
  } else {
    std::string known;
    for (auto& n : integratorNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error(node.file, node.line, "unknown integrator \"" + type + "\"; Kiln has " + known);
  }
  it->maxDepth = node.getInt("max_depth", -1);
  if (it->maxDepth == 0 || it->maxDepth < -1)
    node.fail("max_depth must be -1 (unlimited) or at least 1");
  it->rr.depth = node.getInt("rr_depth", 5);
  if (it->rr.depth < 1) node.fail("rr_depth must be at least 1");
  const std::string mode = node.getString("rr_mode", "throughput");
  if (mode == "throughput") {
    it->rr.mode = RussianRoulette::Mode::Throughput;
  } else if (mode == "threshold") {
    it->rr.mode = RussianRoulette::Mode::Threshold;
  } else {
    node.fail("rr_mode must be throughput or threshold");
  }
  it->rr.threshold = float(node.getFloat("rr_threshold", 0.1));
  if (!(it->rr.threshold > 0)) node.fail("rr_threshold must be positive");
  for (auto& c : node.children) c->fail("an integrator takes no nested plugins");
  node.checkAllRead();
  return it;
}

}  // namespace kiln
