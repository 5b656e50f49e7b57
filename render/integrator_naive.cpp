#include "integrator_naive.h"

#include "sampler.h"
#include "shading.h"
#include "warp.h"

namespace kiln {

std::string NaiveIntegrator::name() const {
  return "naive";
}

PathSample NaiveIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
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
    // At the depth limit reflection is not allowed, so emission is chosen surely.
    const float pEmit = canBounce(depth) ? 0.5f : 1.0f;
    if (sampler.get1D() < pEmit) {
      out.L += beta * Scene::emitted(hit, sp.wo) / pEmit;
      break;
    }
    Vec3 wi = squareToUniformHemisphere(sampler.get2D());
    if (sp.woLocal.z < 0) wi.z = -wi.z;  // the hemisphere the ray came from
    const Color f = sp.bsdf->eval(sp.woLocal, wi);
    beta = beta * f / (kInv2Pi * (1 - pEmit));
    if (isBlack(beta)) break;
    const Vec3 d = sp.frame.toWorld(wi);
    ray = spawnRay(hit, d);
  }
  return out;
}

}  // namespace kiln
