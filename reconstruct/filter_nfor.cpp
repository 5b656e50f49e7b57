#include "filter_nfor.h"

#include <tbb/parallel_for.h>

#include <array>
#include <cmath>

#include "error.h"
#include "filter_nlmeans.h"
#include "plane_ops.h"

namespace kiln {

namespace {

// A 1-channel plane as 3 identical channels, so NL-means can filter it.
Plane widen(const Plane& p) {
  if (p.channels == 3) return p;
  Plane o(p.width, p.height, 3);
  for (size_t i = 0; i < p.data.size(); ++i)
    o.data[i * 3] = o.data[i * 3 + 1] = o.data[i * 3 + 2] = p.data[i];
  return o;
}

// Sec. 4.1: cross-filter a feature's halves and average them.
Plane prefilterFeature(const Plane& a, const Plane& b, const Plane* variance) {
  const Plane wa = widen(a), wb = widen(b);
  Plane var(wa.width, wa.height, 3, 1e-4f);
  if (variance) {
    const Plane wv = widen(*variance);
    for (size_t i = 0; i < var.data.size(); ++i) var.data[i] = std::max(2 * wv.data[i], 1e-6f);
  }
  Plane fa, fb;
  nlmeansApply(wb, var, wa, fa, 5, 3, 1.0f, 1.0f, {});
  nlmeansApply(wa, var, wb, fb, 5, 3, 1.0f, 1.0f, {});
  Plane out(a.width, a.height, a.channels);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < a.channels; ++c)
        out.at(x, y, c) = 0.5f * (fa.at(x, y, c) + fb.at(x, y, c));
  return out;
}

constexpr int kMaxFeatures = 7;  // albedo 3, normal 3, depth 1

// NL-means weights of every window offset, from `guide`: weights[p * n + o],
// zero where p + o falls outside the image.
std::vector<float> windowWeights(const Plane& guide, const Plane& var, int r, int f, float k) {
  const int w = guide.width, h = guide.height, side = 2 * r + 1;
  std::vector<float> weights(size_t(w) * h * side * side);
  std::vector<float> d(size_t(w) * h), t(size_t(w) * h);
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const int o = (dy + r) * side + (dx + r);
      patchDistances(guide, var, dx, dy, f, k, 1.0f, d, t);
      tbb::parallel_for(0, h, [&](int y) {
        for (int x = 0; x < w; ++x) {
          const bool inside = x + dx >= 0 && x + dx < w && y + dy >= 0 && y + dy < h;
          weights[(size_t(y) * w + x) * side * side + o] =
              inside ? std::exp(-std::max(0.0f, d[size_t(y) * w + x])) : 0.0f;
        }
      });
    }
  return weights;
}

