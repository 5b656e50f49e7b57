// The lecture's simplest estimator: at every hit choose emitted or reflected light with probability
// 1/2 each, reflect into a uniformly random hemisphere direction, weight by 1/probability.
// Unbiased, and its variance is infinite once 8a^2/3 >= 1 (albedo a >= 0.61).
#pragma once

#include "render/integrators/integrator.h"

namespace kiln {

class NaiveIntegrator final : public RayIntegrator {
 public:
  std::string name() const override { return "naive"; }
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override;
  bool findsDeltaLights() const override { return false; }
};

}  // namespace kiln
