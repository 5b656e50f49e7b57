#include "render/integrators/bsdf_sampling.h"

#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"

namespace kiln {

PathSample BSDFIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                  uint64_t& rays) const {
  return walkCameraPath(
      scene, cameraRay, rays, [&](int depth, const Hit& hit, const ShadingPoint& sp, PathState& s) {
        s.path.addEmitted(s.out.L, s.beta * Scene::emitted(hit, sp.wo));
        BSDFSample bs;
        return canBounce(depth) && scatterByBSDF(rr, hit, sp, sampler, depth, s.beta, s.ray, bs);
      });
}

}  // namespace kiln
