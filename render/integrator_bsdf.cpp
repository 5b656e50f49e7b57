#include "integrator_bsdf.h"

#include "sampler.h"
#include "shading.h"

namespace kiln {

std::string BSDFIntegrator::name() const {
  return "bsdf";
}

PathSample BSDFIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                  uint64_t& rays) const {
  PathSample out;
  Ray ray = cameraRay;
  Color beta(1);
  float travelled = 0;
  bool featuresDone = false;
  for (int depth = 1;; ++depth) {
    Hit hit;
    ++rays;
    if (!scene.intersect(ray, hit)) break;
    travelled += hit.t;
    const ShadingPoint sp(hit, ray.d);
    if (!featuresDone && !sp.bsdf->isDelta()) {
      recordFeatures(out, hit, sp.bsdf->albedo(sp.woLocal), travelled);
      featuresDone = true;
    }
    out.L += beta * Scene::emitted(hit, sp.wo);
    if (!canBounce(depth)) break;
    const float uLobe = sampler.get1D();
    BSDFSample bs;
    if (!sp.bsdf->sample(sp.woLocal, uLobe, sampler.get2D(), bs)) break;
    beta *= bs.weight;
    if (isBlack(beta)) break;
    if (!rr.survive(beta, depth, sampler.get1D())) break;
    ray = spawnRay(hit, sp.frame.toWorld(bs.wi));
  }
  return out;
}

}  // namespace kiln
