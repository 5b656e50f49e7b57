#include "reconstruct/filters/atrous.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstddef>
#include <vector>

#include "reconstruct/filters/plane_ops.h"
#include "render/core/error.h"

namespace kiln {

namespace {
// One tap's rows: the centre pixels' luminance, inverse luminance scale,
// depth and depth scale, and the tapped pixels' luminance and depth; albedo
// for both.
struct TapRows {
  const float *Lp, *Lq, *il, *zp, *zq, *iz, *ap[3], *aq[3];
};

// The edge-stopping exponents of `cnt` pixels along a row. `out` is
// restrict: without it the compiler gives up checking the twelve input rows
// against it at run time and leaves the loop scalar.
void edgeExponents(float* __restrict out, const TapRows& t, float invAlbedo, int cnt) {
  for (int x = 0; x < cnt; ++x) {
    const float d0 = t.ap[0][x] - t.aq[0][x], d1 = t.ap[1][x] - t.aq[1][x],
                d2 = t.ap[2][x] - t.aq[2][x];
    out[x] = -std::abs(t.Lp[x] - t.Lq[x]) * t.il[x] - std::abs(t.zp[x] - t.zq[x]) * t.iz[x] -
             (d0 * d0 + d1 * d1 + d2 * d2) * invAlbedo;
  }
}
}  // namespace

void AtrousFilter::filter(const Plane& color, const Plane& variance, Plane& out,
                          const ProgressCallback& progress) {
  const int levels = int(param("levels"));
  if (levels < 1 || levels > 10) throw Error("atrous: levels must lie in 1..10");
  const float sl = float(param("sigma_l")), sn = float(param("sigma_n")),
              sz = float(param("sigma_z")), sa = float(param("sigma_a"));
  const int w = color.width, h = color.height;
  const size_t n = size_t(w) * h;
  // Everything per channel in its own plane, so that the row loops below
  // run over contiguous floats; absent features become constants that stop
  // nothing (one normal, zero depth and albedo).
  const Plane* Np = hasInput("normal") ? &input("normal") : nullptr;
  const Plane* Ap = hasInput("albedo") ? &input("albedo") : nullptr;
  const Plane* Zp = hasInput("depth") ? &input("depth") : nullptr;
  const std::vector<float> Z = channelOf(Zp, 0, 0.0f, n);
  const auto N = channelsOf(Np, {0, 0, 1}, n), A = channelsOf(Ap, {0, 0, 0}, n);
  auto C = channelsOf(&color, {0, 0, 0}, n), V = channelsOf(&variance, {0, 0, 0}, n);
  auto C2 = C, V2 = V;
  // Depth gradient magnitude per pixel (central differences).
  std::vector<float> grad(n, 0.0f);
  if (Zp)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t r = size_t(y) * w;
        const float gx = Z[r + size_t(std::min(x + 1, w - 1))] - Z[r + size_t(std::max(x - 1, 0))];
        const float gy = Z[size_t(std::min(y + 1, h - 1)) * w + size_t(x)] -
                         Z[size_t(std::max(y - 1, 0)) * w + size_t(x)];
        grad[r + size_t(x)] = 0.5f * (std::abs(gx) + std::abs(gy));
      }
  // Per level, each pixel's luminance, the inverse of its luminance scale
  // (from the 3x3-blurred variance, SVGF) and its depth scales for the two
  // rings of taps are computed once, not per tap.
  std::vector<float> L(n), VL(n), invLum(n), invZ1(n), invZ2(n);
  const float b3[5] = {1 / 16.0f, 1 / 4.0f, 3 / 8.0f, 1 / 4.0f, 1 / 16.0f};
  const float invAlbedo = 1 / (sa * sa);
  for (int level = 0; level < levels; ++level) {
    const int step = 1 << level;
    tbb::parallel_for(0, h, [&](int y) {
      for (size_t p = size_t(y) * w; p < size_t(y + 1) * w; ++p) {
        L[p] = 0.2126f * C[0][p] + 0.7152f * C[1][p] + 0.0722f * C[2][p];
        VL[p] = 0.2126f * V[0][p] + 0.7152f * V[1][p] + 0.0722f * V[2][p];
        // The depth scale grows with the tap's distance (SVGF's gradient term).
        const float zBase = sz * grad[p] * float(step), zFloor = sz * 1e-3f * Z[p] + 1e-6f;
        invZ1[p] = Zp ? 1 / (zBase + zFloor) : 0;
        invZ2[p] = Zp ? 1 / (2 * zBase + zFloor) : 0;
      }
    });
    tbb::parallel_for(0, h, [&](int y) {
      for (int x = 0; x < w; ++x) {
        float vl = 0, vw = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = std::clamp(x + dx, 0, w - 1), q = std::clamp(y + dy, 0, h - 1);
            const float k = (dx ? 0.5f : 1.0f) * (dy ? 0.5f : 1.0f);
            vl += k * VL[size_t(q) * w + size_t(u)];
            vw += k;
          }
        invLum[size_t(y) * w + size_t(x)] = 1 / (sl * std::sqrt(std::max(0.0f, vl / vw)) + 1e-6f);
      }
    });
    // Tap by tap along each row: every loop below runs branch-free over
    // contiguous pixels, which the compiler vectorises.
    tbb::parallel_for(0, h, [&](int y) {
      std::vector<float> acc(size_t(w) * 7, 0.0f), wt(static_cast<size_t>(w));
      float* W = acc.data();
      float* S[3] = {W + w, W + 2 * w, W + 3 * w};
      float* Q[3] = {W + 4 * w, W + 5 * w, W + 6 * w};
      const size_t row = size_t(y) * w;
      for (int j = -2; j <= 2; ++j) {
        const int q = y + j * step;
        if (q < 0 || q >= h) continue;
        for (int i = -2; i <= 2; ++i) {
          const int off = i * step;
          const int xa = std::max(0, -off), xb = std::min(w, w - off);
          if (xa >= xb) continue;
          // Pixels xa..xb-1 of the row, their taps from index Qs on.
          const int cnt = xb - xa;
          const size_t P = row + size_t(xa), Qs = size_t(ptrdiff_t(q) * w + off + xa);
          const float k = b3[i + 2] * b3[j + 2];
          float* wp = wt.data() + xa;
          if (i == 0 && j == 0) {
            for (int x = 0; x < cnt; ++x) wp[x] = k;
          } else {
            // The edge-stopping terms multiply, so their exponents add up
            // and one exp serves them all.
            const float* iz = std::max(std::abs(i), std::abs(j)) == 1 ? invZ1.data() : invZ2.data();
            const TapRows t{L.data() + P,
                            L.data() + Qs,
                            invLum.data() + P,
                            Z.data() + P,
                            Z.data() + Qs,
                            iz + P,
                            {A[0].data() + P, A[1].data() + P, A[2].data() + P},
                            {A[0].data() + Qs, A[1].data() + Qs, A[2].data() + Qs}};
            edgeExponents(wp, t, invAlbedo, cnt);
            for (int x = 0; x < cnt; ++x) wp[x] = k * expNonPositive(wp[x]);
            const float *n0 = N[0].data() + P, *n1 = N[1].data() + P, *n2 = N[2].data() + P;
            const float *m0 = N[0].data() + Qs, *m1 = N[1].data() + Qs, *m2 = N[2].data() + Qs;
            if (sn == 128) {
              for (int x = 0; x < cnt; ++x) {
                // max(0, n.n')^128, SVGF's usual exponent.
                float d = std::max(0.0f, n0[x] * m0[x] + n1[x] * m1[x] + n2[x] * m2[x]);
                d *= d, d *= d, d *= d, d *= d, d *= d, d *= d, d *= d;
                wp[x] *= d;
              }
            } else {
              for (int x = 0; x < cnt; ++x)
                wp[x] *=
                    std::pow(std::max(0.0f, n0[x] * m0[x] + n1[x] * m1[x] + n2[x] * m2[x]), sn);
            }
          }
          float* ws = W + xa;
          for (int x = 0; x < cnt; ++x) ws[x] += wp[x];
          for (int ch = 0; ch < 3; ++ch) {
            const float *cq = C[ch].data() + Qs, *vq = V[ch].data() + Qs;
            float *s = S[ch] + xa, *qv = Q[ch] + xa;
            for (int x = 0; x < cnt; ++x) {
              s[x] += wp[x] * cq[x];
              qv[x] += wp[x] * wp[x] * vq[x];
            }
          }
        }
      }
      for (int ch = 0; ch < 3; ++ch)
        for (int x = 0; x < w; ++x) {
          C2[ch][row + size_t(x)] = S[ch][x] / W[x];
          V2[ch][row + size_t(x)] = Q[ch][x] / (W[x] * W[x]);
        }
    });
    std::swap(C, C2);
    std::swap(V, V2);
    if (progress && !progress(double(level + 1) / levels)) break;
  }
  out = Plane(w, h, 3);
  for (size_t i = 0; i < n; ++i)
    for (int ch = 0; ch < 3; ++ch) out.data[i * 3 + size_t(ch)] = C[ch][i];
}

}  // namespace kiln
