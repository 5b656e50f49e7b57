#include "filter_bilateral.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>

#include "error.h"

namespace kiln {

void BilateralFilter::filter(const Plane& color, const Plane& variance, Plane& out,
                             const ProgressCallback& progress) {
  const float ss = float(param("sigma_s")), sa = float(param("sigma_a")),
              sn = float(param("sigma_n")), sz = float(param("sigma_z")), k = float(param("k"));
  if (!(ss > 0 && ss <= 16) || !(sa > 0) || !(sn > 0) || !(sz > 0) || !(k > 0))
    throw Error("bilateral: sigma_s in (0, 16] and positive sigma_a, sigma_n, sigma_z, k");
  const int r = int(std::ceil(2 * ss)), w = color.width, h = color.height;
  const Plane* N = hasInput("normal") ? &input("normal") : nullptr;
  const Plane* Z = hasInput("depth") ? &input("depth") : nullptr;
  const Plane* Al = hasInput("albedo") ? &input("albedo") : nullptr;
  out = Plane(w, h, 3);
  std::atomic<int> rows{0};
  std::atomic<bool> stop{false};
  tbb::parallel_for(0, h, [&](int y) {
    if (stop) return;
    for (int x = 0; x < w; ++x) {
      double sum[3] = {0, 0, 0}, ws = 0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= w || v >= h) continue;
          float e = -(dx * dx + dy * dy) / (2 * ss * ss);
          float dc = 0;
          for (int c = 0; c < 3; ++c) {
            const float d = color.at(x, y, c) - color.at(u, v, c);
            // The centre pixel's own variance: a noisy centre (a firefly) is
            // averaged freely, while a very noisy neighbour (a sub-pixel light)
            // cannot spread into a clean pixel.
            dc += d * d / (k * k * 2 * variance.at(x, y, c) + 1e-12f);
          }
          e -= dc / 3;
          if (Al)
            for (int c = 0; c < 3; ++c) {
              const float d = Al->at(x, y, c) - Al->at(u, v, c);
              e -= d * d / (2 * sa * sa);
            }
          if (N) {
            const float dn = N->at(x, y, 0) * N->at(u, v, 0) + N->at(x, y, 1) * N->at(u, v, 1) +
                             N->at(x, y, 2) * N->at(u, v, 2);
            e -= (1 - dn) / sn;
          }
          if (Z) {
            const float zp = Z->at(x, y, 0), d = (zp - Z->at(u, v, 0)) / (sz * zp + 1e-6f);
            e -= 0.5f * d * d;
          }
          const float wt = std::exp(e);
          ws += wt;
          for (int c = 0; c < 3; ++c) sum[c] += wt * color.at(u, v, c);
        }
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = float(sum[c] / ws);
    }
    const int done = ++rows;
    if (progress && done % 16 == 0 && !progress(double(done) / h)) stop = true;
  });
}

}  // namespace kiln