// Sec. 4.2: collaborative first-order regression of `y` on the features
// (packed, scaled: nf values per pixel), weights from `weights` (radius r).
Plane regress(const Plane& y, const std::vector<float>& feat, int nf,
              const std::vector<float>& weights, int r, float ridge) {
  const int w = y.width, h = y.height, side = 2 * r + 1, m = nf + 1;
  std::vector<double> acc(size_t(w) * h * 3, 0), wacc(size_t(w) * h, 0);
  // Windows overlap, so rows are processed in bands taller than a window, in
  // two colours: no two bands in flight accumulate into the same pixels.
  const int band = 2 * r + 1;
  for (int parity = 0; parity < 2; ++parity) {
    tbb::parallel_for(0, (h + band - 1) / band, [&](int b) {
      if (b % 2 != parity) return;
      std::array<double, (kMaxFeatures + 1) * (kMaxFeatures + 1)> A;
      std::array<double, (kMaxFeatures + 1) * 3> B;
      std::vector<float> X(size_t(side * side * m));  // the window's design rows
      std::vector<int> Q(size_t(side * side));
      std::vector<float> W(size_t(side * side));
      for (int py = b * band; py < std::min(h, (b + 1) * band); ++py)
        for (int px = 0; px < w; ++px) {
          A.fill(0);
          B.fill(0);
          const float* wrow = &weights[(size_t(py) * w + px) * side * side];
          const float* fp = &feat[(size_t(py) * w + px) * nf];
          int rows = 0;
          double wsum = 0;
          for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
              const float wt = wrow[(dy + r) * side + (dx + r)];
              if (wt < 1e-6f) continue;
              const int q = (py + dy) * w + (px + dx);
              float* xq = &X[size_t(rows * m)];
              const float* fq = &feat[size_t(q) * nf];
              xq[0] = 1;
              for (int j = 0; j < nf; ++j) xq[j + 1] = fq[j] - fp[j];
              const float* yq = &y.data[size_t(q) * 3];
              for (int a = 0; a < m; ++a) {
                const double wa = wt * xq[a];
                for (int bb = a; bb < m; ++bb) A[size_t(a * m + bb)] += wa * xq[bb];
                B[size_t(a * 3)] += wa * yq[0];
                B[size_t(a * 3 + 1)] += wa * yq[1];
                B[size_t(a * 3 + 2)] += wa * yq[2];
              }
              Q[size_t(rows)] = q;
              W[size_t(rows)] = wt;
              ++rows;
              wsum += wt;
            }
          for (int a = 1; a < m; ++a) A[size_t(a * m + a)] += ridge * wsum;
          // Cholesky solve of A beta = B (upper triangle of A holds the data).
          std::array<double, (kMaxFeatures + 1) * (kMaxFeatures + 1)> L{};
          bool ok = true;
          for (int a = 0; a < m && ok; ++a)
            for (int bb = 0; bb <= a; ++bb) {
              double s = A[size_t(bb * m + a)];
              for (int k = 0; k < bb; ++k) s -= L[size_t(a * m + k)] * L[size_t(bb * m + k)];
              if (a == bb) {
                if (!(s > 1e-12))
                  ok = false;
                else
                  L[size_t(a * m + a)] = std::sqrt(s);
              } else {
                L[size_t(a * m + bb)] = s / L[size_t(bb * m + bb)];
              }
            }
          std::array<double, (kMaxFeatures + 1) * 3> beta{};
          if (ok) {
            for (int c = 0; c < 3; ++c) {
              std::array<double, kMaxFeatures + 1> z{};
              for (int a = 0; a < m; ++a) {
                double s = B[size_t(a * 3 + c)];
                for (int k = 0; k < a; ++k) s -= L[size_t(a * m + k)] * z[size_t(k)];
                z[size_t(a)] = s / L[size_t(a * m + a)];
              }
              for (int a = m - 1; a >= 0; --a) {
                double s = z[size_t(a)];
                for (int k = a + 1; k < m; ++k) s -= L[size_t(k * m + a)] * beta[size_t(k * 3 + c)];
                beta[size_t(a * 3 + c)] = s / L[size_t(a * m + a)];
              }
            }
          } else {
            // Degenerate window (only the pixel itself): the weighted mean.
            for (int c = 0; c < 3; ++c)
              beta[size_t(c)] = wsum > 0 ? B[size_t(c)] / wsum : y.at(px, py, c);
          }
          // Every pixel of the window takes this window's prediction.
          for (int i = 0; i < rows; ++i) {
            const float* xq = &X[size_t(i * m)];
            const size_t q = size_t(Q[size_t(i)]);
            const float wt = W[size_t(i)];
            for (int c = 0; c < 3; ++c) {
              double pred = 0;
              for (int a = 0; a < m; ++a) pred += xq[a] * beta[size_t(a * 3 + c)];
              acc[q * 3 + c] += wt * pred;
            }
            wacc[q] += wt;
          }
        }
    });
  }
  Plane out(w, h, 3);
  for (size_t i = 0; i < size_t(w) * h; ++i)
    for (int c = 0; c < 3; ++c)
      out.data[i * 3 + c] = wacc[i] > 0 ? float(acc[i * 3 + c] / wacc[i]) : y.data[i * 3 + c];
  return out;
}

}  // namespace

