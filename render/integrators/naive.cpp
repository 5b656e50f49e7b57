#include "render/integrators/naive.h"

#include "render/core/warp.h"
#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"

namespace kiln {

PathSample NaiveIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                   uint64_t& rays) const {
  PathSample out;
  CameraPath path(out, rays);
  Ray ray = cameraRay;
  Color beta(1);
  for (int depth = 1;; ++depth) {
    Hit hit;
    const auto sp = path.traceOrEscape(scene, ray, hit, beta);
    if (!sp) break;  // an escaped path takes the environment: p_emit = 1
    // At the depth limit reflection is not allowed, so emission is chosen surely.
    const float pEmit = canBounce(depth) ? 0.5f : 1.0f;
    if (sampler.get1D() < pEmit) {
      out.L += beta * Scene::emitted(hit, sp->wo) / pEmit;
      break;
    }
    if (!reflectUniformly(hit, *sp, sampler, 1 - pEmit, beta, ray)) break;
  }
  return out;
}

}  // namespace kiln
