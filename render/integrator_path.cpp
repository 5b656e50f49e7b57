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
  Ray ray = cameraRay;
  Color beta(1);
  float travelled = 0;
  bool featuresDone = false;
  bool prevDelta = true;  // the camera ray is handled like a delta bounce
  float prevPdf = 0;
  Vec3 prevP;
  for (int depth = 1;; ++depth) {
    Hit hit;
    ++rays;
    if (!scene.intersect(ray, hit)) break;
    travelled += hit.t;
    const ShadingPoint sp(hit, ray.d);
    if (!featuresDone && !sp.bsdf->isDelta()) {
      recordFeatures(out, hit, sp.bsdf->albedo(sp.woLocal), travelled);
      featuresDone = true;
    }
    const Color Le = Scene::emitted(hit, sp.wo);
    if (!isBlack(Le)) {
      const float w = prevDelta ? 1.0f : powerHeuristic(prevPdf, scene.lightPdf(prevP, hit));
      out.L += beta * Le * w;
    }
    if (!canBounce(depth)) break;
    const float uLight = sampler.get1D(), uSelect = sampler.get1D();
    const Vec2 uPoint = sampler.get2D();
    if (!sp.bsdf->isDelta()) {
      float pl, pb;
      const Color d = sampleDirect(scene, hit, sp, uLight, uSelect, uPoint, rays, pl, pb);
      if (!isBlack(d)) out.L += beta * d * powerHeuristic(pl, pb);
    }
    const float uLobe = sampler.get1D();
    BSDFSample bs;
    if (!sp.bsdf->sample(sp.woLocal, uLobe, sampler.get2D(), bs)) break;
    prevDelta = bs.delta;
    prevPdf = bs.pdf;
    prevP = hit.p;
    beta *= bs.weight;
    if (isBlack(beta)) break;
    if (!rr.survive(beta, depth, sampler.get1D())) break;
    ray = spawnRay(hit, sp.frame.toWorld(bs.wi));
  }
  return out;
}

}  // namespace kiln
