#include "renderer.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>

#include "progress.h"

namespace kiln {

namespace {
constexpr int kTile = 16;
}

RenderStats renderFilm(const Scene& scene, const Integrator& integrator, const Sampler& sampler,
                       Film& film, const RenderOptions& opt) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const int w = film.width(), h = film.height();
  const int tilesX = (w + kTile - 1) / kTile, tilesY = (h + kTile - 1) / kTile;
  const PixelFilter& filter = scene.pixelFilter();
  const PerspectiveCamera& cam = scene.camera();
  const uint64_t rejectedBefore = film.rejectedSamples();

  std::atomic<uint64_t> rays{0}, samples{0};
  std::atomic<bool> stop{false};
  RenderStats stats;
  Progress progress("render", uint64_t(opt.spp) * w * h, opt.progress);
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  auto shouldStop = [&] {
    if (stop.load(std::memory_order_relaxed)) return true;
    if ((opt.cancel && opt.cancel->load()) || (opt.timeLimit > 0 && elapsed() > opt.timeLimit)) {
      stop = true;
      return true;
    }
    return false;
  };

  tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
  int done = 0;
  double secondsPerSpp = 0;
  while (done < opt.spp && !shouldStop()) {
    const int wave = std::min(std::max(done, 1), opt.spp - done);
    // Do not start a wave that cannot finish inside the time limit; one that
    // overruns anyway is cut at the limit, tile by tile.
    if (opt.timeLimit > 0 && done > 0 && elapsed() + secondsPerSpp * wave > opt.timeLimit) {
      stats.stoppedEarly = true;
      break;
    }
    const double waveStart = elapsed();
    const uint64_t s0 = opt.firstSample + uint64_t(done), s1 = s0 + uint64_t(wave);
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range2d<int>(0, tilesY, 1, 0, tilesX, 1),
          [&](const tbb::blocked_range2d<int>& r) {
            std::unique_ptr<Sampler> smp = sampler.clone();
            for (int ty = r.rows().begin(); ty != r.rows().end(); ++ty)
              for (int tx = r.cols().begin(); tx != r.cols().end(); ++tx) {
                if (shouldStop()) return;
                uint64_t localRays = 0, localSamples = 0;
                const int x1 = std::min(w, (tx + 1) * kTile), y1 = std::min(h, (ty + 1) * kTile);
                for (int y = ty * kTile; y < y1; ++y)
                  for (int x = tx * kTile; x < x1; ++x) {
                    const uint32_t pixelIndex = uint32_t(y) * uint32_t(w) + uint32_t(x);
                    for (uint64_t s = s0; s < s1; ++s) {
                      smp->startSample(pixelIndex, s);
                      const Vec2 off = filter.sample(smp->get2D());
                      const Ray ray =
                          cam.generateRay(float(x) + 0.5f + off.x, float(y) + 0.5f + off.y);
                      film.add(x, y, s, integrator.sample(scene, ray, *smp, localRays));
                      ++localSamples;
                    }
                  }
                rays += localRays;
                samples += localSamples;
                progress.advance(localSamples);
              }
          },
          tbb::simple_partitioner());
    });
    if (!stop) done += wave;
    secondsPerSpp = (elapsed() - waveStart) / wave;
  }
  progress.finish();
  stats.seconds = elapsed();
  stats.rays = rays;
  stats.samples = samples;
  stats.completedSpp = done;
  stats.stoppedEarly = stats.stoppedEarly || done < opt.spp;
  stats.rejected = film.rejectedSamples() - rejectedBefore;
  return stats;
}

Film renderWith(const Scene& scene, const std::string& integrator, const std::string& sampler,
                int spp, uint64_t seed, int threads) {
  auto it = createIntegrator(integrator, scene.integratorNode());
  auto smp = createSampler(sampler, seed, spp);
  Film film(scene.width(), scene.height());
  RenderOptions opt;
  opt.spp = spp;
  opt.threads = threads;
  renderFilm(scene, *it, *smp, film, opt);
  return film;
}

}  // namespace kiln
