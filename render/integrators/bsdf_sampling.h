// BSDF importance sampling only: emission is found by hitting lights; Russian roulette after
// rr_depth bounces.
#pragma once

#include "render/integrators/integrator.h"

namespace kiln {

class BSDFIntegrator final : public RayIntegrator {
 public:
  std::string name() const override { return "bsdf"; }
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override;
  bool findsDeltaLights() const override { return false; }
};

}  // namespace kiln
