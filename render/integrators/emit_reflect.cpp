#include "render/integrators/emit_reflect.h"

#include "render/core/warp.h"
#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene_xml.h"

namespace kiln {

PathSample EmitReflectIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                         uint64_t& rays) const {
  PathSample out;
  CameraPath path(out, rays);
  Ray ray = cameraRay;
  Color beta(1);
  for (int depth = 1;; ++depth) {
    Hit hit;
    const auto sp = path.traceOrEscape(scene, ray, hit, beta);
    if (!sp) break;  // an escaped path takes the environment: p_emit = 1
    const Color Le = Scene::emitted(hit, sp->wo);
    const bool emits = !isBlack(Le);
    const float pEmit = !canBounce(depth) ? 1.0f : (emits ? emitProbability : 0.0f);
    if (pEmit > 0 && sampler.get1D() < pEmit) {
      out.L += beta * Le / pEmit;
      break;
    }
    if (pEmit >= 1) break;
    if (!reflectUniformly(hit, *sp, sampler, 1 - pEmit, beta, ray)) break;
    if (!emits && !rr.survive(beta, depth, sampler.get1D())) break;
  }
  return out;
}

std::unique_ptr<Integrator> createEmitReflectIntegrator(const PluginNode& node) {
  auto er = std::make_unique<EmitReflectIntegrator>();
  er->emitProbability = float(node.getFloat("emit_prob", 0.9));
  if (!(er->emitProbability > 0 && er->emitProbability < 1))
    node.fail("emit_prob must lie strictly between 0 and 1");
  return er;
}

}  // namespace kiln
