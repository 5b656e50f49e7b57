#include "integrator_path.h"

#include "sampler.h"
#include "shading.h"

namespace kiln {

std::string PathIntegrator::name() const {
  return "path";
}

PathSample PathIntegrator::sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                                  uint64_t& rays) const {
  PathSample out;
  CameraPath path(out, rays);
  Ray ray = cameraRay;
  Color beta(1);
  bool prevDelta = true;  // the camera ray is handled like a delta bounce
  float prevPdf = 0;
  Vec3 prevP;
  for (int depth = 1;; ++depth) {
    Hit hit;
    const auto sp = path.trace(scene, ray, hit);
    if (!sp) {
      const Color Le = scene.environmentLe(ray.d);
      if (!isBlack(Le)) {
        const float w = prevDelta ? 1.0f : powerHeuristic(prevPdf, scene.environmentPdf(ray.d));
        out.L += beta * Le * w;
      }
      break;
    }
    const Color Le = Scene::emitted(hit, sp->wo);
    if (!isBlack(Le)) {
      const float w = prevDelta ? 1.0f : powerHeuristic(prevPdf, scene.lightPdf(prevP, hit));
      out.L += beta * Le * w;
    }
    if (!canBounce(depth)) break;
    const float uLight = sampler.get1D(), uSelect = sampler.get1D();
    const Vec2 uPoint = sampler.get2D();
    if (!sp->bsdf->isDelta()) {
      float pl, pb;
      const Color d = sampleDirect(scene, hit, *sp, uLight, uSelect, uPoint, rays, pl, pb);
      if (!isBlack(d)) out.L += beta * d * powerHeuristic(pl, pb);
    }
    BSDFSample bs;
    if (!scatterByBSDF(rr, hit, *sp, sampler, depth, beta, ray, bs)) break;
    prevDelta = bs.delta;
    prevPdf = bs.pdf;
    prevP = hit.p;
  }
  return out;
}

}  // namespace kiln
