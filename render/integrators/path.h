// Unidirectional path tracing with light and BSDF sampling combined by multiple importance sampling
// (power heuristic), Russian roulette after rr_depth.
#pragma once

#include "render/integrators/integrator.h"

namespace kiln {

struct ShadingPoint;
class CameraPath;

class PathIntegrator final : public RayIntegrator {
 public:
  std::string name() const override { return "path"; }
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override;

  // Continues a path at `hit`, the vertex at `depth` whose emission has been
  // counted, with throughput `beta`: adds the rest of the path's radiance
  // (light sampling and BSDF sampling combined by MIS at this and every later
  // vertex) to L. The irradiance cache calls it for its hemisphere rays and
  // where it falls back to path tracing.
  void extend(const Scene& scene, const Hit& hit, const ShadingPoint& sp, int depth, Color beta,
              Sampler& sampler, CameraPath& path, Color& L, uint64_t& rays) const;
};

}  // namespace kiln
