// `kiln bench rays`: raw Embree throughput against the path integrator's.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <vector>

#include "bench/bench.h"
#include "render/core/hash.h"
#include "render/core/warp.h"
#include "render/integrators/renderer.h"

namespace kiln::cli {

namespace {

// Raw Embree throughput: incoherent rays with origins uniform in the scene's
// bounds and directions uniform on the sphere, traced with rtcIntersect1.
double embreeRaysPerSecond(const Scene& scene, int64_t count, int threads) {
  const Bounds b = scene.bounds();
  const Vec3 ext = b.hi - b.lo;
  const int64_t chunk = 4096;
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  // Ray generation sits outside the timed region: rays are made per chunk
  // first, then traced.
  const int64_t chunks = (count + chunk - 1) / chunk;
  std::vector<RTCRayHit> rays(size_t(chunks * chunk));
  arena.execute([&] {
    tbb::parallel_for(int64_t(0), chunks * chunk, [&](int64_t i) {
      const uint64_t h = hash4(7, uint64_t(i), 0, 0);
      const Vec3 o =
          b.lo + ext * Vec3(toUnitFloat(h), toUnitFloat(mix64(h + 1)), toUnitFloat(mix64(h + 2)));
      const Vec3 d = squareToUniformSphere({toUnitFloat(mix64(h + 3)), toUnitFloat(mix64(h + 4))});
      RTCRayHit& r = rays[size_t(i)];
      r.ray.org_x = o.x, r.ray.org_y = o.y, r.ray.org_z = o.z;
      r.ray.dir_x = d.x, r.ray.dir_y = d.y, r.ray.dir_z = d.z;
      r.ray.tnear = 0, r.ray.tfar = INFINITY, r.ray.mask = 0xffffffff, r.ray.flags = 0,
      r.ray.time = 0;
      r.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      r.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    });
  });
  RTCScene rs = scene.embreeScene();
  const auto t0 = std::chrono::steady_clock::now();
  arena.execute([&] {
    tbb::parallel_for(int64_t(0), chunks, [&](int64_t c) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      for (int64_t i = c * chunk; i < (c + 1) * chunk; ++i)
        rtcIntersect1(rs, &ctx, &rays[size_t(i)]);
    });
  });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return double(chunks * chunk) / secs;
}

}  // namespace

void runBenchRays(const BenchRaysArgs& a) {
  SceneOverrides ov;
  ov.defines = parseDefines(a.defines);
  ov.spp = a.spp;
  ov.integrator = "path";
  const auto loadStart = std::chrono::steady_clock::now();
  auto scene = Scene::load(a.scene, ov);
  const double loadSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loadStart).count();
  auto integrator = createIntegrator("path", scene->integratorNode());
  auto sampler = createSampler("independent", 0, scene->spp());

  // Warm up caches and the TBB pool once so neither measurement pays for it.
  embreeRaysPerSecond(*scene, 1 << 16, a.threads);
  const double raw = embreeRaysPerSecond(*scene, a.rays, a.threads);

  Film film(scene->width(), scene->height());
  RenderOptions opt;
  opt.spp = scene->spp();
  opt.threads = a.threads;
  const RenderStats st = renderFilm(*scene, *integrator, *sampler, film, opt);
  const double pathRays = double(st.rays) / st.seconds;
  const double pathSamples = double(st.samples) / st.seconds;

  std::printf("scene: %s (%dx%d, %d spp, path, max_depth %d)\n", a.scene.c_str(), scene->width(),
              scene->height(), scene->spp(), integrator->maxDepth);
  size_t triangles = 0;
  for (const auto& sh : scene->shapes())
    if (auto* m = dynamic_cast<const TriangleMesh*>(sh.get())) triangles += m->triangleCount();
  std::printf("load: %.2f s (%zu shapes, %zu triangles; BVH build %.2f s of it)\n", loadSeconds,
              scene->shapes().size(), triangles, scene->bvhSeconds());
  std::printf("threads: %d\n", a.threads > 0 ? a.threads : tbb::this_task_arena::max_concurrency());
  std::printf("(a) embree rtcIntersect1, incoherent: %10.3f M rays/s (%lld rays)\n", raw / 1e6,
              (long long)a.rays);
  std::printf(
      "(b) path integrator:                  %10.3f M rays/s, %.3f M samples/s, %.2f rays/sample\n",
      pathRays / 1e6, pathSamples / 1e6, double(st.rays) / double(st.samples));
  std::printf("ratio b/a: %.3f\n", pathRays / raw);
}

}  // namespace kiln::cli
