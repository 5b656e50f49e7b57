#include "render/integrators/emit_reflect.h"

#include "render/core/warp.h"
#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene_xml.h"

namespace kiln {

PathSample EmitReflectIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                         uint64_t& rays) const {
  return walkCameraPath(
      scene, cameraRay, rays, [&](int depth, const Hit& hit, const ShadingPoint& sp, PathState& s) {
        const Color Le = Scene::emitted(hit, sp.wo);
        const bool emits = !isBlack(Le);
        const float pEmit = !canBounce(depth) ? 1.0f : (emits ? emitProbability : 0.0f);
        if (pEmit > 0 && sampler.get1D() < pEmit) {
          s.path.addEmitted(s.out.L, s.beta * Le / pEmit);
          return false;
        }
        if (pEmit >= 1) return false;
        if (!reflectUniformly(hit, sp, sampler, 1 - pEmit, s.beta, s.ray)) return false;
        return emits || rr.survive(s.beta, depth, sampler.get1D());
      });
}

std::unique_ptr<Integrator> createEmitReflectIntegrator(const PluginNode& node) {
  auto er = std::make_unique<EmitReflectIntegrator>();
  er->emitProbability = float(node.getFloat("emit_prob", 0.9));
  if (!(er->emitProbability > 0 && er->emitProbability < 1))
    node.fail("emit_prob must lie strictly between 0 and 1");
  return er;
}

}  // namespace kiln
