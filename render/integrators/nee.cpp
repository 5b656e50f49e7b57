#include "render/integrators/nee.h"

#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"

namespace kiln {

PathSample NEEIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                 uint64_t& rays) const {
  PathSample out;
  CameraPath path(out, rays);
  Ray ray = cameraRay;
  Color beta(1);
  bool countEmission = true;  // camera rays and rays after delta bounces
  for (int depth = 1;; ++depth) {
    Hit hit;
    const auto sp = path.trace(scene, ray, hit);
    if (!sp) {
      if (countEmission) path.addEmitted(out.L, beta * scene.environmentLe(ray.d));
      break;
    }
    if (countEmission) path.addEmitted(out.L, beta * Scene::emitted(hit, sp->wo));
    if (!canBounce(depth)) break;
    // The sampler's dimensions are drawn in the same order at every vertex.
    const float uLight = sampler.get1D(), uSelect = sampler.get1D();
    const Vec2 uPoint = sampler.get2D();
    if (!sp->bsdf->isDelta()) {
      float pl, pb;
      path.addGathered(out.L,
                       beta * sampleDirect(scene, hit, *sp, uLight, uSelect, uPoint, rays, pl, pb));
    }
    BSDFSample bs;
    if (!scatterByBSDF(rr, hit, *sp, sampler, depth, beta, ray, bs)) break;
    countEmission = bs.delta;
  }
  return out;
}

}  // namespace kiln
