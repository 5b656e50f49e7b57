#include "integrator_nee.h"

#include "sampler.h"
#include "shading.h"

namespace kiln {

std::string NEEIntegrator::name() const {
  return "nee";
}

PathSample NEEIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                 uint64_t& rays) const {
  PathSample out;
  Ray ray = cameraRay;
  Color beta(1);
  float travelled = 0;
  bool featuresDone = false;
  bool countEmission = true;  // camera rays and rays after delta bounces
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
    if (countEmission) out.L += beta * Scene::emitted(hit, sp.wo);
    if (!canBounce(depth)) break;
    // The sampler's dimensions are drawn in the same order at every vertex.
    const float uLight = sampler.get1D(), uSelect = sampler.get1D();
    const Vec2 uPoint = sampler.get2D();
    if (!sp.bsdf->isDelta()) {
      float pl, pb;
      out.L += beta * sampleDirect(scene, hit, sp, uLight, uSelect, uPoint, rays, pl, pb);
    }
    const float uLobe = sampler.get1D();
    BSDFSample bs;
    if (!sp.bsdf->sample(sp.woLocal, uLobe, sampler.get2D(), bs)) break;
    countEmission = bs.delta;
    beta *= bs.weight;
    if (isBlack(beta)) break;
    if (!rr.survive(beta, depth, sampler.get1D())) break;
    ray = spawnRay(hit, sp.frame.toWorld(bs.wi));
  }
  return out;
}

}  // namespace kiln
