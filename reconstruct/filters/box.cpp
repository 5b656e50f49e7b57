#include "reconstruct/filters/box.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "render/core/error.h"

namespace kiln {

void BoxFilter::filter(const Plane& color, const Plane&, Plane& out, const ProgressCallback&) {
  out = color;
}

void GaussianFilter::filter(const Plane& color, const Plane& variance, Plane& out,
                            const ProgressCallback&) {
  const double sigma = param("sigma");
  if (!(sigma > 0) || sigma > 64) throw Error("gaussian: sigma must lie in (0, 64]");
  const int r = int(std::ceil(3 * sigma));
  std::vector<float> k(size_t(2 * r + 1));
  for (int i = -r; i <= r; ++i) k[size_t(i + r)] = float(std::exp(-0.5 * i * i / (sigma * sigma)));
  const int w = color.width, h = color.height;
  Plane tmp(w, h, 3);
  // Separable passes with renormalised weights at the borders.
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      double s[3] = {0, 0, 0}, ws = 0;
      for (int i = -r; i <= r; ++i) {
        const int u = x + i;
        if (u < 0 || u >= w) continue;
        ws += k[size_t(i + r)];
        for (int c = 0; c < 3; ++c) s[c] += k[size_t(i + r)] * color.at(u, y, c);
      }
      for (int c = 0; c < 3; ++c) tmp.at(x, y, c) = float(s[c] / ws);
    }
  });
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      double s[3] = {0, 0, 0}, ws = 0;
      for (int i = -r; i <= r; ++i) {
        const int v = y + i;
        if (v < 0 || v >= h) continue;
        ws += k[size_t(i + r)];
        for (int c = 0; c < 3; ++c) s[c] += k[size_t(i + r)] * tmp.at(x, v, c);
      }
      for (int c = 0; c < 3; ++c) {
        const double blur = s[c] / ws, in = color.at(x, y, c), d = blur - in;
        const double v = variance.at(x, y, c);
        const double gain = v + d * d > 0 ? v / (v + d * d) : 0;
        out.at(x, y, c) = float(in + gain * d);
      }
    }
  });
}

}  // namespace kiln
