#include "reconstruct/filters/bilateral.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <vector>

#include "reconstruct/filters/plane_ops.h"
#include "render/core/error.h"

namespace kiln {

namespace {
// One tap's rows, for the centre pixels (p) and the tapped ones (q): colour,
// albedo and normal per channel, depth; the centre's inverse colour
// variances and depth scale.
struct TapRows {
  const float *cp[3], *cq[3], *ap[3], *aq[3], *np[3], *nq[3], *iv[3], *zp, *zq, *iz;
};

// The range exponents of `cnt` pixels along a row, plus the tap's spatial
// one. `out` is restrict: without it the compiler gives up checking the
// input rows against it at run time and leaves the loop scalar.
void rangeExponents(float* __restrict out, const TapRows& t, float spatial, float invAlbedo,
                    float invNormal, int cnt) {
  for (int x = 0; x < cnt; ++x) {
    float e = spatial;
    for (int c = 0; c < 3; ++c) {
      const float d = t.cp[c][x] - t.cq[c][x], a = t.ap[c][x] - t.aq[c][x];
      e -= d * d * t.iv[c][x] + a * a * invAlbedo;
    }
    const float nd = t.np[0][x] * t.nq[0][x] + t.np[1][x] * t.nq[1][x] + t.np[2][x] * t.nq[2][x];
    const float zd = (t.zp[x] - t.zq[x]) * t.iz[x];
    out[x] = e - (1 - nd) * invNormal - 0.5f * zd * zd;
  }
}
}  // namespace

void BilateralFilter::filter(const Plane& color, const Plane& variance, Plane& out,
                             const ProgressCallback& progress) {
  const float ss = float(param("sigma_s")), sa = float(param("sigma_a")),
              sn = float(param("sigma_n")), sz = float(param("sigma_z")), k = float(param("k"));
  if (!(ss > 0 && ss <= 16) || !(sa > 0) || !(sn > 0) || !(sz > 0) || !(k > 0))
    throw Error("bilateral: sigma_s in (0, 16] and positive sigma_a, sigma_n, sigma_z, k");
  const int r = int(std::ceil(2 * ss)), w = color.width, h = color.height;
  const Plane* Np = hasInput("normal") ? &input("normal") : nullptr;
  const Plane* Zp = hasInput("depth") ? &input("depth") : nullptr;
  const Plane* Ap = hasInput("albedo") ? &input("albedo") : nullptr;
  const size_t n = size_t(w) * h;
  // Per-channel planes, so that the row loops below run over contiguous
  // floats; an absent feature becomes a constant that stops nothing.
  const std::vector<float> Z = channelOf(Zp, 0, 0.0f, n);
  const auto Nm = channelsOf(Np, {0, 0, 1}, n), A = channelsOf(Ap, {0, 0, 0}, n),
             C = channelsOf(&color, {0, 0, 0}, n);
  // The centre pixel's own variance: a noisy centre (a firefly) is averaged
  // freely, while a very noisy neighbour (a sub-pixel light) cannot spread
  // into a clean pixel.
  auto invVar = channelsOf(&variance, {0, 0, 0}, n);
  for (auto& plane : invVar)
    for (float& v : plane) v = 1 / (3 * (k * k * 2 * v + 1e-12f));
  std::vector<float> invZ(n);
  for (size_t i = 0; i < n; ++i) invZ[i] = Zp ? 1 / (sz * Z[i] + 1e-6f) : 0;
  const float invAlbedo = 1 / (2 * sa * sa), invNormal = 1 / sn;
  out = Plane(w, h, 3);
  std::atomic<int> rows{0};
  std::atomic<bool> stop{false};
  // Tap by tap along each row: the loops run branch-free over contiguous
  // pixels, which the compiler vectorises.
  tbb::parallel_for(0, h, [&](int y) {
    if (stop) return;
    std::vector<float> acc(size_t(w) * 4, 0.0f), wt(static_cast<size_t>(w));
    float* W = acc.data();
    float* S[3] = {W + w, W + 2 * w, W + 3 * w};
    const size_t row = size_t(y) * w;
    for (int dy = -r; dy <= r; ++dy) {
      const int v = y + dy;
      if (v < 0 || v >= h) continue;
      for (int dx = -r; dx <= r; ++dx) {
        const int xa = std::max(0, -dx), xb = std::min(w, w - dx);
        if (xa >= xb) continue;
        // Pixels xa..xb-1 of the row, their taps from index Qs on.
        const int cnt = xb - xa;
        const size_t P = row + size_t(xa), Qs = size_t(ptrdiff_t(v) * w + dx + xa);
        const float spatial = -float(dx * dx + dy * dy) / (2 * ss * ss);
        float* wp = wt.data() + xa;
        TapRows t{};
        for (int c = 0; c < 3; ++c) {
          t.cp[c] = C[c].data() + P, t.cq[c] = C[c].data() + Qs;
          t.ap[c] = A[c].data() + P, t.aq[c] = A[c].data() + Qs;
          t.np[c] = Nm[c].data() + P, t.nq[c] = Nm[c].data() + Qs;
          t.iv[c] = invVar[c].data() + P;
        }
        t.zp = Z.data() + P, t.zq = Z.data() + Qs, t.iz = invZ.data() + P;
        rangeExponents(wp, t, spatial, invAlbedo, invNormal, cnt);
        for (int x = 0; x < cnt; ++x) wp[x] = expNonPositive(wp[x]);
        float* ws = W + xa;
        for (int x = 0; x < cnt; ++x) ws[x] += wp[x];
        for (int c = 0; c < 3; ++c) {
          const float* cq = C[c].data() + Qs;
          float* sc = S[c] + xa;
          for (int x = 0; x < cnt; ++x) sc[x] += wp[x] * cq[x];
        }
      }
    }
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = S[c][x] / W[x];
    const int done = ++rows;
    if (progress && done % 16 == 0 && !progress(double(done) / h)) stop = true;
  });
}

}  // namespace kiln
