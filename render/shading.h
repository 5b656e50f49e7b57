// The local frame at a hit, shared by every integrator.
#pragma once

#include "bsdf.h"
#include "math.h"
#include "scene.h"

namespace kiln {

struct ShadingPoint {
  Frame frame;
  Vec3 wo;  // world, toward where the ray came from
  Vec3 woLocal;
  const BSDF* bsdf;

  ShadingPoint(const Hit& hit, const Vec3& rayDir)
      : frame(hit.ns), wo(-rayDir), woLocal(frame.toLocal(-rayDir)), bsdf(hit.shape->bsdf.get()) {}
};

// Direct light at a hit from one light sample, the BSDF's density for the same
// direction returned through bsdfPdf (for MIS). Counts the shadow ray.
inline Color sampleDirect(const Scene& scene, const Hit& hit, const ShadingPoint& sp, float uLight,
                          float uSelect, Vec2 u, uint64_t& rays, float& lightPdf, float& bsdfPdf) {
  LightSample ls;
  lightPdf = bsdfPdf = 0;
  if (!scene.sampleLight(hit.p, uLight, uSelect, u, ls) || isBlack(ls.Le)) return Color(0);
  const Vec3 wi = normalize(ls.p - hit.p);
  const Vec3 wiLocal = sp.frame.toLocal(wi);
  const Color f = sp.bsdf->eval(sp.woLocal, wiLocal);
  if (isBlack(f)) return Color(0);
  // Shading normals must not let light in from below the geometric surface.
  if (dot(wi, hit.ng) * dot(sp.wo, hit.ng) <= 0) return Color(0);
  ++rays;
  if (scene.occluded(hit.p, hit.ng, hit.pError, ls.p, ls.n, ls.pError)) return Color(0);
  lightPdf = ls.pdf;
  bsdfPdf = sp.bsdf->pdf(sp.woLocal, wiLocal);
  return f * ls.Le / ls.pdf;
}

}  // namespace kiln
