#include "render/integrators/path.h"

#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"

namespace kiln {

PathSample PathIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                  uint64_t& rays) const {
  PathSample out;
  CameraPath path(out, rays);
  Hit hit;
  const auto sp = path.trace(scene, cameraRay, hit);
  if (!sp) {
    path.addEmitted(out.L, scene.environmentLe(cameraRay.d));
    return out;
  }
  path.addEmitted(out.L, Scene::emitted(hit, sp->wo));
  extend(scene, hit, *sp, 1, Color(1), sampler, path, out.L, rays);
  return out;
}

void PathIntegrator::extend(const Scene& scene, const Hit& first, const ShadingPoint& firstSp,
                            int firstDepth, Color beta, Sampler& sampler, CameraPath& path,
                            Color& L, uint64_t& rays) const {
  Hit hit = first;
  std::optional<ShadingPoint> sp = firstSp;
  for (int depth = firstDepth;; ++depth) {
    if (!canBounce(depth)) return;
    const float uLight = sampler.get1D(), uSelect = sampler.get1D();
    const Vec2 uPoint = sampler.get2D();
    if (!sp->bsdf->isDelta()) {
      float pl, pb;
      const Color d = sampleDirect(scene, hit, *sp, uLight, uSelect, uPoint, rays, pl, pb);
      if (!isBlack(d)) path.addGathered(L, beta * d * powerHeuristic(pl, pb));
    }
    BSDFSample bs;
    Ray ray;
    if (!scatterByBSDF(rr, hit, *sp, sampler, depth, beta, ray, bs)) return;
    const Vec3 prevP = hit.p;
    sp = path.trace(scene, ray, hit);
    if (!sp) {
      const Color Le = scene.environmentLe(ray.d);
      if (!isBlack(Le)) {
        const float w = bs.delta ? 1.0f : powerHeuristic(bs.pdf, scene.environmentPdf(ray.d));
        path.addEmitted(L, beta * Le * w);
      }
      return;
    }
    const Color Le = Scene::emitted(hit, sp->wo);
    if (!isBlack(Le)) {
      const float w = bs.delta ? 1.0f : powerHeuristic(bs.pdf, scene.lightPdf(prevP, hit));
      path.addEmitted(L, beta * Le * w);
    }
  }
}

}  // namespace kiln
