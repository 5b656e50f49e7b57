#include "reconstruct/metrics/regions.h"

#include <algorithm>
#include <cmath>

#include "render/core/error.h"

namespace kiln {

namespace {

double lum(const RGBImage& img, int x, int y) {
  return 0.2126 * img.at(x, y, 0) + 0.7152 * img.at(x, y, 1) + 0.0722 * img.at(x, y, 2);
}

std::vector<unsigned char> dilate(const std::vector<unsigned char>& m, int w, int h) {
  std::vector<unsigned char> out(m.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!m[size_t(y) * w + x]) continue;
      for (int j = std::max(0, y - 1); j <= std::min(h - 1, y + 1); ++j)
        for (int i = std::max(0, x - 1); i <= std::min(w - 1, x + 1); ++i)
          out[size_t(j) * w + i] = 1;
    }
  return out;
}

std::vector<unsigned char> both(const std::vector<unsigned char>& a,
                                const std::vector<unsigned char>& b) {
  if (b.empty()) return a;
  std::vector<unsigned char> out(a.size());
  for (size_t i = 0; i < a.size(); ++i) out[i] = a[i] && b[i];
  return out;
}

}  // namespace

RegionMasks regionMasks(const RGBImage& ref, double brightQuantile) {
  const int w = ref.width, h = ref.height;
  const size_t n = size_t(w) * h;
  std::vector<double> L(n);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) L[size_t(y) * w + x] = lum(ref, x, y);
  std::vector<double> sorted = L;
  const size_t q = std::min(n - 1, size_t(std::floor(brightQuantile * double(n))));
  std::nth_element(sorted.begin(), sorted.begin() + long(q), sorted.end());
  const double threshold = std::max(sorted[q], 0.0);
  RegionMasks m;
  m.bright.assign(n, 0);
  for (size_t i = 0; i < n; ++i) m.bright[i] = L[i] > threshold;
  m.bright = dilate(m.bright, w, h);
  m.edges.assign(n, 0);
  m.rest.assign(n, 0);
  auto logLum = [&](int x, int y) { return std::log(L[size_t(y) * w + x] + 1e-3); };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (m.bright[i]) continue;
      double contrast = 0;
      if (x > 0) contrast = std::max(contrast, std::abs(logLum(x, y) - logLum(x - 1, y)));
      if (x + 1 < w) contrast = std::max(contrast, std::abs(logLum(x, y) - logLum(x + 1, y)));
      if (y > 0) contrast = std::max(contrast, std::abs(logLum(x, y) - logLum(x, y - 1)));
      if (y + 1 < h) contrast = std::max(contrast, std::abs(logLum(x, y) - logLum(x, y + 1)));
      (contrast > std::log(2.0) ? m.edges : m.rest)[i] = 1;
    }
  return m;
}

double keptEnergy(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask) {
  double ex = 0, er = 0;
  for (int j = 0; j < ref.height; ++j)
    for (int i = 0; i < ref.width; ++i) {
      if (!mask.empty() && !mask[size_t(j) * ref.width + i]) continue;
      const double v = lum(x, i, j);
      ex += std::isfinite(v) ? v : 0.0;
      er += lum(ref, i, j);
    }
  return er > 0 ? ex / er : 1.0;
}

std::vector<std::string> regionMetricNames() {
  return {"bright-relmse", "bright-energy", "edge-relmse", "rest-relmse"};
}

bool isRegionMetric(const std::string& name) {
  const auto names = regionMetricNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

double regionMetric(const std::string& name, const RGBImage& x, const RGBImage& ref,
                    const std::vector<unsigned char>& mask) {
  const RegionMasks m = regionMasks(ref);
  if (name == "bright-relmse") return relMSE(x, ref, both(m.bright, mask));
  if (name == "bright-energy") return keptEnergy(x, ref, both(m.bright, mask));
  if (name == "edge-relmse") return relMSE(x, ref, both(m.edges, mask));
  if (name == "rest-relmse") return relMSE(x, ref, both(m.rest, mask));
  throw Error("unknown region metric \"" + name + "\"");
}

}  // namespace kiln
