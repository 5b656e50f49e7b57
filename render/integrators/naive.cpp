#include "render/integrators/naive.h"

#include "render/core/warp.h"
#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"

namespace kiln {

PathSample NaiveIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                   uint64_t& rays) const {
  return walkCameraPath(scene, cameraRay, rays,
                        [&](int depth, const Hit& hit, const ShadingPoint& sp, PathState& s) {
                          // At the depth limit reflection is not allowed, so emission is chosen
                          // surely.
                          const float pEmit = canBounce(depth) ? 0.5f : 1.0f;
                          if (sampler.get1D() < pEmit) {
                            s.path.addEmitted(s.out.L, s.beta * Scene::emitted(hit, sp.wo) / pEmit);
                            return false;
                          }
                          return reflectUniformly(hit, sp, sampler, 1 - pEmit, s.beta, s.ray);
                        });
}

}  // namespace kiln
