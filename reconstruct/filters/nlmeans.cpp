#include "reconstruct/filters/nlmeans.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "reconstruct/filters/plane_ops.h"
#include "render/core/error.h"

namespace kiln {

namespace {
// One row's box sums of the small radius F, each from its 2F + 1 taps added
// in double: no chain runs from pixel to pixel, so the interior's loop is
// vectorised. (Not bitwise the running sums below, which add each step's
// difference of two taps rounded to float.)
template <int F>
void rowBoxSums(const float* __restrict row, float* __restrict o, int w) {
  const int x0 = std::min(F, w), x1 = std::max(x0, w - F);
  for (int x = x0; x < x1; ++x) {
    double s = 0;
    for (int j = -F; j <= F; ++j) s += double(row[x + j]);
    o[x] = float(s);
  }
  // The ends, where the taps are clamped to the row.
  for (int x = 0; x < w; x = x + 1 == x0 ? x1 : x + 1) {
    double s = 0;
    for (int j = -F; j <= F; ++j) s += double(row[std::clamp(x + j, 0, w - 1)]);
    o[x] = float(s);
  }
}

// In-place separable box sum of radius f over a single-channel image.
void boxSum(std::vector<float>& img, std::vector<float>& tmp, int w, int h, int f) {
  // Along the rows: the patches' radii 1 to 3 tap by tap; a larger radius
  // as running sums, kRows rows side by side: each row's running sum is one
  // chain of dependent additions, and several chains interleaved keep the
  // adder busy (the same sums, in the same order, as row by row).
  constexpr int kRows = 8;
  if (f >= 1 && f <= 3)
    tbb::parallel_for(0, h, [&](int y) {
      const float* row = &img[size_t(y) * w];
      float* o = &tmp[size_t(y) * w];
      if (f == 1) rowBoxSums<1>(row, o, w);
      if (f == 2) rowBoxSums<2>(row, o, w);
      if (f == 3) rowBoxSums<3>(row, o, w);
    });
  else
    tbb::parallel_for(0, (h + kRows - 1) / kRows, [&](int blk) {
      const int y0 = blk * kRows, n = std::min(kRows, h - y0);
      const float* row[kRows];
      float* o[kRows];
      double s[kRows] = {};
      for (int i = 0; i < kRows; ++i) {
        row[i] = &img[size_t(y0 + std::min(i, n - 1)) * w];
        o[i] = &tmp[size_t(y0 + std::min(i, n - 1)) * w];
      }
      for (int x = -f; x <= f; ++x)
        for (int i = 0; i < kRows; ++i) s[i] += row[i][std::clamp(x, 0, w - 1)];
      for (int x = 0; x < w; ++x) {
        const int add = std::clamp(x + f + 1, 0, w - 1), sub = std::clamp(x - f, 0, w - 1);
        for (int i = 0; i < kRows; ++i) {
          o[i][x] = float(s[i]);
          s[i] += row[i][add] - row[i][sub];
        }
      }
    });
  // Down the columns, a block of them at a time so that every step reads
  // whole rows (the same sums, in the same order, as column by column).
  constexpr int kBlock = 64;
  tbb::parallel_for(0, (w + kBlock - 1) / kBlock, [&](int blk) {
    const int x0 = blk * kBlock, n = std::min(kBlock, w - x0);
    double s[kBlock] = {};
    for (int y = -f; y <= f; ++y) {
      const float* row = &tmp[size_t(std::clamp(y, 0, h - 1)) * w + x0];
      for (int i = 0; i < n; ++i) s[i] += row[i];
    }
    for (int y = 0; y < h; ++y) {
      float* o = &img[size_t(y) * w + x0];
      for (int i = 0; i < n; ++i) o[i] = float(s[i]);
      const float* add = &tmp[size_t(std::clamp(y + f + 1, 0, h - 1)) * w + x0];
      const float* sub = &tmp[size_t(std::clamp(y - f, 0, h - 1)) * w + x0];
      for (int i = 0; i < n; ++i) s[i] += add[i] - sub[i];
    }
  });
}
}  // namespace

namespace {
// One row's per-pixel distance terms for pixels whose partner lies in the
// same row segment: `n` pixels of C channels, the partners at gq/vq. The
// pointers are __restrict so that GCC vectorises the loop.
template <int C, bool Geometric>
void distanceTerms(const float* __restrict gp, const float* __restrict gq,
                   const float* __restrict vp, const float* __restrict vq, int n, float k2,
                   float alpha, float norm, float* __restrict d) {
  for (int x = 0; x < n; ++x) {
    float s = 0;
    for (int c = 0; c < C; ++c) {
      const float a = vp[x * C + c], b = vq[x * C + c];
      const float diff = gp[x * C + c] - gq[x * C + c];
      if constexpr (Geometric)
        s += (diff * diff - alpha * (a + std::min(a, b))) / (1e-10f + k2 * 2 * std::sqrt(a * b));
      else
        s += (diff * diff - alpha * (a + std::min(a, b))) / (1e-10f + k2 * (a + b));
    }
    d[x] = s * norm;
  }
}

template <int C, bool Geometric>
void rowDistances(const Plane& guide, const Plane& var, int y, int dx, int dy, float k2,
                  float alpha, float norm, float* d) {
  const int w = guide.width, h = guide.height;
  const int qy = std::clamp(y + dy, 0, h - 1);
  const float* g = &guide.data[size_t(y) * w * C];
  const float* gq = &guide.data[size_t(qy) * w * C];
  const float* v = &var.data[size_t(y) * w * C];
  const float* vq = &var.data[size_t(qy) * w * C];
  // Pixels whose partner x + dx is inside the row, then those clamped to
  // its ends, one at a time.
  const int x0 = std::clamp(-dx, 0, w), x1 = std::clamp(w - dx, x0, w);
  distanceTerms<C, Geometric>(g + x0 * C, gq + (x0 + dx) * C, v + x0 * C, vq + (x0 + dx) * C,
                              x1 - x0, k2, alpha, norm, d + x0);
  for (int x = 0; x < w; ++x) {
    if (x == x0) x = x1;
    if (x >= w) break;
    const int qx = std::clamp(x + dx, 0, w - 1);
    distanceTerms<C, Geometric>(g + x * C, gq + qx * C, v + x * C, vq + qx * C, 1, k2, alpha, norm,
                                d + x);
  }
}
}  // namespace

void patchDistances(const Plane& guide, const Plane& var, int dx, int dy, int f, float k,
                    float alpha, std::vector<float>& d, std::vector<float>& tmp, bool geometric) {
  const int w = guide.width, h = guide.height, C = guide.channels;
  if (C != 1 && C != 3) throw Error("nlmeans: guides have 1 or 3 channels");
  const float norm = 1.0f / (float(C) * float((2 * f + 1) * (2 * f + 1)));
  tbb::parallel_for(0, h, [&](int y) {
    float* row = &d[size_t(y) * w];
    if (C == 3 && geometric)
      rowDistances<3, true>(guide, var, y, dx, dy, k * k, alpha, norm, row);
    else if (C == 3)
      rowDistances<3, false>(guide, var, y, dx, dy, k * k, alpha, norm, row);
    else if (geometric)
      rowDistances<1, true>(guide, var, y, dx, dy, k * k, alpha, norm, row);
    else
      rowDistances<1, false>(guide, var, y, dx, dy, k * k, alpha, norm, row);
  });
  boxSum(d, tmp, w, h, f);
}

namespace {
// One row segment's weights from its patch distances `d`, accumulated with
// the partners' values `vq` (n pixels of C channels); __restrict so that GCC
// vectorises it.
template <int C>
void accumulateWeighted(const float* __restrict d, const float* __restrict vq, int n,
                        double* __restrict wsum, double* __restrict acc) {
  for (int x = 0; x < n; ++x) {
    const float wt = nlmeansWeight(d[x]);
    wsum[x] += wt;
    for (int c = 0; c < C; ++c) acc[x * C + c] += wt * vq[x * C + c];
  }
}
}  // namespace

void nlmeansApply(const Plane& guide, const Plane& var, const Plane& values, Plane& out, int r,
                  int f, float k, float alpha, const ProgressCallback& progress) {
  const int w = guide.width, h = guide.height, C = values.channels;
  if (C != 1 && C != 3) throw Error("nlmeans: filtered planes have 1 or 3 channels");
  const size_t n = size_t(w) * h;
  std::vector<double> acc(n * size_t(C), 0), wsum(n, 0);
  std::vector<float> d(n), tmp(n);
  int done = 0;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      patchDistances(guide, var, dx, dy, f, k, alpha, d, tmp);
      tbb::parallel_for(0, h, [&](int y) {
        const int qy = std::clamp(y + dy, 0, h - 1);
        const size_t row = size_t(y) * w;
        const float* vq = &values.data[size_t(qy) * w * C];
        // Pixels whose partner x + dx is inside the row, then the clamped ends.
        const int x0 = std::clamp(-dx, 0, w), x1 = std::clamp(w - dx, x0, w);
        auto run = [&](int from, int n, int qx) {
          if (C == 3)
            accumulateWeighted<3>(&d[row + from], vq + size_t(qx) * 3, n, &wsum[row + from],
                                  &acc[(row + from) * 3]);
          else
            accumulateWeighted<1>(&d[row + from], vq + qx, n, &wsum[row + from], &acc[row + from]);
        };
        run(x0, x1 - x0, x0 + dx);
        for (int x = 0; x < w; ++x) {
          if (x == x0) x = x1;
          if (x >= w) break;
          run(x, 1, std::clamp(x + dx, 0, w - 1));
        }
      });
      ++done;
    }
    if (progress && !progress(double(done) / ((2 * r + 1) * (2 * r + 1)))) return;
  }
  out = Plane(w, h, C);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < C; ++c) out.data[i * C + c] = float(acc[i * C + c] / wsum[i]);
}

