#include "cache/integrator_ic.h"

#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"

namespace kiln {

std::optional<FirstHit> firstNonDeltaHit(const Scene& scene, Ray ray, Sampler& sampler,
                                         int maxDepth) {
  FirstHit f;
  RussianRoulette never;  // a delta chain of glass keeps its full weight here
  never.depth = 1 << 30;
  for (int depth = 1; depth < 64; ++depth) {
    if (!scene.intersect(ray, f.hit)) return std::nullopt;
    f.travelled += f.hit.t;
    f.depth = depth;
    const ShadingPoint sp(f.hit, ray.d);
    if (!sp.bsdf->isDelta()) {
      f.diffuse = sp.bsdf->isDiffuse();
      f.n = sp.woLocal.z >= 0 ? f.hit.ns : -f.hit.ns;
      return f;
    }
    if (maxDepth > 0 && depth >= maxDepth) return std::nullopt;
    Color beta(1);
    BSDFSample bs;
    if (!scatterByBSDF(never, f.hit, sp, sampler, depth, beta, ray, bs)) return std::nullopt;
  }
  return std::nullopt;
}

IrradianceCacheIntegrator::IrradianceCacheIntegrator(const PathIntegrator& path) : path_(path) {
  maxDepth = path.maxDepth;
  rr = path.rr;
}

PathSample IrradianceCacheIntegrator::sample(const Scene& scene, const Ray& cameraRay,
                                             Sampler& sampler, uint64_t& rays) const {
  return walkCameraPath(
      scene, cameraRay, rays, [&](int depth, const Hit& hit, const ShadingPoint& sp, PathState& s) {
        // Every earlier vertex was a delta bounce: emission counts in full.
        s.path.addEmitted(s.out.L, s.beta * Scene::emitted(hit, sp.wo));
        if (!canBounce(depth)) return false;
        if (sp.bsdf->isDelta()) {
          BSDFSample bs;
          return scatterByBSDF(rr, hit, sp, sampler, depth, s.beta, s.ray, bs);
        }
        if (!shadeFromCache(scene, hit, sp, depth, sampler, rays, s))
          path_.extend(scene, hit, sp, depth, s.beta, sampler, s.path, s.out.L, rays);
        return false;
      });
}

bool IrradianceCacheIntegrator::shadeFromCache(const Scene& scene, const Hit& hit,
                                               const ShadingPoint& sp, int depth, Sampler& sampler,
                                               uint64_t& rays, PathState& s) const {
  if (!cache_ || !sp.bsdf->isDiffuse()) return false;
  const Vec3 n = sp.woLocal.z >= 0 ? hit.ns : -hit.ns;
  const CacheLookup lk = cache_->lookup(hit.p, n);
  if (!lk.ok) return false;
  Color direct(0);
  for (int i = 0; i < directSamples; ++i) {
    const float uLight = sampler.get1D(), uSelect = sampler.get1D();
    const Vec2 uPoint = sampler.get2D();
    float pl, pb;
    direct += sampleDirect(scene, hit, sp, uLight, uSelect, uPoint, rays, pl, pb);
  }
  s.path.addGathered(s.out.L, s.beta * direct / float(directSamples));
  // Lambertian: radiance rho / pi times irradiance.
  if (canBounce(depth + 1)) s.out.L += s.beta * sp.bsdf->albedo(sp.woLocal, sp.uv) * lk.E * kInvPi;
  return true;
}

std::unique_ptr<IrradianceCacheIntegrator> createCacheIntegrator(const PluginNode& node) {
  const auto base = createIntegrator("path", node);
  PathIntegrator path;
  path.maxDepth = base->maxDepth;
  path.rr = base->rr;
  return std::make_unique<IrradianceCacheIntegrator>(path);
}

}  // namespace kiln
