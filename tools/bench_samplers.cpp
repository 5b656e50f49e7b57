// `kiln bench samplers`: the lecture's sampling-pattern study. Direct light on
// a soft shadow, each pattern at 4..4096 spp against a ground truth; prints
// relMSE at 64 spp and the log-log convergence slopes, writes the image strip
// (PNG) and the convergence plot (SVG).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "bench.h"
#include "error.h"
#include "image_io.h"
#include "metrics.h"
#include "renderer.h"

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

void writePlot(const std::vector<std::string>& names, const std::vector<double>& spps,
               const std::vector<std::vector<double>>& err, const std::string& path) {
  const double W = 640, H = 420, L = 70, R = 150, T = 20, B = 50;
  double lo = 1e300, hi = 0;
  for (auto& e : err)
    for (double v : e) lo = std::min(lo, v), hi = std::max(hi, v);
  const double ly0 = std::floor(std::log10(lo)), ly1 = std::ceil(std::log10(hi));
  const double lx0 = std::log10(spps.front()), lx1 = std::log10(spps.back());
  auto X = [&](double s) { return L + (std::log10(s) - lx0) / (lx1 - lx0) * (W - L - R); };
  auto Y = [&](double v) { return T + (ly1 - std::log10(v)) / (ly1 - ly0) * (H - T - B); };
  const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
       "fill=\"white\"/>\n";
  for (double e = ly0; e <= ly1; ++e)
    s << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << Y(std::pow(10, e)) << "\" y2=\""
      << Y(std::pow(10, e)) << "\" stroke=\"#ddd\"/><text x=\"" << L - 6 << "\" y=\""
      << Y(std::pow(10, e)) + 4 << "\" text-anchor=\"end\">1e" << int(e) << "</text>\n";
  for (double sp : spps)
    s << "<line x1=\"" << X(sp) << "\" x2=\"" << X(sp) << "\" y1=\"" << T << "\" y2=\"" << H - B
      << "\" stroke=\"#eee\"/><text x=\"" << X(sp) << "\" y=\"" << H - B + 16
      << "\" text-anchor=\"middle\">" << sp << "</text>\n";
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 12
    << "\" text-anchor=\"middle\">samples per pixel</text>\n<text x=\"16\" y=\"" << (T + H - B) / 2
    << "\" transform=\"rotate(-90 16 " << (T + H - B) / 2
    << ")\" text-anchor=\"middle\">relMSE</text>\n";
  for (size_t k = 0; k < names.size(); ++k) {
    s << "<polyline fill=\"none\" stroke-width=\"2\" stroke=\"" << colors[k % 5] << "\" points=\"";
    for (size_t i = 0; i < spps.size(); ++i) s << X(spps[i]) << "," << Y(err[k][i]) << " ";
    s << "\"/>\n<text x=\"" << W - R + 10 << "\" y=\"" << T + 20 + 18 * double(k) << "\" fill=\""
      << colors[k % 5] << "\">" << names[k] << "</text>\n";
  }
  s << "</svg>\n";
  writeTextFile(path, s.str());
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
  writePlot(samplers, spps, errAll, a.outputPrefix + "-convergence.svg");
  std::printf(
      "wrote %s-strip.png (ground truth, independent, stratified, lhs, sobol at 64 spp) "
      "and %s-convergence.svg\n",
      a.outputPrefix.c_str(), a.outputPrefix.c_str());
}

}  // namespace kiln::cli
