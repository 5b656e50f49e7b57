// `kiln bench samplers`: the lecture's sampling-pattern study. Direct light on
// a soft shadow, each pattern at 4..4096 spp against a ground truth; prints
// relMSE at 64 spp and the log-log convergence slopes, writes the image strip
// (PNG) and the convergence plot (SVG).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "bench/bench.h"
#include "reconstruct/metrics/metrics.h"
#include "render/core/error.h"
#include "render/integrators/renderer.h"
#include "render/io/image_io.h"
#include "report/svg_plot.h"

namespace kiln::cli {

namespace {

RGBImage renderRGB(const Scene& scene, const std::string& sampler, int spp, uint64_t seed,
                   int threads) {
  return filmMean(renderWith(scene, scene.integratorType(), sampler, spp, seed, threads));
}

// Least-squares slope of log(y) against log(x).
double logLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = double(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// Pixels where the ground truth has a discontinuity inside or next to them
// (shadow edges and the occluder's silhouette): the top fifth by gradient.
std::vector<unsigned char> edgeMask(const RGBImage& gt) {
  const int w = gt.width, h = gt.height;
  std::vector<double> g(size_t(w) * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto lum = [&](int u, int v) {
        u = std::clamp(u, 0, w - 1), v = std::clamp(v, 0, h - 1);
        return luminance(Color(gt.at(u, v, 0), gt.at(u, v, 1), gt.at(u, v, 2)));
      };
      const double gx = lum(x + 1, y) - lum(x - 1, y), gy = lum(x, y + 1) - lum(x, y - 1);
      g[size_t(y) * w + x] = std::sqrt(gx * gx + gy * gy);
    }
  std::vector<double> sorted = g;
  std::sort(sorted.begin(), sorted.end());
  const double cut = sorted[sorted.size() * 4 / 5];
  std::vector<unsigned char> m(g.size());
  for (size_t i = 0; i < g.size(); ++i) m[i] = g[i] > cut;
  return m;
}

void writeStrip(const std::vector<RGBImage>& images, const std::string& path) {
  const int w = images[0].width, h = images[0].height, gap = 2;
  const int W = int(images.size()) * (w + gap) - gap;
  std::vector<float> rgb(size_t(W) * h * 3, 1.0f);
  for (size_t k = 0; k < images.size(); ++k)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c)
          rgb[(size_t(y) * W + size_t(k) * (w + gap) + x) * 3 + c] = images[k].at(x, y, c);
  writeRGBPNG(rgb, W, h, path);
}

}  // namespace

void runBenchSamplers(const BenchSamplersArgs& a) {
  SceneOverrides ov;
  ov.defines = parseDefines(a.defines);
  auto scene = Scene::load(a.scene, ov);
  const std::filesystem::path parent = std::filesystem::path(a.outputPrefix).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  const std::vector<std::string> samplers = {"independent", "stratified", "lhs", "sobol"};
  const std::vector<double> spps = {4, 16, 64, 256, 1024, 4096};
  std::fprintf(stderr, "ground truth: sobol, %d spp (independent seed)...\n", a.referenceSpp);
  const RGBImage gt = renderRGB(*scene, "sobol", a.referenceSpp, 1000, a.threads);
  const auto edges = edgeMask(gt);
  std::vector<unsigned char> smooth(edges.size());
  for (size_t i = 0; i < edges.size(); ++i) smooth[i] = !edges[i];

  std::vector<std::vector<double>> errAll(samplers.size()), errEdge(samplers.size()),
      errSmooth(samplers.size());
  std::vector<RGBImage> strip = {gt};
  for (size_t k = 0; k < samplers.size(); ++k)
    for (double spp : spps) {
      const RGBImage img = renderRGB(*scene, samplers[k], int(spp), 1, a.threads);
      errAll[k].push_back(relMSE(img, gt));
      errEdge[k].push_back(relMSE(img, gt, edges));
      errSmooth[k].push_back(relMSE(img, gt, smooth));
      if (spp == 64) strip.push_back(img);
    }
  std::printf("scene %s, %dx%d, ground truth %d spp; 64 spp = 4 x 16 light samples per pixel\n",
              a.scene.c_str(), scene->width(), scene->height(), a.referenceSpp);
  std::printf("%-12s %14s %12s %12s %12s\n", "sampler", "relMSE@64spp", "slope all", "slope edges",
              "slope smooth");
  for (size_t k = 0; k < samplers.size(); ++k)
    std::printf("%-12s %14.4g %12.3f %12.3f %12.3f\n", samplers[k].c_str(), errAll[k][2],
                logLogSlope(spps, errAll[k]), logLogSlope(spps, errEdge[k]),
                logLogSlope(spps, errSmooth[k]));
  std::printf("relMSE by spp (all pixels):\n%-12s", "spp");
  for (double s : spps) std::printf(" %10g", s);
  std::printf("\n");
  for (size_t k = 0; k < samplers.size(); ++k) {
    std::printf("%-12s", samplers[k].c_str());
    for (double e : errAll[k]) std::printf(" %10.3g", e);
    std::printf("\n");
  }
  writeStrip(strip, a.outputPrefix + "-strip.png");
  writeTextFile(a.outputPrefix + "-convergence.svg",
                logLogPlotSVG(samplers, spps, errAll, "samples per pixel", "relMSE"));
  std::printf(
      "wrote %s-strip.png (ground truth, independent, stratified, lhs, sobol at 64 spp) "
      "and %s-convergence.svg\n",
      a.outputPrefix.c_str(), a.outputPrefix.c_str());
}

}  // namespace kiln::cli
