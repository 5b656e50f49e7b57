#include "cache/record_sampling.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/integrators/path.h"
#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"

namespace kiln {

namespace {

// Sample indices far above any camera sample's, so a record's rays never
// reuse the random numbers of the pixel's camera samples.
constexpr uint64_t kRecordSampleBase = uint64_t(1) << 48;

}  // namespace

IrradianceRecord sampleRecord(const Scene& scene, const PathIntegrator& path,
                              const CacheSettings& settings, const RecordRequest& req,
                              uint64_t& rays) {
  const int M = std::max(1, int(std::lround(std::sqrt(settings.hemisphereRays / kPi))));
  const int N = std::max(1, int(std::lround(double(settings.hemisphereRays) / M)));
  const Frame frame(req.n);
  IndependentSampler sampler(hashCombine(req.seed, 0x1cac4e5ULL), 1);
  std::vector<Color> L(size_t(M) * N);
  std::vector<float> r(size_t(M) * N);
  PathSample unused;
  CameraPath tracer(unused, rays);  // counts rays; its features go unused
  for (int j = 0; j < M; ++j)
    for (int k = 0; k < N; ++k) {
      const size_t c = size_t(j) * N + k;
      sampler.startSample(req.pixel, kRecordSampleBase + c);
      const Vec2 u = sampler.get2D();
      // Cosine-weighted stratum (j, k): sin^2(theta) uniform in [j, j+1) / M.
      const float sin2 = (j + u.x) / M;
      const float sinT = std::sqrt(sin2), cosT = std::sqrt(std::max(0.0f, 1 - sin2));
      const float phi = 2 * kPi * (k + u.y) / N;
      const Vec3 local(sinT * std::cos(phi), sinT * std::sin(phi), cosT);
      const Ray ray = spawnRay(*req.hit, frame.toWorld(local));
      Hit y;
      const auto sp = tracer.trace(scene, ray, y);
      Color Lc(0);
      if (!sp) {
        r[c] = INFINITY;
        if (req.includeDirect) Lc = scene.environmentLe(ray.d);
      } else {
        r[c] = y.t;
        if (req.includeDirect) Lc = Scene::emitted(y, sp->wo);
        path.extend(scene, y, *sp, req.depth + 1, Color(1), sampler, tracer, Lc, rays);
      }
      // A NaN or Inf from one path would poison every pixel the record reaches.
      L[c] = isFinite(Lc) ? Lc : Color(0);
    }

  IrradianceRecord rec;
  rec.p = req.hit->p;
  rec.n = req.n;
  rec.pixel = req.pixel;
  rec.pixelSize = req.pixelSize;
  const float cell = kPi / float(M * N);
  for (const Color& Lc : L) rec.E += Lc * cell;
  // Per azimuth k: the rotational gradient, and the translational one from
  // the walls between theta-neighbours (j-1, j) and between phi-neighbours
  // (k-1, k), which move as the point moves at a rate set by the nearer
  // surface behind them. The rotational gradient weighs each cell by its
  // centre's direction (Ward & Heckbert), not the jittered ray's: a ray near
  // the horizon has an unbounded tan(theta), and the centres' v_k cancel
  // exactly under uniform light.
  for (int k = 0; k < N; ++k) {
    const float phiMid = 2 * kPi * (k + 0.5f) / N, phiWall = 2 * kPi * k / N;
    const Vec3 uk = frame.toWorld(Vec3(std::cos(phiMid), std::sin(phiMid), 0));
    const Vec3 vMid = frame.toWorld(Vec3(-std::sin(phiMid), std::cos(phiMid), 0));
    const Vec3 vWall = frame.toWorld(Vec3(-std::sin(phiWall), std::cos(phiWall), 0));
    Color tanSum(0), thetaSum(0), phiSum(0);
    for (int j = 0; j < M; ++j) {
      const size_t c = size_t(j) * N + k;
      const float sin2Mid = (j + 0.5f) / M;
      tanSum += L[c] * std::sqrt(sin2Mid / (1 - sin2Mid));
      const float sinLo = std::sqrt(float(j) / M), sinHi = std::sqrt(float(j + 1) / M);
      if (j > 0) {
        const size_t below = c - N;
        const float rmin = std::min(r[c], r[below]);
        const float cos2 = 1 - float(j) / M;
        if (std::isfinite(rmin) && rmin > 0) thetaSum += (L[c] - L[below]) * (sinLo * cos2 / rmin);
      }
      const size_t left = size_t(j) * N + (k + N - 1) % N;
      const float rmin = std::min(r[c], r[left]);
      if (N > 1 && std::isfinite(rmin) && rmin > 0)
        phiSum += (L[c] - L[left]) * ((sinHi - sinLo) / rmin);
    }
    for (int ch = 0; ch < 3; ++ch) {
      rec.gradR[ch] += vMid * (tanSum[ch] * cell);
      rec.gradT[ch] += uk * (2 * kPi / N * thetaSum[ch]) + vWall * phiSum[ch];
    }
  }

  // Split-sphere radius: the harmonic mean (Ward 1988) or the nearest hit.
  double invSum = 0;
  float nearest = INFINITY;
  for (float d : r) {
    if (std::isfinite(d) && d > 0) invSum += 1.0 / d;
    nearest = std::min(nearest, d);
  }
  float R = settings.radius == CacheSettings::Radius::Harmonic
                ? (invSum > 0 ? float(double(r.size()) / invSum) : INFINITY)
                : nearest;
  // Křivánek et al. 2006: the radius within which the first-order change of
  // irradiance stays below the irradiance itself.
  const float g = length(luminanceGradient(rec)), e = luminance(rec.E);
  if (g > 0 && e > 0) R = std::min(R, e / g);
  rec.R = R;
  return rec;
}

}  // namespace kiln