void NFORFilter::filter(const Plane& color, const Plane& variance, Plane& out,
                        const ProgressCallback& progress) {
  const int r = int(param("radius")), f = int(param("patch"));
  const float ridge = float(param("ridge"));
  if (r < 1 || r > 16 || f < 0 || f > 5 || !(ridge > 0))
    throw Error("nfor: need 1 <= radius <= 16, 0 <= patch <= 5, ridge > 0");
  const int w = color.width, h = color.height;
  // Features, prefiltered where their halves are given (sec. 4.1).
  struct Feat {
    const char *mean, *a, *b, *var;
  };
  std::vector<Plane> featStore;
  featStore.reserve(3);
  for (const Feat& ft : {Feat{"albedo", "albedoHalfA", "albedoHalfB", "albedoVariance"},
                         Feat{"normal", "normalHalfA", "normalHalfB", "normalVariance"},
                         Feat{"depth", "depthHalfA", "depthHalfB", "depthVariance"}}) {
    if (!hasInput(ft.mean)) continue;
    if (hasInput(ft.a) && hasInput(ft.b))
      featStore.push_back(
          prefilterFeature(input(ft.a), input(ft.b), hasInput(ft.var) ? &input(ft.var) : nullptr));
    else
      featStore.push_back(input(ft.mean));
  }
  // Features packed per pixel and scaled by their spread over the image, so
  // the ridge term weighs every feature alike.
  int nf = 0;
  for (const Plane& p : featStore) nf += p.channels;
  std::vector<float> feat(size_t(w) * h * size_t(nf));
  int off = 0;
  for (const Plane& p : featStore) {
    for (int c = 0; c < p.channels; ++c) {
      double m = 0, s2 = 0;
      for (int i = 0; i < w * h; ++i) m += p.data[size_t(i) * p.channels + c];
      m /= w * h;
      for (int i = 0; i < w * h; ++i) s2 += std::pow(p.data[size_t(i) * p.channels + c] - m, 2);
      const float scale = float(1 / (std::sqrt(s2 / (w * h)) + 1e-3));
      for (int i = 0; i < w * h; ++i)
        feat[size_t(i) * nf + size_t(off + c)] = p.data[size_t(i) * p.channels + c] * scale;
    }
    off += p.channels;
  }
  if (progress && !progress(0.2)) return;
  const bool full = &color == &input("color");
  const Plane& A = full ? input("halfA") : color;
  const Plane& B = full ? input("halfB") : color;
  Plane halfVar = full ? halfVariance(variance) : variance;
  for (float& v : halfVar.data) v = std::max(v, 1e-8f);
  // Bandwidth candidates (sec. 4.3); the variance is smoothed as for nlmeans.
  Plane sv = boxBlur(halfVar, 3);
  const std::vector<float> ks = {0.5f, 1.0f};
  std::vector<Plane> outs, errs;
  for (size_t i = 0; i < ks.size(); ++i) {
    const auto wB = windowWeights(B, sv, r, f, ks[i]);
    Plane FA = regress(A, feat, nf, wB, r, ridge);
    const auto wA = full ? windowWeights(A, sv, r, f, ks[i]) : wB;
    Plane FB = full ? regress(B, feat, nf, wA, r, ridge) : FA;
    Plane F(w, h, 3);
    for (size_t j = 0; j < F.data.size(); ++j) F.data[j] = 0.5f * (FA.data[j] + FB.data[j]);
    outs.push_back(std::move(F));
    errs.push_back(boxBlur(dualBufferMSE(FA, FB, A, B, halfVar), 3));
    if (progress && !progress(0.2 + 0.8 * double(i + 1) / ks.size())) return;
  }
  blendByError(outs, errs, 2.0, out, error_);
}

bool NFORFilter::ownErrorEstimate(Plane& error) {
  error = error_;
  return true;
}

}  // namespace kiln