void NLMeansFilter::filter(const Plane& color, const Plane& varianceIn, Plane& out,
                           const ProgressCallback& progress) {
  // A 16-spp sample variance is itself very noisy and, for the heavy-tailed
  // samples of a path tracer, usually too small; Rousselle et al. (sec. 4.2)
  // smooth it before use: a 7x7 box.
  const Plane variance = boxBlur(varianceIn, 3);
  const int r = int(param("radius")), f = int(param("patch"));
  const float k = float(param("k")), alpha = float(param("alpha"));
  if (r < 1 || r > 32 || f < 0 || f > 10)
    throw Error("nlmeans: need 1 <= radius <= 32, 0 <= patch <= 10");
  if (!(k > 0)) throw Error("nlmeans: k must be positive");
  const bool full = &color == &input("color") && hasInput("halfA") && hasInput("halfB");
  if (!full) {
    nlmeansApply(color, variance, color, out, r, f, k, alpha, progress);
    return;
  }
  // Dual buffer: weights from one half, values from the other, then averaged.
  const Plane &A = input("halfA"), &B = input("halfB");
  const Plane halfVar = halfVariance(variance);
  Plane outA, outB;
  nlmeansApply(B, halfVar, A, outA, r, f, k, alpha,
               [&](double p) { return !progress || progress(0.5 * p); });
  nlmeansApply(A, halfVar, B, outB, r, f, k, alpha,
               [&](double p) { return !progress || progress(0.5 + 0.5 * p); });
  out = Plane(color.width, color.height, 3);
  for (size_t i = 0; i < out.data.size(); ++i) out.data[i] = 0.5f * (outA.data[i] + outB.data[i]);
}

}  // namespace kiln
