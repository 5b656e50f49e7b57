#include "render/integrators/pass_integrator.h"

#include <algorithm>
#include <atomic>
#include <chrono>

#include "render/core/error.h"
#include "render/film/film.h"
#include "render/integrators/render_loop.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"

namespace kiln {

namespace {

// The film's common sample count and the passes asked for: every pixel must
// hold the same count and a sample map must ask the same of every pixel.
uint64_t checkWholePasses(const std::string& name, const Film& film, const RenderOptions& opt,
                          int& passes) {
  const int w = film.width(), h = film.height();
  const uint64_t first = film.taken(0, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (film.taken(x, y) != first)
        throw Error(name +
                    " renders whole-image passes, so every pixel needs the same sample count; "
                    "it cannot continue an adaptive film");
  passes = opt.spp;
  if (opt.samplesPerPixel) {
    const std::vector<uint32_t>& c = *opt.samplesPerPixel;
    if (c.size() != size_t(w) * h) throw Error("the sample map does not match the film");
    for (uint32_t v : c)
      if (v != c[0])
        throw Error(name +
                    " renders whole-image passes; it cannot follow a sample map (adaptive "
                    "sampling); use --integrator path");
    passes = c.empty() ? 0 : int(c[0]);
  }
  return first;
}

// Each pixel's own value plus the splats every tile made onto it (and their
// emission parts): one film sample per pixel, at `index`.
void addPass(const std::vector<PathSample>& own, const std::vector<std::vector<PixelSplat>>& splats,
             uint64_t index, std::vector<double>& acc, Film& film) {
  const int w = film.width(), h = film.height();
  std::fill(acc.begin(), acc.end(), 0.0);
  for (const auto& tileSplats : splats)
    for (const PixelSplat& s : tileSplats)
      for (int c = 0; c < 3; ++c) {
        acc[size_t(s.pixel) * 6 + c] += double(s.L[c]);
        acc[size_t(s.pixel) * 6 + 3 + c] += double(s.emission[c]);
      }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double* a = &acc[(size_t(y) * w + x) * 6];
      PathSample s = own[size_t(y) * w + x];
      s.L = s.L + Color(float(a[0]), float(a[1]), float(a[2]));
      s.emission = s.emission + Color(float(a[3]), float(a[4]), float(a[5]));
      film.add(x, y, index, s);
    }
}

}  // namespace

// Pass after pass, every pixel one sample; each pixel's pass value is one
// sample of the Film, indexed by the pass. A cut pass is dropped whole: the
// film keeps whole passes.
RenderStats PassIntegrator::render(const Scene& scene, const Sampler& sampler, Film& film,
                                   const RenderOptions& opt) const {
  int passes = 0;
  const uint64_t first = checkWholePasses(name(), film, opt, passes);
  const int w = film.width(), h = film.height();
  const PixelFilter& filter = scene.pixelFilter();
  const PerspectiveCamera& cam = scene.camera();
  RenderLoop loop(opt, film);
  loop.startProgress(uint64_t(passes) * w * h);
  std::vector<PathSample> own(size_t(w) * h);
  std::vector<std::vector<PixelSplat>> splats(size_t(loop.tileCount()));
  std::vector<double> acc(size_t(w) * h * 6);
  double secondsPerPass = 0;
  int done = 0;
  while (done < passes && !loop.shouldStop()) {
    // Do not start a pass that cannot finish inside the time limit.
    if (loop.wouldOverrun(secondsPerPass, done > 0)) break;
    const double passStart = loop.elapsed();
    const uint64_t index = first + uint64_t(done);
    for (auto& s : splats) s.clear();
    loop.forEachTile(sampler, [&](const Tile& t, Sampler& smp, uint64_t& rays) {
      for (int y = t.y0; y < t.y1; ++y)
        for (int x = t.x0; x < t.x1; ++x) {
          const uint32_t pixelIndex = uint32_t(y) * uint32_t(w) + uint32_t(x);
          smp.startSample(pixelIndex, index);
          const Vec2 off = filter.sample(smp.get2D());
          const float fx = float(x) + 0.5f + off.x, fy = float(y) + 0.5f + off.y;
          own[pixelIndex] = samplePass(scene, cam.generateRay(fx, fy), FilmSample{x, y, fx, fy},
                                       smp, splats[size_t(t.index)], rays);
        }
      loop.advance(t.pixels());
    });
    if (loop.stopped()) break;
    addPass(own, splats, index, acc, film);
    ++done;
    secondsPerPass = loop.elapsed() - passStart;
    loop.checkpointIfDue(film, done < passes);
  }
  return loop.finish(film, uint64_t(done) * w * h, done, passes);
}

}  // namespace kiln
