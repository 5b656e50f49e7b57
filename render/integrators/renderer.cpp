#include "render/integrators/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

#include "render/core/error.h"
#include "render/core/progress.h"
#include "render/integrators/bdpt.h"
#include "render/integrators/mlt.h"

namespace kiln {

namespace {
constexpr int kTile = 16;

// True once the render must stop (cancelled, or past its time limit); `stop`
// makes every thread see it at once.
bool stopRequested(const RenderOptions& opt, double elapsed, std::atomic<bool>& stop) {
  if (stop.load(std::memory_order_relaxed)) return true;
  if ((opt.cancel && opt.cancel->load()) || (opt.timeLimit > 0 && elapsed > opt.timeLimit)) {
    stop = true;
    return true;
  }
  return false;
}

// A pass integrator's render: pass after pass, every pixel one sample; the
// splats of a pass are added in tile order (so the image does not depend on
// the threads) to the pixels they land on, and each pixel's pass value is
// one sample of the Film, indexed by the pass.
RenderStats renderPasses(const Scene& scene, const PassIntegrator& integrator,
                         const Sampler& sampler, Film& film, const RenderOptions& opt) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  const int w = film.width(), h = film.height();
  const uint64_t first = film.taken(0, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (film.taken(x, y) != first)
        throw Error(integrator.name() +
                    " renders whole-image passes, so every pixel needs the same sample count; "
                    "it cannot continue an adaptive film");
  int passes = opt.spp;
  if (opt.samplesPerPixel) {
    const std::vector<uint32_t>& c = *opt.samplesPerPixel;
    if (c.size() != size_t(w) * h) throw Error("the sample map does not match the film");
    for (uint32_t v : c)
      if (v != c[0])
        throw Error(integrator.name() +
                    " renders whole-image passes; it cannot follow a sample map (adaptive "
                    "sampling); use --integrator path");
    passes = c.empty() ? 0 : int(c[0]);
  }
  const int tilesX = (w + kTile - 1) / kTile, tilesY = (h + kTile - 1) / kTile;
  const PixelFilter& filter = scene.pixelFilter();
  const PerspectiveCamera& cam = scene.camera();
  const uint64_t rejectedBefore = film.rejectedSamples();
  std::atomic<uint64_t> rays{0};
  std::atomic<bool> stop{false};
  auto shouldStop = [&] { return stopRequested(opt, elapsed(), stop); };
  RenderStats stats;
  Progress progress("render", uint64_t(passes) * w * h, opt.progress);
  tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
  std::vector<PathSample> own(size_t(w) * h);
  std::vector<std::vector<PixelSplat>> splats(size_t(tilesX) * tilesY);
  std::vector<double> acc(size_t(w) * h * 3);
  double secondsPerPass = 0, lastCheckpoint = 0;
  const bool checkpoints = opt.checkpointEvery > 0 && opt.checkpoint;
  int done = 0;
  while (done < passes && !shouldStop()) {
    // Do not start a pass that cannot finish inside the time limit.
    if (opt.timeLimit > 0 && done > 0 && elapsed() + secondsPerPass > opt.timeLimit) {
      stats.stoppedEarly = true;
      break;
    }
    const double passStart = elapsed();
    const uint64_t index = first + uint64_t(done);
    for (auto& s : splats) s.clear();
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, tilesX * tilesY, 1),
          [&](const tbb::blocked_range<int>& r) {
            std::unique_ptr<Sampler> smp = sampler.clone();
            for (int tile = r.begin(); tile != r.end(); ++tile) {
              if (shouldStop()) return;
              const int tx = tile % tilesX, ty = tile / tilesX;
              uint64_t localRays = 0;
              const int x1 = std::min(w, (tx + 1) * kTile), y1 = std::min(h, (ty + 1) * kTile);
              for (int y = ty * kTile; y < y1; ++y)
                for (int x = tx * kTile; x < x1; ++x) {
                  const uint32_t pixelIndex = uint32_t(y) * uint32_t(w) + uint32_t(x);
                  smp->startSample(pixelIndex, index);
                  const Vec2 off = filter.sample(smp->get2D());
                  const float fx = float(x) + 0.5f + off.x, fy = float(y) + 0.5f + off.y;
                  own[pixelIndex] = integrator.samplePass(scene, cam.generateRay(fx, fy),
                                                          FilmSample{x, y, fx, fy}, *smp,
                                                          splats[size_t(tile)], localRays);
                }
              rays += localRays;
              progress.advance(uint64_t(x1 - tx * kTile) * uint64_t(y1 - ty * kTile));
            }
          },
          tbb::simple_partitioner());
    });
    if (stop) break;  // a cut pass is dropped whole: the film keeps whole passes
    std::fill(acc.begin(), acc.end(), 0.0);
    for (const auto& tileSplats : splats)
      for (const PixelSplat& s : tileSplats)
        for (int c = 0; c < 3; ++c) acc[size_t(s.pixel) * 3 + c] += double(s.L[c]);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * w + x;
        PathSample s = own[i];
        s.L = s.L + Color(float(acc[i * 3]), float(acc[i * 3 + 1]), float(acc[i * 3 + 2]));
        film.add(x, y, index, s);
      }
    ++done;
    secondsPerPass = elapsed() - passStart;
    if (checkpoints && done < passes && elapsed() - lastCheckpoint >= opt.checkpointEvery) {
      opt.checkpoint(film);
      lastCheckpoint = elapsed();
    }
  }
  progress.finish();
  stats.seconds = elapsed();
  stats.rays = rays;
  stats.samples = uint64_t(done) * w * h;
  stats.completedSpp = done;
  stats.stoppedEarly = stats.stoppedEarly || done < passes;
  stats.rejected = film.rejectedSamples() - rejectedBefore;
  return stats;
}
}  // namespace

