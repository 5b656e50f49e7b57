// The lecture's macro-level importance sampling of the emit/reflect choice: p_emit = 0 where Le =
// 0, else emit_prob (0.9). Directions stay uniform over the hemisphere. Where p_emit = 0 nothing
// would end the path, so Russian roulette applies at non-emitting hits.
#pragma once

#include "render/integrators/integrator.h"

namespace kiln {

class EmitReflectIntegrator final : public RayIntegrator {
 public:
  std::string name() const override { return "emit-reflect"; }
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override;
  bool findsDeltaLights() const override { return false; }
  float emitProbability = 0.9f;
};

// Reads emit_prob from the integrator's node.
std::unique_ptr<Integrator> createEmitReflectIntegrator(const PluginNode& node);

}  // namespace kiln
