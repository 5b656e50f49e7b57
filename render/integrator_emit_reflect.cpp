#include "integrator_emit_reflect.h"

#include "sampler.h"
#include "shading.h"
#include "warp.h"

namespace kiln {

std::string EmitReflectIntegrator::name() const {
  return "emit-reflect";
}

PathSample EmitReflectIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                         uint64_t& rays) const {
  PathSample out;
  Ray ray = cameraRay;
  Color beta(1);
  float travelled = 0;
  for (int depth = 1;; ++depth) {
    Hit hit;
    ++rays;
    if (!scene.intersect(ray, hit)) break;
    travelled += hit.t;
    const ShadingPoint sp(hit, ray.d);
    if (depth == 1) recordFeatures(out, hit, sp.bsdf->albedo(sp.woLocal), travelled);
    const Color Le = Scene::emitted(hit, sp.wo);
    const bool emits = !isBlack(Le);
    const float pEmit = !canBounce(depth) ? 1.0f : (emits ? emitProbability : 0.0f);
    if (pEmit > 0 && sampler.get1D() < pEmit) {
      out.L += beta * Le / pEmit;
      break;
    }
    if (pEmit >= 1) break;
    Vec3 wi = squareToUniformHemisphere(sampler.get2D());
    if (sp.woLocal.z < 0) wi.z = -wi.z;
    const Color f = sp.bsdf->eval(sp.woLocal, wi);
    beta = beta * f / (kInv2Pi * (1 - pEmit));
    if (isBlack(beta)) break;
    if (!emits && !rr.survive(beta, depth, sampler.get1D())) break;
    ray = spawnRay(hit, sp.frame.toWorld(wi));
  }
  return out;
}

}  // namespace kiln
