// The local frame at a hit, shared by every integrator.
#pragma once

#include <optional>

#include "render/bsdfs/bsdf.h"
#include "render/bsdfs/shadow_terminator.h"
#include "render/core/math.h"
#include "render/core/warp.h"
#include "render/integrators/integrator.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"

namespace kiln {

struct ShadingPoint {
  Frame frame;
  Vec3 wo;  // world, toward where the ray came from
  Vec3 woLocal;
  const BSDF* bsdf;
  Vec2 uv;

  ShadingPoint(const Hit& hit, const Vec3& rayDir)
      : frame(shadingFrame(hit)),
        wo(-rayDir),
        woLocal(frame.toLocal(-rayDir)),
        bsdf(hit.shape->bsdf.get()),
        uv(hit.uv) {}
};

// The albedo feature of the first non-specular hit: its BSDF's albedo, or,
// where the hit sees the front of an emitter, the emitted colour scaled to a
// largest channel of 1 (Tungsten and Cycles let emitters into the albedo
// too). An emitter's own BSDF is often black, which made a light look like
// a dark wall to the filters' features; the emission itself is not filtered
// (its own AOV), but the light's pixels sit in its neighbours' windows.
inline Color featureAlbedo(const BSDF& bsdf, const Hit& hit, const Vec3& wo, const Vec3& woLocal) {
  if (hit.shape->isEmitter()) {
    const Color e = hit.shape->areaLight->L(hit, wo);
    const float m = std::max(e.x, std::max(e.y, e.z));
    if (m > 0) return e / m;
  }
  return bsdf.albedo(woLocal, hit.uv);
}

// Traces a camera path segment by segment: counts each ray, adds up the
// distance travelled, records the features of the first hit that is not
// near-specular, and routes light that reaches the camera through
// (near-)specular vertices alone into the sample's emission AOV.
class CameraPath {
 public:
  CameraPath(PathSample& out, uint64_t& rays) : out_(out), rays_(rays) {}
  // The shading point of the next hit, or nullopt on a miss.
  std::optional<ShadingPoint> trace(const Scene& scene, const Ray& ray, Hit& hit) {
    ++rays_;
    specularBefore_ = specularThrough_;
    if (!scene.intersect(ray, hit)) return std::nullopt;
    travelled_ += hit.t;
    ShadingPoint sp(hit, ray.d);
    const bool nearSpecular = sp.bsdf->isNearSpecular();
    specularThrough_ = specularThrough_ && nearSpecular;
    if (!featuresDone_ && !nearSpecular) {
      out_.albedo = featureAlbedo(*sp.bsdf, hit, sp.wo, sp.woLocal);
      out_.normal = hit.ns;
      out_.depth = travelled_;
      featuresDone_ = true;
    }
    return sp;
  }
  // The same, where a path that escapes sees the environment: on a miss
  // adds the environment's radiance along the ray, times `beta`, to the
  // sample (the environment emits and cannot reflect).
  std::optional<ShadingPoint> traceOrEscape(const Scene& scene, const Ray& ray, Hit& hit,
                                            const Color& beta) {
    auto sp = trace(scene, ray, hit);
    if (!sp) addEmitted(out_.L, beta * scene.environmentLe(ray.d));
    return sp;
  }
  // Adds `c` to L: light from the emitter just hit (or the environment just
  // escaped to), emission when every vertex before it was near-specular.
  void addEmitted(Color& L, const Color& c) {
    L += c;
    if (specularBefore_) out_.emission += c;
  }
  // Adds `c` to L: light gathered at the latest vertex (a light sample),
  // emission when that vertex and every one before it were near-specular.
  void addGathered(Color& L, const Color& c) {
    L += c;
    if (specularThrough_) out_.emission += c;
  }

