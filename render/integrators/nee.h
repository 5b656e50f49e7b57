// Next-event estimation: one light sample per non-specular hit for direct light, BSDF sampling for
// the indirect path; emission seen by BSDF-sampled rays is counted only after specular bounces (no
// MIS).
#pragma once

#include "render/integrators/integrator.h"

namespace kiln {

class NEEIntegrator final : public RayIntegrator {
 public:
  std::string name() const override { return "nee"; }
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override;
};

}  // namespace kiln
