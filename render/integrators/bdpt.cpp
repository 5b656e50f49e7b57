#include "render/integrators/bdpt.h"

#include <cmath>

#include "render/bsdfs/shadow_terminator.h"
#include "render/core/error.h"
#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"

namespace kiln {

namespace {

constexpr size_t kMaxVertices = BidirectionalIntegrator::kMaxVertices;

struct Vertex {
  enum class Kind { Camera, Light, Surface } kind = Kind::Surface;
  Vec3 p, ng, pError;
  Frame frame{Vec3(0, 0, 1)};
  Vec3 wo;  // toward the previous vertex of its own subpath
  Hit hit;
  const BSDF* bsdf = nullptr;
  const Shape* light = nullptr;       // the emitter this vertex lies on, if any
  const Light* deltaLight = nullptr;  // a light subpath's point, spot or directional light
  Color beta{1};
  Color Le{0};  // a light vertex's radiance
  bool delta = false;
  bool nearSpecular = false;  // its BSDF's, for the emission AOV
  // At infinity: the environment as a light, or where a camera subpath
  // escaped; envDir points toward it, and its densities are per solid angle.
  bool infinite = false;
  Vec3 envDir;
  // Area densities: of sampling this vertex by its own subpath, and by the
  // other direction (filled in when its successor is sampled).
  double pdfFwd = 0, pdfRev = 0;
};

struct Context {
  const Scene& scene;
  const PerspectiveCamera& cam;
  const PixelFilter& filter;
  FilmSample film;  // the pixel whose measurement the camera densities are for
};

// Density that the camera samples direction `d` for pixel (film.x, film.y):
// the pixel filter's density at the film position over the image plane's
// area and cos^3 (pinhole), in the whole film's normalisation (one light
// subpath per camera subpath; see the header).
double cameraPdfDir(const Context& c, const Vec3& d) {
  const double cosT = dot(d, c.cam.viewAxis());
  if (!(cosT > 0)) return 0;
  float fx, fy;
  if (!c.cam.project(c.cam.position() + d, fx, fy)) return 0;
  const float f =
      c.filter.density(Vec2{fx - (float(c.film.x) + 0.5f), fy - (float(c.film.y) + 0.5f)});
  return double(f) / (double(c.cam.filmPlaneArea()) * cosT * cosT * cosT);
}

// The unit direction from a to b (one of them may lie at infinity).
Vec3 dirTo(const Vertex& a, const Vertex& b) {
  if (b.infinite) return b.envDir;
  if (a.infinite) return -a.envDir;
  return normalize(b.p - a.p);
}

// The density of the point where a ray from the environment's disk first hits
// `next`, per unit area there.
double diskPdfAt(const Context& c, const Vertex& light, const Vertex& next) {
  const double R = c.scene.boundingRadius();
  return std::abs(double(dot(next.ng, light.envDir))) / (double(kPi) * R * R);
}

// A solid-angle density at `from` toward `to` as an area density at `to`
// (unchanged toward a vertex at infinity).
double toArea(double pdfDir, const Vec3& from, const Vertex& to) {
  if (to.infinite) return pdfDir;
  const Vec3 d = to.p - from;
  const double dist2 = lengthSquared(d);
  if (!(dist2 > 0)) return 0;
  if (to.kind == Vertex::Kind::Camera) return pdfDir / dist2;
  return pdfDir * std::abs(double(dot(to.ng, d))) / (dist2 * std::sqrt(dist2));
}

// Density that `cur`, reached from `prev` (null at a subpath's start), samples
// `next`, as an area density at `next`.
double pdfArea(const Context& c, const Vertex& cur, const Vertex* prev, const Vertex& next) {
  const Vec3 w = dirTo(cur, next);
  double pdfDir = 0;
  if (cur.kind == Vertex::Kind::Camera) {
    pdfDir = cameraPdfDir(c, w);
  } else if (cur.kind == Vertex::Kind::Light && cur.infinite) {
    return next.infinite ? 0.0 : diskPdfAt(c, cur, next);
  } else if (cur.kind == Vertex::Kind::Light) {
    if (next.infinite) return 0;
    pdfDir = cur.deltaLight ? cur.deltaLight->pdfEmitDir(w)
                            : std::max(0.0f, dot(cur.ng, w)) * kInvPi;  // cosine-weighted emission
  } else if (prev && cur.bsdf) {
    const Vec3 wo = cur.frame.toLocal(dirTo(cur, *prev));
    pdfDir = cur.bsdf->pdf(wo, cur.frame.toLocal(w), cur.hit.uv);
  }
  return toArea(pdfDir, cur.p, next);
}

// The density of choosing light vertex v as a light subpath's start: its
// light's choice over its area, or the environment's density of its direction
// (a delta light's choice alone).
double lightOriginPdf(const Context& c, const Vertex& v) {
  if (v.deltaLight) return v.deltaLight->pmf;
  if (v.infinite) return c.scene.environmentPdf(v.envDir);
  return v.light ? double(v.light->areaLight->pmf) / double(v.light->area()) : 0.0;
}

// Veach's correction for shading normals when importance is transported
// (light subpaths): wo toward the light side, wi the scattered direction.
float shadingCorrection(const Vertex& v, const Vec3& wo, const Vec3& wi) {
  const Vec3 ns = v.frame.n;
  const float num = std::abs(dot(wo, ns)) * std::abs(dot(wi, v.ng));
  const float den = std::abs(dot(wo, v.ng)) * std::abs(dot(wi, ns));
  return den > 0 ? num / den : 0.0f;
}

// The BSDF at a surface vertex between its subpath's previous vertex and
// direction `wi` (world): radiance transport for camera subpaths, the adjoint
// (no refraction scaling, shading-normal correction) for light subpaths.
Color evalAt(const Vertex& v, const Vec3& wi, bool importance) {
  const Vec3 woL = v.frame.toLocal(v.wo), wiL = v.frame.toLocal(wi);
  // The shadowing term takes the light side's direction in both transports.
  Color f = v.bsdf->eval(woL, wiL, v.hit.uv) * shadowTerminator(v.hit, importance ? v.wo : wi);
  if (importance) f = f * (v.bsdf->adjointScale(woL, wiL) * shadingCorrection(v, v.wo, wi));
  return f;
}

Vertex surfaceVertex(const Hit& hit, const Vec3& rayDir, const Color& beta) {
  Vertex v;
  v.kind = Vertex::Kind::Surface;
  v.hit = hit;
  v.p = hit.p;
  v.ng = hit.ng;
  v.pError = hit.pError;
  v.frame = shadingFrame(hit);
  v.wo = -rayDir;
  v.bsdf = hit.shape->bsdf.get();
  v.nearSpecular = v.bsdf->isNearSpecular();
  v.light = hit.shape->isEmitter() ? hit.shape : nullptr;
  v.beta = beta;
  return v;
}

// The vertex a camera subpath ends on when it escapes to the environment.
Vertex environmentVertex(const Context& c, const Ray& ray, const Color& beta, double pdfDir) {
  Vertex e;
  e.infinite = true;
  e.envDir = ray.d;
  e.wo = -ray.d;
  e.beta = beta;
  e.Le = c.scene.environmentLe(ray.d);
  e.pdfFwd = pdfDir;
  return e;
}

// Samples the BSDF at the path's last vertex `cur` (hit `hit`): the next
// ray, the throughput and the densities both ways (the reverse one onto the
// vertex before). False when the path ends.
bool scatterAt(const RussianRoulette& rr, float rrScale, const Hit& hit, Sampler& sampler,
               std::vector<Vertex>& path, bool importance, Color& beta, double& pdfDir, Ray& ray) {
  Vertex& cur = path.back();
  const Vec3 woL = cur.frame.toLocal(cur.wo);
  const float uLobe = sampler.get1D();
  BSDFSample bs;
  if (!cur.bsdf->sample(woL, uLobe, sampler.get2D(), bs, hit.uv)) return false;
  const Vec3 wi = cur.frame.toWorld(bs.wi);
  Color w = bs.weight * shadowTerminator(hit, importance ? cur.wo : wi);
  if (importance) w = w * (cur.bsdf->adjointScale(woL, bs.wi) * shadingCorrection(cur, cur.wo, wi));
  double pdfRevDir = 0;
  if (bs.delta) {
    cur.delta = true;
    pdfDir = 0;
  } else {
    pdfDir = bs.pdf;
    pdfRevDir = cur.bsdf->pdf(bs.wi, woL, hit.uv);
  }
  Vertex& prev = path[path.size() - 2];
  prev.pdfRev = toArea(pdfRevDir, cur.p, prev);
  beta *= w;
  if (isBlack(beta) || !rr.survive(beta, int(path.size()) - 1, sampler.get1D(), rrScale))
    return false;
  ray = spawnRay(hit, wi);
  return true;
}

// Extends `path` by BSDF sampling from `ray`, whose direction the last vertex
// sampled with solid-angle density `pdfDir`.
void randomWalk(const Context& c, const RussianRoulette& rr, Ray ray, Color beta, double pdfDir,
                Sampler& sampler, std::vector<Vertex>& path, size_t maxVertices, bool importance,
                PathSample* features, uint64_t& rays) {
  float travelled = 0;
  bool featuresDone = features == nullptr;
  // Roulette judges the throughput against the subpath's start: a light
  // subpath's beta carries Le over the light's area density, so its size
  // depends on the scene's scale and brightness, not on what the walk lost.
  const float start = maxComponent(beta);
  const float rrScale = start > 0 && std::isfinite(start) ? start : 1.0f;
  while (path.size() < maxVertices) {
    Hit hit;
    ++rays;
    if (!c.scene.intersect(ray, hit)) {
      // A camera subpath that escapes ends on the environment (s = 0).
      if (!importance && c.scene.hasEnvironment())
        path.push_back(environmentVertex(c, ray, beta, pdfDir));
      return;
    }
    travelled += hit.t;
    Vertex v = surfaceVertex(hit, ray.d, beta);
    v.pdfFwd =
        path.back().infinite ? diskPdfAt(c, path.back(), v) : toArea(pdfDir, path.back().p, v);
    path.push_back(v);
    const Vertex& cur = path.back();
    if (!featuresDone && !cur.bsdf->isNearSpecular()) {
      features->albedo = featureAlbedo(*cur.bsdf, hit, cur.wo, cur.frame.toLocal(cur.wo));
      features->normal = hit.ns;
      features->depth = travelled;
      featuresDone = true;
    }
    if (path.size() >= maxVertices) return;
    if (!scatterAt(rr, rrScale, hit, sampler, path, importance, beta, pdfDir, ray)) return;
  }
}

double remap0(double p) {
  return p != 0 ? p : 1.0;
}

// Next event estimation picks a light point as seen from the vertex it
// connects to (a visible cone for a sphere), not as a light subpath starts:
// its area density of light vertex x0 from x1, or `origin` where the two
// sample alike (the environment; x1 the pinhole, light tracing's (1, 1)).
// Weights built on the origin density alone stay a partition of unity but
// undervalue NEE wherever it samples better than uniform over the area
// (veach-mis's spheres; docs/integrators.md).
double neeAreaPdf(const Context& c, const Vertex& x0, const Vertex& x1, double origin) {
  if (x0.infinite || !x0.light || x1.kind == Vertex::Kind::Camera) return origin;
  Hit h;
  h.p = x0.p;
  h.ng = x0.ng;
  h.shape = x0.light;
  const double nee = toArea(double(c.scene.lightPdf(x1.p, h)), x1.p, x0);
  return nee > 0 ? nee : origin;
}

// The densities of a path's vertices for the MIS weights: pL[i] and pC[i]
// the density of x_i when generated from the light side and from the
// camera side, and whether each vertex is a delta bounce, for the path
// light[0..s-1] + reversed camera[0..t-1] (light[0] replaced by
// *sampledLight when s = 1). On the stack: this runs for every connection
// (n <= 2 kMaxVertices).
struct PathDensities {
  int s, n;
  const std::vector<Vertex>& light;
  const std::vector<Vertex>& camera;
  const Vertex* sampledLight;
  double pL[2 * kMaxVertices], pC[2 * kMaxVertices];
  bool delta[2 * kMaxVertices];

