#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>

#include "render/core/error.h"
#include "render/core/progress.h"
#include "render/film/film.h"
#include "render/integrators/integrator.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"

namespace kiln {

RenderStats RayIntegrator::render(const Scene& scene, const Sampler& sampler, Film& film,
                                  const RenderOptions& opt) const {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const int w = film.width(), h = film.height();
  const int tilesX = (w + kTileSize - 1) / kTileSize, tilesY = (h + kTileSize - 1) / kTileSize;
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
                const int x1 = std::min(w, (tx + 1) * kTileSize),
                          y1 = std::min(h, (ty + 1) * kTileSize);
                for (int y = ty * kTileSize; y < y1; ++y)
                  for (int x = tx * kTileSize; x < x1; ++x) {
                    const uint32_t pixelIndex = uint32_t(y) * uint32_t(w) + uint32_t(x);
                    const int own = counts ? int((*counts)[pixelIndex]) : opt.spp;
                    const uint64_t s0 = first[pixelIndex] + uint64_t(std::min(done, own));
                    const uint64_t s1 = first[pixelIndex] + uint64_t(std::min(done + wave, own));
                    for (uint64_t s = s0; s < s1; ++s) {
                      smp->startSample(pixelIndex, s);
                      const Vec2 off = filter.sample(smp->get2D());
                      const Ray ray =
                          cam.generateRay(float(x) + 0.5f + off.x, float(y) + 0.5f + off.y);
                      film.add(x, y, s, sample(scene, ray, *smp, localRays));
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

}  // namespace kiln
