// Mitsuba 3's `direct`: direct illumination only, from one light sample and
// one BSDF sample per camera-ray sample combined by MIS (power heuristic):
// Kiln's path tracer stopped at max_depth 2. Mitsuba's emitter_samples,
// bsdf_samples and shading_samples take several of each per sample; they
// change the noise, not the expected image, and are accepted and counted as
// one of each. max_depth and the roulette's parameters, which every Kiln
// integrator reads, do not change it; hide_emitters is not supported.
#pragma once

#include "render/integrators/integrator.h"
#include "render/integrators/path.h"

namespace kiln {

class DirectIntegrator final : public RayIntegrator {
 public:
  DirectIntegrator() { path_.maxDepth = 2; }
  std::string name() const override { return "direct"; }
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override {
    return path_.sample(scene, cameraRay, sampler, rays);
  }

 private:
  PathIntegrator path_;
};

std::unique_ptr<Integrator> createDirectIntegrator(const PluginNode& node);

}  // namespace kiln
