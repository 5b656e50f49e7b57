#include "render/integrators/pass_integrator.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>

#include "render/core/error.h"
#include "render/core/progress.h"
#include "render/film/film.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"

namespace kiln {

// Pass after pass, every pixel one sample; each pixel's pass value is one
// sample of the Film, indexed by the pass.
RenderStats PassIntegrator::render(const Scene& scene, const Sampler& sampler, Film& film,
                                   const RenderOptions& opt) const {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  const int w = film.width(), h = film.height();
  const uint64_t first = film.taken(0, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (film.taken(x, y) != first)
        throw Error(name() +
                    " renders whole-image passes, so every pixel needs the same sample count; "
                    "it cannot continue an adaptive film");
  int passes = opt.spp;
  if (opt.samplesPerPixel) {
    const std::vector<uint32_t>& c = *opt.samplesPerPixel;
    if (c.size() != size_t(w) * h) throw Error("the sample map does not match the film");
    for (uint32_t v : c)
      if (v != c[0])
        throw Error(name() +
                    " renders whole-image passes; it cannot follow a sample map (adaptive "
                    "sampling); use --integrator path");
    passes = c.empty() ? 0 : int(c[0]);
  }
  const int tilesX = (w + kTileSize - 1) / kTileSize, tilesY = (h + kTileSize - 1) / kTileSize;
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
              const int x1 = std::min(w, (tx + 1) * kTileSize),
                        y1 = std::min(h, (ty + 1) * kTileSize);
              for (int y = ty * kTileSize; y < y1; ++y)
                for (int x = tx * kTileSize; x < x1; ++x) {
                  const uint32_t pixelIndex = uint32_t(y) * uint32_t(w) + uint32_t(x);
                  smp->startSample(pixelIndex, index);
                  const Vec2 off = filter.sample(smp->get2D());
                  const float fx = float(x) + 0.5f + off.x, fy = float(y) + 0.5f + off.y;
                  own[pixelIndex] =
                      samplePass(scene, cam.generateRay(fx, fy), FilmSample{x, y, fx, fy}, *smp,
                                 splats[size_t(tile)], localRays);
                }
              rays += localRays;
              progress.advance(uint64_t(x1 - tx * kTileSize) * uint64_t(y1 - ty * kTileSize));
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

}  // namespace kiln
