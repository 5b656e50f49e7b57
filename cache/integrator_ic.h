// `--integrator ic`: path tracing whose first diffuse hit takes its indirect
// light from the irradiance cache (direct light still sampled there, by light
// sampling alone since no BSDF ray continues the path). Hits that are not
// diffuse, and diffuse hits where the cache's weight sum is too low, are
// path-traced, so every pixel gets an answer and the fallback is unbiased.
#pragma once

#include <memory>
#include <optional>

#include "cache/irradiance_cache.h"
#include "render/integrators/path.h"
#include "render/scene/scene.h"

namespace kiln {

class Sampler;
struct PathState;
struct ShadingPoint;

// The first non-delta hit along a camera ray, following delta bounces (the
// choice between reflection and refraction drawn from `sampler`) within
// `maxDepth` (Mitsuba's meaning; -1 unlimited).
struct FirstHit {
  Hit hit;
  Vec3 n;         // the shading normal on the side the ray arrived from
  int depth = 1;  // vertices from the camera, this one included
  float travelled = 0;
  bool diffuse = false;
};
std::optional<FirstHit> firstNonDeltaHit(const Scene& scene, Ray ray, Sampler& sampler,
                                         int maxDepth);

class IrradianceCacheIntegrator final : public RayIntegrator {
 public:
  explicit IrradianceCacheIntegrator(const PathIntegrator& path);
  std::string name() const override { return "ic"; }
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override;

  void setCache(std::shared_ptr<const IrradianceCache> cache) { cache_ = std::move(cache); }
  const IrradianceCache* cache() const { return cache_.get(); }
  const PathIntegrator& path() const { return path_; }
  PathIntegrator& path() { return path_; }

  // Light samples at each cached hit: shadow rays are cheap next to the
  // paths they replace, and direct light is then the image's main noise.
  static constexpr int kDefaultDirectSamples = 4;
  int directSamples = kDefaultDirectSamples;

 private:
  // At a diffuse hit the cache covers: direct light from light samples plus
  // the cached irradiance, added to s.out.L. False where the cache has no
  // record, and the path goes on by path tracing.
  bool shadeFromCache(const Scene& scene, const Hit& hit, const ShadingPoint& sp, int depth,
                      Sampler& sampler, uint64_t& rays, PathState& s) const;

  PathIntegrator path_;
  std::shared_ptr<const IrradianceCache> cache_;
};

// The path integrator with the scene's integrator parameters (max_depth,
// rr_*), as the cache's records and fallback use it.
std::unique_ptr<IrradianceCacheIntegrator> createCacheIntegrator(const PluginNode& node);

}  // namespace kiln