 private:
  PathSample& out_;
  uint64_t& rays_;
  float travelled_ = 0;
  bool featuresDone_ = false;
  // Every vertex before the latest, and every vertex so far, near-specular.
  bool specularBefore_ = true, specularThrough_ = true;
};

// What a camera path carries from vertex to vertex.
struct PathState {
  PathSample& out;
  CameraPath& path;
  Color beta{1};
  Ray ray;
};

// The loop the unidirectional estimators share: traces the path from
// `cameraRay` hit by hit (an escaping path takes the environment, times its
// throughput) and at each hit asks step(depth, hit, sp, state) to add what it
// estimates there to state.out.L and to say whether the path goes on (having
// set state.ray and state.beta for the next segment).
template <class Step>
PathSample walkCameraPath(const Scene& scene, const Ray& cameraRay, uint64_t& rays, Step&& step) {
  PathSample out;
  CameraPath path(out, rays);
  PathState state{out, path, Color(1), cameraRay};
  for (int depth = 1;; ++depth) {
    Hit hit;
    const auto sp = path.traceOrEscape(scene, state.ray, hit, state.beta);
    if (!sp || !step(depth, hit, *sp, state)) return out;
  }
}

// Continues a path by BSDF sampling: draws the lobe and direction, multiplies
// the throughput, plays Russian roulette and spawns the next ray. Returns
// false when the path ends; `bs` holds the sample for MIS.
inline bool scatterByBSDF(const RussianRoulette& rr, const Hit& hit, const ShadingPoint& sp,
                          Sampler& sampler, int depth, Color& beta, Ray& ray, BSDFSample& bs) {
  const float uLobe = sampler.get1D();
  if (!sp.bsdf->sample(sp.woLocal, uLobe, sampler.get2D(), bs, sp.uv)) return false;
  const Vec3 wi = sp.frame.toWorld(bs.wi);
  beta *= bs.weight * shadowTerminator(hit, wi);
  if (isBlack(beta)) return false;
  if (!rr.survive(beta, depth, sampler.get1D())) return false;
  ray = spawnRay(hit, wi);
  return true;
}

// The lecture's reflection step: a direction uniform over the hemisphere the
// ray came from, weighted by f cos / (pdf * pReflect). False when the path ends.
inline bool reflectUniformly(const Hit& hit, const ShadingPoint& sp, Sampler& sampler,
                             float pReflect, Color& beta, Ray& ray) {
  Vec3 wi = squareToUniformHemisphere(sampler.get2D());
  if (sp.woLocal.z < 0) wi.z = -wi.z;
  const Vec3 wiWorld = sp.frame.toWorld(wi);
  beta = beta * sp.bsdf->eval(sp.woLocal, wi, sp.uv) / (kInv2Pi * pReflect) *
         shadowTerminator(hit, wiWorld);
  if (isBlack(beta)) return false;
  ray = spawnRay(hit, wiWorld);
  return true;
}

// Direct light at a hit from one light sample, the BSDF's density for the same
// direction returned through bsdfPdf (for MIS). Counts the shadow ray.
inline Color sampleDirect(const Scene& scene, const Hit& hit, const ShadingPoint& sp, float uLight,
                          float uSelect, Vec2 u, uint64_t& rays, float& lightPdf, float& bsdfPdf) {
  LightSample ls;
  lightPdf = bsdfPdf = 0;
  if (!scene.sampleLight(hit.p, uLight, uSelect, u, ls) || isBlack(ls.Le)) return Color(0);
  const Vec3 wi = ls.infinite ? ls.dir : normalize(ls.p - hit.p);
  const Vec3 wiLocal = sp.frame.toLocal(wi);
  const Color f = sp.bsdf->eval(sp.woLocal, wiLocal, sp.uv) * shadowTerminator(hit, wi);
  if (isBlack(f)) return Color(0);
  // Shading normals must not let light through the geometric surface: each
  // direction's side of it must be its side of the shading frame (light
  // that crosses both, as through rough glass, is transmission).
  if (dot(wi, hit.ng) * wiLocal.z <= 0 || dot(sp.wo, hit.ng) * sp.woLocal.z <= 0) return Color(0);
  ++rays;
  const bool blocked = ls.infinite
                           ? scene.occludedToward(hit.p, hit.ng, hit.pError, wi)
                           : scene.occluded(hit.p, hit.ng, hit.pError, ls.p, ls.n, ls.pError);
  if (blocked) return Color(0);
  lightPdf = ls.pdf;
  // BSDF sampling never finds a delta light: the light sample takes it all.
  bsdfPdf = ls.delta ? 0.0f : sp.bsdf->pdf(sp.woLocal, wiLocal, sp.uv);
  return f * ls.Le / ls.pdf;
}

}  // namespace kiln
