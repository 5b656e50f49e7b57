#include "render/integrators/bsdf_sampling.h"

#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"

namespace kiln {

PathSample BSDFIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                  uint64_t& rays) const {
  PathSample out;
  CameraPath path(out, rays);
  Ray ray = cameraRay;
  Color beta(1);
  for (int depth = 1;; ++depth) {
    Hit hit;
    const auto sp = path.traceOrEscape(scene, ray, hit, beta);
    if (!sp) break;
    out.L += beta * Scene::emitted(hit, sp->wo);
    BSDFSample bs;
    if (!canBounce(depth) || !scatterByBSDF(rr, hit, *sp, sampler, depth, beta, ray, bs)) break;
  }
  return out;
}

}  // namespace kiln