  const Vertex& X(int i) const {
    if (i < s) return (s == 1 && sampledLight) ? *sampledLight : light[size_t(i)];
    return camera[size_t(n - 1 - i)];
  }

  PathDensities(const Context& c, const std::vector<Vertex>& l, const std::vector<Vertex>& cam,
                int s_, int t, const Vertex* sampled)
      : s(s_), n(s_ + t), light(l), camera(cam), sampledLight(sampled) {
    for (int i = 0; i < n; ++i) {
      const Vertex& v = X(i);
      pL[i] = i < s ? v.pdfFwd : v.pdfRev;
      pC[i] = i < s ? v.pdfRev : v.pdfFwd;
      delta[i] = v.delta;
    }
    if (s == 0) {
      // The camera subpath hit the light: x_0 as a light subpath would start.
      pL[0] = lightOriginPdf(c, X(0));
      Vertex x0 = X(0);
      x0.kind = Vertex::Kind::Light;
      if (n > 1) pL[1] = pdfArea(c, x0, nullptr, X(1));
    } else {
      // The connection x_{s-1} -- x_s: each side's density of the other's vertices.
      const Vertex& a = X(s - 1);
      const Vertex& b = X(s);
      pC[s - 1] = pdfArea(c, b, s + 1 < n ? &X(s + 1) : nullptr, a);
      if (s >= 2) pC[s - 2] = pdfArea(c, a, &b, X(s - 2));
      pL[s] = pdfArea(c, a, s >= 2 ? &X(s - 2) : nullptr, b);
      if (s + 1 < n) pL[s + 1] = pdfArea(c, b, &a, X(s + 1));
      delta[s - 1] = delta[s] = false;
    }
    delta[0] = false;      // the light's position
    delta[n - 1] = false;  // the pinhole
  }

