// Unidirectional path tracing with light and BSDF sampling combined by multiple importance sampling
// (power heuristic), Russian roulette after rr_depth.
#pragma once

#include "integrator.h"

namespace kiln {

class PathIntegrator final : public Integrator {
 public:
  std::string name() const override;
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override;
};

}  // namespace kiln
