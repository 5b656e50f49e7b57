#include <algorithm>
#include <atomic>
#include <chrono>

#include <tbb/parallel_for.h>

#include "render/core/error.h"
#include "render/film/film.h"
#include "render/integrators/integrator.h"
#include "render/integrators/render_loop.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"

namespace kiln {

namespace {

// Which samples a wave adds: each pixel's from its first index plus `done`
// to plus done + wave, capped at its own count (the sample map's, or spp).
struct Wave {
  const std::vector<uint32_t>* counts;
  int spp;
  // Each pixel's first index, read before this call; empty: all 0.
  const std::vector<uint64_t>& firsts;
  int done, wave;

  int own(uint32_t pixel) const { return counts ? int((*counts)[pixel]) : spp; }
  uint64_t first(uint32_t pixel) const { return firsts.empty() ? 0 : firsts[pixel]; }
  // Samples this wave takes over the film of `pixels` pixels.
  uint64_t total(uint64_t pixels) const {
    if (!counts) return uint64_t(wave) * pixels;
    uint64_t n = 0;
    for (uint32_t c : *counts) n += uint64_t(std::clamp(int(c) - done, 0, wave));
    return n;
  }
};

// A wave's samples of one tile; returns how many it took.
uint64_t renderTile(const RayIntegrator& integrator, const Scene& scene, const Tile& t,
                    Sampler& smp, const Wave& wave, Film& film, uint64_t& rays) {
  const PixelFilter& filter = scene.pixelFilter();
  const PerspectiveCamera& cam = scene.camera();
  const int w = film.width();
  uint64_t taken = 0;
  for (int y = t.y0; y < t.y1; ++y)
    for (int x = t.x0; x < t.x1; ++x) {
      const uint32_t pixelIndex = uint32_t(y) * uint32_t(w) + uint32_t(x);
      const int own = wave.own(pixelIndex);
      const uint64_t s0 = wave.first(pixelIndex) + uint64_t(std::min(wave.done, own));
      const uint64_t s1 = wave.first(pixelIndex) + uint64_t(std::min(wave.done + wave.wave, own));
      for (uint64_t s = s0; s < s1; ++s) {
        smp.startSample(pixelIndex, s);
        const Vec2 off = filter.sample(smp.get2D());
        const Ray ray = cam.generateRay(float(x) + 0.5f + off.x, float(y) + 0.5f + off.y);
        film.add(x, y, s, integrator.sample(scene, ray, smp, rays));
        ++taken;
      }
    }
  return taken;
}

// The most samples a retiring render's tile takes between two looks at
// whether to stop (a few hundredths of a second).
constexpr uint64_t kRetiringWaveSamples = 1 << 16;

}  // namespace

// Waves of samples over the tiles, each wave as many samples per pixel as
// were taken before it (1, 1, 2, 4, ...), so the pace measured on the ones
// before decides whether the next fits the time limit and when a checkpoint
// falls due. A retiring film (uniform counts, no time limit, no periodic
// checkpoints: nothing to pace) takes one wave of every sample, and each
// tile's block of the film retires as the tile is done.
RenderStats RayIntegrator::render(const Scene& scene, const Sampler& sampler, Film& film,
                                  const RenderOptions& opt) const {
  if (!findsDeltaLights() && scene.hasDeltaLights())
    throw Error(scene.file(), 0,
                "the " + name() +
                    " integrator finds light only by hitting emitters, and no ray hits a point, "
                    "spot or directional light; use path, nee, direct, bdpt, pssmlt, mmlt or ic");
  const int w = film.width(), h = film.height();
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
  // A blank film's pixels all start at 0: neither it nor the list of first
  // indices is touched before the render.
  std::vector<uint64_t> first;
  if (!film.blank()) {
    first.resize(size_t(w) * h);
    tbb::parallel_for(0, h, [&](int y) {
      for (int x = 0; x < w; ++x) first[size_t(y) * w + x] = film.taken(x, y);
    });
  }
  const bool retire = film.retiring() && !counts && opt.timeLimit <= 0 && !opt.checkpoint;
  static_assert(Film::kBlockSide == kTileSize, "a block of the film is a tile");
  RenderLoop loop(opt, film);
  loop.startProgress(total);
  std::atomic<uint64_t> samples{0};
  int done = 0;
  double secondsPerSample = 0;
  while (done < most && !loop.shouldStop()) {
    Wave wave{counts, opt.spp, first, done,
              retire ? most : std::min(std::max(done, 1), most - done)};
    if (loop.checkpoints() && secondsPerSample > 0) {
      // Short enough waves that a checkpoint falls due about every interval.
      const double perSpp = secondsPerSample * double(w) * h;
      wave.wave = std::max(1, std::min(wave.wave, int(opt.checkpointEvery / perSpp)));
    }
    const uint64_t waveTotal = wave.total(uint64_t(w) * h);
    // Do not start a wave that cannot finish inside the time limit; one that
    // overruns anyway is cut at the limit, tile by tile.
    if (loop.wouldOverrun(secondsPerSample * double(waveTotal), done > 0)) break;
    const double waveStart = loop.elapsed();
    loop.forEachTile(sampler, [&](const Tile& t, Sampler& smp, uint64_t& rays) {
      auto take = [&](const Wave& of) {
        const uint64_t taken = renderTile(*this, scene, t, smp, of, film, rays);
        samples += taken;
        loop.advance(taken);
      };
      if (!retire) return take(wave);
      // The tile's samples in waves of its own, each of at most
      // kRetiringWaveSamples, so that a stop is seen soon whatever the spp;
      // a tile stopped short keeps its exact sums.
      const int step = std::max(1, int(kRetiringWaveSamples / t.pixels()));
      for (int d = 0; d < most;) {
        const Wave part{counts, opt.spp, first, d, std::min({std::max(d, 1), step, most - d})};
        take(part);
        d += part.wave;
        if (d < most && loop.shouldStop()) return;
      }
      film.retireBlock(t.index);
    });
    if (!loop.stopped()) done += wave.wave;
    secondsPerSample = (loop.elapsed() - waveStart) / double(std::max<uint64_t>(waveTotal, 1));
    loop.checkpointIfDue(film, done < most);
  }
  return loop.finish(film, samples, done, most);
}

}  // namespace kiln