  // Strategy k joins x_{k-1} and x_k; the pinhole never connects straight to
  // the environment (the camera subpath's escape is that path's strategy),
  // and no camera subpath hits a delta light.
  bool valid(int k) const {
    if (k == 0) return !X(0).deltaLight;
    if (k == 1 && n == 2 && X(0).infinite) return false;
    return !delta[k - 1] && !delta[k];
  }
};

// The power-heuristic weight of strategy s for the path light[0..s-1] +
// reversed camera[0..t-1] (light[0] replaced by *sampledLight when s = 1):
// p_s^2 / sum_k p_k^2 over the strategies k that can make the path, with
// p_{k+1} / p_k = pL[k] / pC[k].
double misWeight(const Context& c, const std::vector<Vertex>& light,
                 const std::vector<Vertex>& camera, int s, int t, const Vertex* sampledLight) {
  const PathDensities d(c, light, camera, s, t, sampledLight);
  const int n = d.n;
  // r runs over the densities with x0 always from the origin density; the
  // NEE strategy (k = 1) is then rescaled by its own density of x0, where it
  // can make the path at all.
  const double nee =
      n >= 3 && d.valid(1) ? neeAreaPdf(c, d.X(0), d.X(1), d.pL[0]) / remap0(d.pL[0]) : 1;
  double sum = 0, r = 1;
  for (int k = s + 1; k <= n - 1; ++k) {
    r *= remap0(d.pL[k - 1]) / remap0(d.pC[k - 1]);
    if (d.valid(k)) sum += k == 1 ? r * r * nee * nee : r * r;
  }
  r = 1;
  for (int k = s - 1; k >= 0; --k) {
    r *= remap0(d.pC[k]) / remap0(d.pL[k]);
    if (d.valid(k)) sum += k == 1 ? r * r * nee * nee : r * r;
  }
  return s == 1 ? 1 / (1 + sum / (nee * nee)) : 1 / (1 + sum);
}

bool visible(const Scene& scene, const Vertex& a, const Vertex& b, uint64_t& rays) {
  ++rays;
  if (b.infinite) return !scene.occludedToward(a.p, a.ng, a.pError, b.envDir);
  const Vec3 an = a.kind == Vertex::Kind::Camera ? Vec3(0, 0, 1) : a.ng;
  const Vec3 bn = b.kind == Vertex::Kind::Camera ? Vec3(0, 0, 1) : b.ng;
  return !scene.occluded(a.p, an, a.pError, b.p, bn, b.pError);
}

Vertex lightVertex(const Vec3& p, const Vec3& n, const Vec3& pError, const Shape* light,
                   const Color& Le) {
  Vertex y;
  y.kind = Vertex::Kind::Light;
  y.p = p;
  y.ng = n;
  y.pError = pError;
  y.light = light;
  y.Le = Le;
  return y;
}

Vertex cameraVertex(const PerspectiveCamera& cam) {
  Vertex z0;
  z0.kind = Vertex::Kind::Camera;
  z0.p = cam.position();
  z0.ng = cam.viewAxis();
  z0.pError = Vec3(0);
  z0.pdfFwd = 1;
  return z0;
}

// The camera subpath from `cameraRay`: up to `maxVertices` vertices, the
// first hit's features into `features` when given.
void cameraSubpath(const Context& c, const RussianRoulette& rr, const Ray& cameraRay,
                   Sampler& sampler, size_t maxVertices, PathSample* features,
                   std::vector<Vertex>& camera, uint64_t& rays) {
  camera.clear();
  camera.push_back(cameraVertex(c.cam));
  if (maxVertices > 1)
    randomWalk(c, rr, cameraRay, Color(1), cameraPdfDir(c, cameraRay.d), sampler, camera,
               maxVertices, false, features, rays);
}

// The light subpath: a point chosen by power and area, a cosine direction
// (for the environment, a point on the disk facing its sampled direction).
void lightSubpath(const Context& c, const RussianRoulette& rr, Sampler& sampler, size_t maxVertices,
                  std::vector<Vertex>& light, uint64_t& rays) {
  light.clear();
  const float uSel = sampler.get1D(), uShape = sampler.get1D();
  const Vec2 uPos = sampler.get2D(), uDir = sampler.get2D();
  EmissionSample es;
  if (maxVertices == 0 || !c.scene.sampleEmission(uSel, uShape, uPos, uDir, es)) return;
  Vertex y0 = lightVertex(es.p, es.n, es.pError, es.light, es.Le);
  if (es.delta) y0.deltaLight = es.source;
  Ray ray;
  Color beta;
  if (es.infinite) {
    // At infinity: its "position" is the direction, density pdfDir.
    y0.infinite = true;
    y0.envDir = -es.dir;
    y0.pdfFwd = es.pdfDir;
    beta = es.Le * float(1 / (es.pdfPos * es.pdfDir));
    ray.o = es.p;
  } else {
    // A point light has no cosine at its position and no surface to offset from.
    y0.pdfFwd = es.pdfPos;
    y0.beta = Color(float(1 / es.pdfPos));
    const float cosL = es.delta ? 1.0f : dot(es.n, es.dir);
    beta = es.Le * float(cosL / (es.pdfPos * es.pdfDir));
    ray.o = es.delta ? es.p : offsetRayOrigin(es.p, es.pError, es.n);
  }
  light.push_back(y0);
  ray.d = es.dir;
  if (maxVertices > 1)
    randomWalk(c, rr, ray, beta, es.pdfDir, sampler, light, maxVertices, true, nullptr, rays);
}

// Each thread's subpath buffers, reused from sample to sample (a vertex holds
// a whole hit record; growing fresh vectors per sample cost more than their
// contents).
struct Subpaths {
  std::vector<Vertex> camera, light;
};
Subpaths& threadSubpaths() {
  thread_local Subpaths buffers;
  return buffers;
}

// True when strategy (s, t)'s path reaches the camera from its emitter
// through near-specular vertices alone: its light is the emission AOV's.
bool throughSpecularOnly(const std::vector<Vertex>& light, const std::vector<Vertex>& camera, int s,
                         int t) {
  const int lastCamera = s == 0 ? t - 2 : t - 1;  // s = 0: camera[t - 1] is the emitter
  for (int i = 1; i <= lastCamera; ++i)
    if (!camera[size_t(i)].nearSpecular) return false;
  for (int i = 1; i < s; ++i)
    if (!light[size_t(i)].nearSpecular) return false;
  return true;
}

// Light tracing (t = 1): light subpath vertex s - 1 seen through the
// pinhole, its radiance splatted to every pixel whose filter covers its
// film position.
void connectToCamera(const Context& ctx, const std::vector<Vertex>& light,
                     const std::vector<Vertex>& camera, int s, std::vector<PixelSplat>& splats,
                     uint64_t& rays) {
  const Scene& scene = ctx.scene;
  const PerspectiveCamera& cam = ctx.cam;
  const Vertex& y = light[size_t(s - 1)];
  // A delta light itself is not seen: no camera ray can hit it, and path
  // tracing, which cannot show it, must agree.
  if (y.infinite || y.deltaLight || (s >= 2 && y.bsdf->isDelta())) return;
  float fx, fy;
  if (!cam.project(y.p, fx, fy)) return;
  const Vec3 toCam = cam.position() - y.p;
  const float dist2 = lengthSquared(toCam);
  const Vec3 w = toCam / std::sqrt(dist2);
  const float cosCam = dot(-w, cam.viewAxis());
  if (!(cosCam > 0) || !(dist2 > 0)) return;
  Color fy0;
  if (s == 1) {
    const float cosL = dot(y.ng, w);
    fy0 = cosL > 0 ? y.Le * cosL : Color(0);
  } else {
    fy0 = evalAt(y, w, true);
  }
  const Color base =
      y.beta * fy0 * float(1 / (double(cam.filmPlaneArea()) * cosCam * cosCam * cosCam * dist2));
  if (isBlack(base) || !visible(scene, y, camera[0], rays)) return;
  const float rad = ctx.filter.supportRadius();
  const int x0 = int(std::floor(fx - 0.5f - rad)), x1 = int(std::floor(fx - 0.5f + rad));
  const int y0 = int(std::floor(fy - 0.5f - rad)), y1 = int(std::floor(fy - 0.5f + rad));
  for (int py = std::max(0, y0); py <= std::min(scene.height() - 1, y1 + 1); ++py)
    for (int px = std::max(0, x0); px <= std::min(scene.width() - 1, x1 + 1); ++px) {
      const float f = ctx.filter.density(Vec2{fx - (float(px) + 0.5f), fy - (float(py) + 0.5f)});
      if (!(f > 0)) continue;
      Context pc = ctx;
      pc.film = {px, py, fx, fy};
      const double wgt = misWeight(pc, light, camera, s, 1, nullptr);
      const Color c = base * float(f * wgt);
      splats.push_back({uint32_t(py) * uint32_t(scene.width()) + uint32_t(px), c,
                        !isBlack(c) && throughSpecularOnly(light, camera, s, 1) ? c : Color(0)});
    }
}

// Next event estimation (s = 1): a light point chosen as seen from camera
// vertex t - 1, drawn from `sampler`.
Color connectToLight(const Context& ctx, const std::vector<Vertex>& light,
                     const std::vector<Vertex>& camera, int t, Sampler& sampler, uint64_t& rays) {
  const Vertex& z = camera[size_t(t - 1)];
  const float uLight = sampler.get1D(), uSelect = sampler.get1D();
  const Vec2 u = sampler.get2D();
  LightSample ls;
  if (!ctx.scene.sampleLight(z.p, uLight, uSelect, u, ls) || isBlack(ls.Le)) return Color(0);
  Vertex y0 = lightVertex(ls.p, ls.n, ls.pError, ls.light, ls.Le);
  if (ls.delta) y0.deltaLight = ls.source;
  y0.infinite = ls.infinite;
  y0.envDir = ls.dir;
  y0.pdfFwd = lightOriginPdf(ctx, y0);
  const Vec3 wi = dirTo(z, y0);
  const Color c = z.beta * evalAt(z, wi, false) * ls.Le / ls.pdf;
  if (isBlack(c) || !visible(ctx.scene, z, y0, rays)) return Color(0);
  return c * float(misWeight(ctx, light, camera, 1, t, &y0));
}

// An inner connection (s, t >= 2) between two surface vertices.
Color connectInner(const Context& ctx, const std::vector<Vertex>& light,
                   const std::vector<Vertex>& camera, int s, int t, uint64_t& rays) {
  const Vertex& y = light[size_t(s - 1)];
  const Vertex& z = camera[size_t(t - 1)];
  if (y.bsdf->isDelta()) return Color(0);
  const Vec3 d = z.p - y.p;
  const float dist2 = lengthSquared(d);
  if (!(dist2 > 0)) return Color(0);
  const Vec3 w = d / std::sqrt(dist2);
  const Color c = y.beta * evalAt(y, w, true) * evalAt(z, -w, false) * z.beta / dist2;
  if (isBlack(c) || !visible(ctx.scene, y, z, rays)) return Color(0);
  return c * float(misWeight(ctx, light, camera, s, t, nullptr));
}

// Strategy (s, t) on the given subpaths, MIS-weighted: the radiance it adds
// to the camera sample's own pixel; light tracing (t = 1) adds its radiance to
// `splats` instead. Next event estimation (s = 1, t >= 2) draws its light
// point from `sampler`.
Color connect(const Context& ctx, const std::vector<Vertex>& light,
              const std::vector<Vertex>& camera, int s, int t, Sampler& sampler,
              std::vector<PixelSplat>& splats, uint64_t& rays) {
  if (t == 1) {
    connectToCamera(ctx, light, camera, s, splats, rays);
    return Color(0);
  }
  const Vertex& z = camera[size_t(t - 1)];
  if (z.infinite) {
    // The camera subpath escaped to the environment: only s = 0 sees it.
    if (s != 0 || isBlack(z.Le)) return Color(0);
    return z.beta * z.Le * float(misWeight(ctx, light, camera, 0, t, nullptr));
  }
  if (s == 0) {
    // The camera subpath hit a light.
    if (!z.light) return Color(0);
    const Color Le = Scene::emitted(z.hit, z.wo);
    if (isBlack(Le)) return Color(0);
    return z.beta * Le * float(misWeight(ctx, light, camera, 0, t, nullptr));
  }
  if (z.bsdf->isDelta()) return Color(0);
  if (s == 1) return connectToLight(ctx, light, camera, t, sampler, rays);
  return connectInner(ctx, light, camera, s, t, rays);
}

}  // namespace

PathSample BidirectionalIntegrator::samplePass(const Scene& scene, const Ray& cameraRay,
                                               const FilmSample& film, Sampler& sampler,
                                               std::vector<PixelSplat>& splats,
                                               uint64_t& rays) const {
  return sampleWithFilter(scene, cameraRay, film, scene.pixelFilter(),
                          SampleStreams{sampler, sampler, sampler}, splats, rays);
}

PathSample BidirectionalIntegrator::sampleWithFilter(
    const Scene& scene, const Ray& cameraRay, const FilmSample& film, const PixelFilter& filter,
    const SampleStreams& streams, std::vector<PixelSplat>& splats, uint64_t& rays) const {
  const Context ctx{scene, scene.camera(), filter, film};
  PathSample out;
  // Up to max_depth segments on either side.
  const size_t maxCamera =
      maxDepth < 0 ? kMaxVertices : std::min(kMaxVertices, size_t(maxDepth) + 1);
  const size_t maxLight = maxDepth < 0 ? kMaxVertices : std::min(kMaxVertices, size_t(maxDepth));
  Subpaths& sub = threadSubpaths();
  cameraSubpath(ctx, rr, cameraRay, streams.camera, maxCamera, &out, sub.camera, rays);
  lightSubpath(ctx, rr, streams.light, maxLight, sub.light, rays);
  const std::vector<Vertex>& camera = sub.camera;
  const std::vector<Vertex>& light = sub.light;
  const int nC = int(camera.size()), nL = int(light.size());
  for (int t = 1; t <= nC; ++t)
    for (int s = 0; s <= std::max(nL, 1); ++s) {
      const int n = s + t;
      if (n < 2 || (maxDepth >= 0 && n - 1 > maxDepth)) continue;
      if (s > nL && !(s == 1 && t >= 2)) continue;
      const Color c = connect(ctx, light, camera, s, t, streams.connect, splats, rays);
      out.L += c;
      if (!isBlack(c) && throughSpecularOnly(light, camera, s, t)) out.emission += c;
    }
  return out;
}

PathSample BidirectionalIntegrator::sampleStrategy(const Scene& scene, const Ray& cameraRay,
                                                   const FilmSample& film,
                                                   const PixelFilter& filter, int s, int t,
                                                   const SampleStreams& streams,
                                                   std::vector<PixelSplat>& splats,
                                                   uint64_t& rays) const {
  if (size_t(s) > kMaxVertices || size_t(t) > kMaxVertices)
    throw Error("bdpt: a strategy's subpaths hold at most " + std::to_string(kMaxVertices) +
                " vertices");
  const Context ctx{scene, scene.camera(), filter, film};
  // Subpaths of exactly t and s vertices; no Russian roulette, since a
  // shorter subpath cannot make this strategy's path at all.
  RussianRoulette never;
  never.depth = 1 << 30;
  Subpaths& sub = threadSubpaths();
  PathSample out;
  cameraSubpath(ctx, never, cameraRay, streams.camera, size_t(t), nullptr, sub.camera, rays);
  if (sub.camera.size() != size_t(t)) return out;
  sub.light.clear();
  if (s >= 2 || (s == 1 && t == 1)) {
    lightSubpath(ctx, never, streams.light, size_t(s), sub.light, rays);
    if (sub.light.size() != size_t(s)) return out;
  }
  out.L = connect(ctx, sub.light, sub.camera, s, t, streams.connect, splats, rays);
  if (!isBlack(out.L) && throughSpecularOnly(sub.light, sub.camera, s, t)) out.emission = out.L;
  return out;
}

namespace {

// Subpaths of a given full path as the random walks would have stored them.
struct SplitPath {
  std::vector<Vertex> light, camera;
};

SplitPath splitPath(const Context& c, const std::vector<PathVertexInput>& path, int s) {
  const int n = int(path.size());
  auto vertex = [&](int i) {
    Vertex v;
    const PathVertexInput& in = path[size_t(i)];
    v.p = in.p;
    v.ng = in.ng;
    v.frame = Frame(in.ns);
    v.bsdf = in.bsdf;
    v.delta = in.delta;
    v.light = in.light;
    v.kind = i == n - 1        ? Vertex::Kind::Camera
             : i == 0 && s > 0 ? Vertex::Kind::Light
                               : Vertex::Kind::Surface;
    return v;
  };
  SplitPath sp;
  for (int i = 0; i < s; ++i) sp.light.push_back(vertex(i));
  for (int i = n - 1; i >= s; --i) sp.camera.push_back(vertex(i));
  // Directions toward each subpath's previous vertex.
  for (size_t k = 1; k < sp.light.size(); ++k)
    sp.light[k].wo = normalize(sp.light[k - 1].p - sp.light[k].p);
  for (size_t k = 1; k < sp.camera.size(); ++k)
    sp.camera[k].wo = normalize(sp.camera[k - 1].p - sp.camera[k].p);
  // Forward densities along each subpath, reverse ones from each successor.
  auto densities = [&](std::vector<Vertex>& sub, bool fromLight) {
    if (sub.empty()) return;
    sub[0].pdfFwd = fromLight ? lightOriginPdf(c, sub[0]) : 1.0;
    for (size_t k = 1; k < sub.size(); ++k) {
      sub[k].pdfFwd = pdfArea(c, sub[k - 1], k >= 2 ? &sub[k - 2] : nullptr, sub[k]);
      sub[k - 1].pdfRev =
          pdfArea(c, sub[k], k + 1 < sub.size() ? &sub[k + 1] : nullptr, sub[k - 1]);
    }
  };
  densities(sp.light, true);
  densities(sp.camera, false);
  // Through a delta lobe the walks record zero densities on both sides.
  for (std::vector<Vertex>* sub : {&sp.light, &sp.camera})
    for (size_t k = 1; k + 1 < sub->size(); ++k)
      if ((*sub)[k].delta) {
        (*sub)[k + 1].pdfFwd = 0;
        (*sub)[k - 1].pdfRev = 0;
      }
  return sp;
}

}  // namespace

double misWeightAsIntegrated(const Scene& scene, const std::vector<PathVertexInput>& path, int s,
                             const FilmSample& film) {
  const Context c{scene, scene.camera(), scene.pixelFilter(), film};
  const int n = int(path.size());
  SplitPath sp = splitPath(c, path, s);
  const Vertex* sampled = s == 1 ? &sp.light[0] : nullptr;
  return misWeight(c, sp.light, sp.camera, s, n - s, sampled);
}

std::vector<double> misWeightsOfPath(const Scene& scene, const std::vector<PathVertexInput>& path,
                                     const FilmSample& film) {
  const Context c{scene, scene.camera(), scene.pixelFilter(), film};
  const int n = int(path.size());
  // p_k for every strategy straight from the definition, in logs.
  std::vector<Vertex> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    v[i].p = path[i].p;
    v[i].ng = path[i].ng;
    v[i].frame = Frame(path[i].ns);
    v[i].bsdf = path[i].bsdf;
    v[i].light = path[i].light;
    v[i].kind = i == n - 1 ? Vertex::Kind::Camera : Vertex::Kind::Surface;
  }
  std::vector<double> pL(static_cast<size_t>(n)), pC(static_cast<size_t>(n));
  Vertex x0 = v[0];
  pL[0] = lightOriginPdf(c, x0);
  x0.kind = Vertex::Kind::Light;
  if (n > 1) pL[1] = pdfArea(c, x0, nullptr, v[1]);
  for (int i = 2; i < n; ++i) pL[i] = pdfArea(c, v[i - 1], &v[i - 2], v[i]);
  const double pNee = n >= 3 ? neeAreaPdf(c, x0, v[1], pL[0]) : pL[0];
  pC[n - 1] = 1;
  if (n > 1) pC[n - 2] = pdfArea(c, v[n - 1], nullptr, v[n - 2]);
  for (int i = n - 3; i >= 0; --i) pC[i] = pdfArea(c, v[i + 1], &v[i + 2], v[i]);
  std::vector<double> logp(size_t(n), 0), w(size_t(n), 0);
  auto isDelta = [&](int j) { return j > 0 && j < n - 1 && path[size_t(j)].delta; };
  auto valid = [&](int k) {
    if (n - k < 1) return false;
    if (k == 0) return true;
    const bool dA = k - 1 > 0 && path[k - 1].delta, dB = k < n - 1 && path[k].delta;
    return !dA && !dB;
  };
  double best = -INFINITY;
  for (int k = 0; k < n; ++k) {
    double lp = 0;
    for (int i = 0; i < n; ++i) {
      // A density through a delta lobe is a Dirac factor every valid
      // strategy shares: it cancels, so it counts as 1.
      const double p = i < k ? (i == 0 && k == 1           ? pNee
                                : i >= 1 && isDelta(i - 1) ? 1.0
                                                           : pL[i])
                             : (i + 1 < n && isDelta(i + 1) ? 1.0 : pC[i]);
      lp += std::log(p);
    }
    logp[k] = lp;
    if (valid(k)) best = std::max(best, lp);
  }
  double sum = 0;
  for (int k = 0; k < n; ++k)
    if (valid(k)) sum += std::exp(2 * (logp[k] - best));
  for (int k = 0; k < n; ++k) w[k] = valid(k) ? std::exp(2 * (logp[k] - best)) / sum : 0.0;
  return w;
}

}  // namespace kiln