RenderStats renderFilm(const Scene& scene, const Integrator& integrator, const Sampler& sampler,
                       Film& film, const RenderOptions& opt) {
  if (const auto* passes = dynamic_cast<const PassIntegrator*>(&integrator))
    return renderPasses(scene, *passes, sampler, film, opt);
  if (const auto* mlt = dynamic_cast<const MetropolisIntegrator*>(&integrator))
    return mlt->render(scene, sampler.seed(), film, opt, sampler.name());
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const int w = film.width(), h = film.height();
  const int tilesX = (w + kTile - 1) / kTile, tilesY = (h + kTile - 1) / kTile;
  const PixelFilter& filter = scene.pixelFilter();
  const PerspectiveCamera& cam = scene.camera();
  const uint64_t rejectedBefore = film.rejectedSamples();

  const std::vector<uint32_t>* counts = opt.samplesPerPixel;
  if (counts && counts->size() != size_t(w) * h)
    throw Error("the sample map has " + std::to_string(counts->size()) + " pixels, the film " +
                std::to_string(size_t(w) * h));
  // The most samples any pixel gets, and the total, for the waves and progress.
  uint64_t total = uint64_t(opt.spp) * w * h;
  int most = opt.spp;
  if (counts) {
    total = 0;
    most = 0;
    for (uint32_t c : *counts) {
      total += c;
      most = std::max(most, int(c));
    }
  }
  // Each pixel's first index, read before any sample of this call lands.
  std::vector<uint64_t> first(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) first[size_t(y) * w + x] = film.taken(x, y);

  std::atomic<uint64_t> rays{0}, samples{0};
  std::atomic<bool> stop{false};
  RenderStats stats;
  Progress progress("render", total, opt.progress);
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  auto shouldStop = [&] { return stopRequested(opt, elapsed(), stop); };

  tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
  // Samples a wave of `wave` per pixel after `done` would take.
  auto waveSamples = [&](int done, int wave) {
    if (!counts) return uint64_t(wave) * w * h;
    uint64_t n = 0;
    for (uint32_t c : *counts) n += uint64_t(std::clamp(int(c) - done, 0, wave));
    return n;
  };
  int done = 0;
  double secondsPerSample = 0;
  double lastCheckpoint = 0;
  const bool checkpoints = opt.checkpointEvery > 0 && opt.checkpoint;
  while (done < most && !shouldStop()) {
    int wave = std::min(std::max(done, 1), most - done);
    if (checkpoints && secondsPerSample > 0) {
      // Short enough waves that a checkpoint falls due about every interval.
      const double perSpp = secondsPerSample * double(w) * h;
      wave = std::max(1, std::min(wave, int(opt.checkpointEvery / perSpp)));
    }
    const uint64_t waveTotal = waveSamples(done, wave);
    // Do not start a wave that cannot finish inside the time limit; one that
    // overruns anyway is cut at the limit, tile by tile.
    if (opt.timeLimit > 0 && done > 0 &&
        elapsed() + secondsPerSample * double(waveTotal) > opt.timeLimit) {
      stats.stoppedEarly = true;
      break;
    }
    const double waveStart = elapsed();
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
                    const int own = counts ? int((*counts)[pixelIndex]) : opt.spp;
                    const uint64_t s0 = first[pixelIndex] + uint64_t(std::min(done, own));
                    const uint64_t s1 = first[pixelIndex] + uint64_t(std::min(done + wave, own));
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
    secondsPerSample = (elapsed() - waveStart) / double(std::max<uint64_t>(waveTotal, 1));
    if (checkpoints && !stop && done < most && elapsed() - lastCheckpoint >= opt.checkpointEvery) {
      opt.checkpoint(film);
      lastCheckpoint = elapsed();
    }
  }
  progress.finish();
  stats.seconds = elapsed();
  stats.rays = rays;
  stats.samples = samples;
  stats.completedSpp = done;
  stats.stoppedEarly = stats.stoppedEarly || done < most;
  stats.rejected = film.rejectedSamples() - rejectedBefore;
  return stats;
}

Film renderWith(const Scene& scene, const std::string& integrator, const std::string& sampler,
                int spp, uint64_t seed, int threads) {
  return renderWith(scene, *createIntegrator(integrator, scene.integratorNode()), sampler, spp,
                    seed, threads);
}

Film renderWith(const Scene& scene, const Integrator& integrator, const std::string& sampler,
                int spp, uint64_t seed, int threads) {
  auto smp = createSampler(sampler, seed, spp);
  Film film(scene.width(), scene.height());
  RenderOptions opt;
  opt.spp = spp;
  opt.threads = threads;
  renderFilm(scene, integrator, *smp, film, opt);
  return film;
}

}  // namespace kiln
