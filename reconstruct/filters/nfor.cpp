#include "reconstruct/filters/nfor.h"

#include <tbb/parallel_for.h>

#include <array>
#include <cmath>

#include "reconstruct/filters/huge_page_allocator.h"
#include "reconstruct/filters/nlmeans.h"
#include "reconstruct/filters/plane_ops.h"
#include "render/core/error.h"

namespace kiln {

namespace {

// Sec. 4.1: cross-filter a feature's halves and average them (NL-means of
// radius r, patch radius f, sensitivity k).
Plane prefilterFeature(const Plane& a, const Plane& b, const Plane* variance, int r, int f,
                       float k) {
  Plane var(a.width, a.height, a.channels, 1e-4f);
  if (variance)
    for (size_t i = 0; i < var.data.size(); ++i)
      var.data[i] = std::max(2 * variance->data[i], 1e-6f);
  Plane fa, fb;
  nlmeansApply(b, var, a, fa, r, f, k, 1.0f, {});
  nlmeansApply(a, var, b, fb, r, f, k, 1.0f, {});
  Plane out(a.width, a.height, a.channels);
  for (size_t i = 0; i < out.data.size(); ++i) out.data[i] = 0.5f * (fa.data[i] + fb.data[i]);
  return out;
}

using WeightBuffer = std::vector<float, HugePageAllocator<float>>;

constexpr int kMaxFeatures = 7;  // albedo 3, normal 3, depth 1
// The design row: the constant, optionally the offset from the window's
// centre in x and y (the paper's regression is first order in screen space
// too; `spatial`), then the features. The offsets are off by default: they
// help some scenes and hurt others (docs/reconstruction.md).
constexpr int kSpatial = 2;

// NL-means weights of every window offset from `guide`, for the image rows
// [r0, r1): weights.data[o * (r1 - r0) * w + (y - r0) * w + x], offset-major so
// that each offset's pass writes one contiguous plane (pixel-major, each pass
// touched every cache line of the buffer), and zero where the partner falls
// outside the image. The patch distances are computed on the guide's rows
// that these need (r + f beyond each end), so the values are the whole
// image's. Every entry is written, so a buffer reused from an earlier call
// needs no clearing (and its pages no faulting in again).
struct WeightRows {
  int r0 = 0, r1 = 0;
  WeightBuffer data;
};
void windowWeights(const Plane& guide, const Plane& var, int r, int f, float k, int r0, int r1,
                   WeightRows& out) {
  const int w = guide.width, h = guide.height, side = 2 * r + 1;
  const int c0 = std::max(0, r0 - r - f), c1 = std::min(h, r1 + r + f);
  const bool whole = c0 == 0 && c1 == h;
  const Plane gc = whole ? Plane() : guide.rows(c0, c1), vc = whole ? Plane() : var.rows(c0, c1);
  const Plane &g = whole ? guide : gc, &v = whole ? var : vc;
  const size_t n = size_t(w) * (r1 - r0), cn = size_t(w) * (c1 - c0);
  out.r0 = r0;
  out.r1 = r1;
  out.data.resize(n * side * side);
  std::vector<float> d(cn), t(cn);
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      float* plane = &out.data[size_t((dy + r) * side + (dx + r)) * n];
      patchDistances(g, v, dx, dy, f, k, 1.0f, d, t);
      const int x0 = std::clamp(-dx, 0, w), x1 = std::clamp(w - dx, x0, w);
      tbb::parallel_for(r0, r1, [&](int y) {
        float* o = plane + size_t(y - r0) * w;
        if (y + dy < 0 || y + dy >= h) {
          std::fill(o, o + w, 0.0f);
          return;
        }
        const float* dr = &d[size_t(y - c0) * w];
        std::fill(o, o + x0, 0.0f);
        for (int x = x0; x < x1; ++x) o[x] = nlmeansWeight(dr[x]);
        std::fill(o + x1, o + w, 0.0f);
      });
    }
}

// Sec. 4.2: collaborative first-order regression of `y` on the features
// (packed, scaled: nf values per pixel), weights from NL-means on `guide`
// (radius r, patch radius `patch`, sensitivity k). Each feature coefficient
// is regularised by the ridge plus its window's weighted feature variance
// (`featVar`, packed alike, times `featNoise`): a noisy feature (the albedo
// at a light's edge, whose coverage it samples as the colour does) is
// trusted less, and an exact one (a wall's normal) is hardly shrunk.
// The normal equations are accumulated in float over fixed 10-wide rows (the
// constant, two screen offsets, up to 7 features, zero padding), which the
// compiler vectorises; features are scaled to unit spread, so float keeps
// ample precision for the small system, which is then solved in double.
// Windows are centred on every `stride`-th pixel in x and y: each pixel
// still collects the predictions of about (2r + 1)^2 / stride^2 windows.
// With `symmetric`, a window's prediction is accumulated into each pixel with
// the smaller of the two directions' weights (the fit keeps the centre's).
// The weights are computed in tiles of rows, two tiles held at a time, so
// memory stays bounded on large frames: all rows are one tile while a tile's
// weights fit in `tileBytes` (the default 128 MB holds 763 rows at 256 px
// wide and radius 6). A tile's distances need r + f rows beyond its weight
// rows at each end, which its neighbour computes again; even so, at 1024^2
// nfor measured 14.1 s tiled against 16.9 s in one tile, and 1.40 GB at its
// peak against 1.96 GB.
Plane regress(const Plane& y, const std::vector<float>& feat, const std::vector<float>& featVar,
              int nf, const Plane& guide, const Plane& guideVar, int patch, float k, int r,
              float ridge, float featNoise, int stride, bool spatial, bool symmetric,
              size_t tileBytes, std::array<WeightRows, 2>& tiles) {
  // With `spatial` off the offset columns stay zero (the ridge keeps the
  // system definite): an 8-wide row without them measured no faster.
  constexpr int M = 1 + kSpatial + kMaxFeatures;
  const int w = y.width, h = y.height, side = 2 * r + 1, m = 1 + kSpatial + nf;
  const float invR = spatial ? 1.0f / float(r) : 0.0f;
  std::vector<double> acc(size_t(w) * h * 3, 0), wacc(size_t(w) * h, 0);
  std::vector<double> wacc1(stride > 1 ? size_t(w) * h : 0, 0);  // the first sweep's alone
  // Windows overlap, so a tile's rows are processed in bands taller than a
  // window, in two colours: no two bands in flight accumulate into the same
  // pixels.
  const int band = 2 * r + 1;
  auto sweep = [&](const WeightRows& wr, int y0, int y1, const auto& isCentre, bool first) {
    const size_t n = size_t(w) * (wr.r1 - wr.r0), base = size_t(wr.r0) * w;
    const float* weights = wr.data.data();
    for (int parity = 0; parity < 2; ++parity) {
      tbb::parallel_for(0, (y1 - y0 + band - 1) / band, [&](int b) {
        if (b % 2 != parity) return;
        std::vector<std::array<float, M>> X(size_t(side * side));  // the window's design rows
        std::vector<int> Q(size_t(side * side));
        std::vector<float> W(size_t(side * side));
        for (int py = y0 + b * band; py < std::min(y1, y0 + (b + 1) * band); ++py)
          for (int px = 0; px < w; ++px) {
            if (!isCentre(px, py)) continue;
            alignas(32) float A[M][M] = {};
            alignas(32) float B[3][M] = {};
            const size_t p = size_t(py) * w + px - base;
            const float* fp = &feat[(size_t(py) * w + px) * nf];
            int rows = 0;
            double wsum = 0;
            alignas(32) float noise[M] = {};  // the window's weighted feature variances
            for (int dy = -r; dy <= r; ++dy)
              for (int dx = -r; dx <= r; ++dx) {
                const float wt = weights[size_t((dy + r) * side + (dx + r)) * n + p];
                if (wt < 1e-6f) continue;
                const int q = (py + dy) * w + (px + dx);
                std::array<float, M>& xq = X[size_t(rows)];
                const float* fq = &feat[size_t(q) * nf];
                xq.fill(0);
                xq[0] = 1;
                xq[1] = float(dx) * invR;
                xq[2] = float(dy) * invR;
                for (int j = 0; j < nf; ++j) xq[size_t(j + 1 + kSpatial)] = fq[j] - fp[j];
                const float* yq = &y.data[size_t(q) * 3];
                for (int a = 0; a < M; ++a) {
                  const float wa = wt * xq[size_t(a)];
                  for (int c = 0; c < M; ++c) A[a][c] += wa * xq[size_t(c)];
                }
                for (int c = 0; c < 3; ++c) {
                  const float wy = wt * yq[c];
                  for (int a = 0; a < M; ++a) B[c][a] += wy * xq[size_t(a)];
                }
                const float* vq = &featVar[size_t(q) * nf];
                for (int j = 0; j < nf; ++j) noise[j + 1 + kSpatial] += wt * vq[j];
                Q[size_t(rows)] = q;
                // The window's prediction lands in q only as far as q, from
                // its own side, takes p as alike: variance cancellation is
                // one-sided, so a noisy p would otherwise claim clean,
                // darker neighbours (a highlight's black surround).
                W[size_t(rows)] =
                    symmetric
                        ? std::min(
                              wt,
                              weights[size_t((r - dy) * side + (r - dx)) * n + size_t(q) - base])
                        : wt;
                ++rows;
                wsum += wt;
              }
            // Cholesky solve of (A + regularisation) beta = B in double.
            std::array<double, M * M> L{};
            bool ok = true;
            for (int a = 0; a < m && ok; ++a)
              for (int bb = 0; bb <= a; ++bb) {
                double s =
                    A[bb][a] + (a == bb && a > 0 ? ridge * wsum + featNoise * noise[a] : 0.0);
                for (int k = 0; k < bb; ++k) s -= L[size_t(a * M + k)] * L[size_t(bb * M + k)];
                if (a == bb) {
                  if (!(s > 1e-12))
                    ok = false;
                  else
                    L[size_t(a * M + a)] = std::sqrt(s);
                } else {
                  L[size_t(a * M + bb)] = s / L[size_t(bb * M + bb)];
                }
              }
            alignas(32) float beta[3][M] = {};
            if (ok) {
              for (int c = 0; c < 3; ++c) {
                std::array<double, M> z{}, bt{};
                for (int a = 0; a < m; ++a) {
                  double s = B[c][a];
                  for (int k = 0; k < a; ++k) s -= L[size_t(a * M + k)] * z[size_t(k)];
                  z[size_t(a)] = s / L[size_t(a * M + a)];
                }
                for (int a = m - 1; a >= 0; --a) {
                  double s = z[size_t(a)];
                  for (int k = a + 1; k < m; ++k) s -= L[size_t(k * M + a)] * bt[size_t(k)];
                  bt[size_t(a)] = s / L[size_t(a * M + a)];
                }
                for (int a = 0; a < m; ++a) beta[c][a] = float(bt[size_t(a)]);
              }
            } else {
              // Degenerate window (only the pixel itself): the weighted mean.
              for (int c = 0; c < 3; ++c)
                beta[c][0] = wsum > 0 ? float(B[c][0] / wsum) : y.at(px, py, c);
            }
            // Every pixel of the window takes this window's prediction.
            for (int i = 0; i < rows; ++i) {
              const std::array<float, M>& xq = X[size_t(i)];
              const size_t q = size_t(Q[size_t(i)]);
              const float wt = W[size_t(i)];
              for (int c = 0; c < 3; ++c) {
                float pred = 0;
                for (int a = 0; a < M; ++a) pred += xq[size_t(a)] * beta[c][a];
                acc[q * 3 + c] += wt * pred;
              }
              wacc[q] += wt;
              if (first && stride > 1) wacc1[q] += wt;
            }
          }
      });
    }
  };
  // Windows centred on every stride-th pixel in x and y, then on every pixel
  // those windows left with less weight than its own window would give it
  // (1): a pixel unlike all its neighbouring centres still gets its fit. A
  // tile's second sweep waits for the next tile's first, the last that
  // reaches its rows.
  const int tileRows = std::clamp(
      int(tileBytes / (sizeof(float) * size_t(w) * side * side)) - 2 * r, std::min(h, 64), h);
  const int nt = (h + tileRows - 1) / tileRows;
  std::vector<char> centre(stride > 1 ? size_t(w) * h : 0, 0);
  for (int t = 0; t <= nt; ++t) {
    if (t < nt) {
      const int y0 = t * tileRows, y1 = std::min(h, y0 + tileRows);
      WeightRows& wr = tiles[size_t(t % 2)];
      windowWeights(guide, guideVar, r, patch, k, std::max(0, y0 - r), std::min(h, y1 + r), wr);
      sweep(
          wr, y0, y1, [&](int px, int py) { return px % stride == 0 && py % stride == 0; }, true);
    }
    if (t >= 1 && stride > 1) {
      const int y0 = (t - 1) * tileRows, y1 = std::min(h, y0 + tileRows);
      for (int py = y0; py < y1; ++py)
        for (int px = 0; px < w; ++px)
          centre[size_t(py) * w + px] =
              !(px % stride == 0 && py % stride == 0) && wacc1[size_t(py) * w + px] < 1.0;
      sweep(
          tiles[size_t((t - 1) % 2)], y0, y1,
          [&](int px, int py) { return centre[size_t(py) * w + px] != 0; }, false);
    }
  }
  Plane out(w, h, 3);
  for (size_t i = 0; i < size_t(w) * h; ++i)
    for (int c = 0; c < 3; ++c)
      out.data[i * 3 + c] = wacc[i] > 0 ? float(acc[i * 3 + c] / wacc[i]) : y.data[i * 3 + c];
  return out;
}

// The variance smoothed over a (2r + 1)^2 box, each neighbour weighted by
// exp(-|feature difference|^2 / s2) (features at unit spread), so the
// variance does not cross the edges the features see. A plain box carries a
// light's edge variance (coverage noise at radiance 17) onto the 2-pixel
// unlit gap beside the Cornell box's light, whose NL-means distances then
// vanish and whose windows take in the lit ceiling.
Plane featureGuidedBlur(const Plane& v, const std::vector<float>& feat, int nf, int r, float s2) {
  const int w = v.width, h = v.height;
  Plane out(w, h, v.channels);
  tbb::parallel_for(0, h, [&](int y) {
    std::vector<double> acc(size_t(v.channels));
    for (int x = 0; x < w; ++x) {
      const float* fp = &feat[(size_t(y) * w + x) * nf];
      std::fill(acc.begin(), acc.end(), 0.0);
      double ws = 0;
      for (int qy = std::max(0, y - r); qy <= std::min(h - 1, y + r); ++qy)
        for (int qx = std::max(0, x - r); qx <= std::min(w - 1, x + r); ++qx) {
          const float* fq = &feat[(size_t(qy) * w + qx) * nf];
          float d2 = 0;
          for (int j = 0; j < nf; ++j) d2 += (fq[j] - fp[j]) * (fq[j] - fp[j]);
          const double wt = expNonPositive(-d2 / s2);
          ws += wt;
          for (int c = 0; c < v.channels; ++c) acc[size_t(c)] += wt * v.at(qx, qy, c);
        }
      for (int c = 0; c < v.channels; ++c) out.at(x, y, c) = float(acc[size_t(c)] / ws);
    }
  });
  return out;
}

}  // namespace

void NFORFilter::filter(const Plane& color, const Plane& variance, Plane& out,
                        const ProgressCallback& progress) {
  const int r = int(param("radius")), f = int(param("patch"));
  const float ridge = float(param("ridge")), featNoise = float(param("feature_noise"));
  const int f2 = int(param("second_patch"));
  const int r2 = int(param("second_radius")), stride2 = int(param("second_stride"));
  const int stride = int(param("stride"));
  const bool spatial = param("spatial") != 0;
  const int selectBlur = int(param("select_blur"));
  const double sharpness = param("sharpness");
  const float kLow = float(param("k_low")), kHigh = float(param("k_high"));
  const float kWide = float(param("k_wide"));
  const float secondScale = float(param("second_scale"));
  const bool symmetric = param("symmetric") != 0;
  const double tileMB = param("tile_mb");
  const int varRadius = int(param("var_radius"));
  const float varFeature = float(param("var_feature"));
  const int featRadius = int(param("feature_radius")), featPatch = int(param("feature_patch"));
  const float featK = float(param("feature_k"));
  if (r < 1 || r > 16 || f < 0 || f > 5 || f2 < 0 || f2 > 5 || !(ridge > 0) || !(featNoise >= 0) ||
      stride < 1 || stride > r || !(kLow > 0) || !(kHigh > 0) || selectBlur < 0 ||
      selectBlur > 16 || !(sharpness > 0) || varRadius < 0 || varRadius > 16 ||
      !(varFeature >= 0) || !(kWide >= 0) || !(secondScale > 0) || !(tileMB >= 1) || r2 < 1 ||
      r2 > 16 || stride2 < 1 || stride2 > r2 || featRadius < 0 || featRadius > 16 ||
      featPatch < 0 || featPatch > 5 || !(featK > 0))
    throw Error(
        "nfor: need 1 <= radius <= 16, 0 <= patch, second_patch <= 5, ridge > 0, "
        "feature_noise >= 0, 1 <= stride <= radius, k_low > 0, k_high > 0, 0 <= select_blur <= 16, "
        "sharpness > 0, 0 <= var_radius <= 16, var_feature >= 0, k_wide >= 0, "
        "second_scale > 0, tile_mb >= 1, 1 <= second_radius <= 16, "
        "1 <= second_stride <= second_radius, 0 <= feature_radius <= 16, "
        "0 <= feature_patch <= 5 and feature_k > 0");
  const size_t tileBytes = size_t(tileMB * double(1 << 20));
  const int w = color.width, h = color.height;
  // Features, prefiltered where their halves are given (sec. 4.1).
  struct Feat {
    const char *mean, *a, *b, *var;
  };
  struct Stored {
    Plane values;
    const Plane* variance;  // where given
  };
  std::vector<Stored> featStore;
  featStore.reserve(3);
  for (const Feat& ft : {Feat{"albedo", "albedoHalfA", "albedoHalfB", "albedoVariance"},
                         Feat{"normal", "normalHalfA", "normalHalfB", "normalVariance"},
                         Feat{"depth", "depthHalfA", "depthHalfB", "depthVariance"}}) {
    if (!hasInput(ft.mean)) continue;
    const Plane* var = hasInput(ft.var) ? &input(ft.var) : nullptr;
    if (hasInput(ft.a) && hasInput(ft.b))
      featStore.push_back(
          {prefilterFeature(input(ft.a), input(ft.b), var, featRadius, featPatch, featK), var});
    else
      featStore.push_back({input(ft.mean), var});
  }
  // Features packed per pixel and scaled by their spread over the image, so
  // the ridge term weighs every feature alike; their variances alike (those
  // of the unfiltered features' means: the prefilter lowers them by an
  // unknown factor, which `feature_noise` absorbs).
  int nf = 0;
  for (const Stored& st : featStore) nf += st.values.channels;
  std::vector<float> feat(size_t(w) * h * size_t(nf)), featVar(feat.size(), 0.0f);
  int off = 0;
  for (const Stored& st : featStore) {
    const Plane& p = st.values;
    const Plane* pv = st.variance;
    for (int c = 0; c < p.channels; ++c) {
      double m = 0, s2 = 0;
      for (int i = 0; i < w * h; ++i) m += p.data[size_t(i) * p.channels + c];
      m /= w * h;
      for (int i = 0; i < w * h; ++i) s2 += std::pow(p.data[size_t(i) * p.channels + c] - m, 2);
      const float scale = float(1 / (std::sqrt(s2 / (w * h)) + 1e-3));
      for (int i = 0; i < w * h; ++i)
        feat[size_t(i) * nf + size_t(off + c)] = p.data[size_t(i) * p.channels + c] * scale;
      if (pv)
        for (int i = 0; i < w * h; ++i)
          featVar[size_t(i) * nf + size_t(off + c)] =
              pv->data[size_t(i) * p.channels + c] * scale * scale;
    }
    off += p.channels;
  }
  if (progress && !progress(0.2)) return;
  const bool full = &color == &input("color");
  const Plane& A = full ? input("halfA") : color;
  const Plane& B = full ? input("halfB") : color;
  Plane halfVar = full ? halfVariance(variance) : variance;
  for (float& v : halfVar.data) v = std::max(v, 1e-8f);
  // Bandwidth candidates (sec. 4.3); the variance is smoothed as for
  // nlmeans, but within the features' edges.
  const Plane sv = varFeature > 0 ? featureGuidedBlur(halfVar, feat, nf, varRadius, varFeature)
                                  : boxBlur(halfVar, varRadius);
  std::vector<float> ks = {kLow, kHigh};
  if (kWide > 0) ks.push_back(kWide);
  const bool secondPass = param("second_pass") != 0;
  const double steps = double(ks.size()) + (secondPass ? 1 : 0);
  std::array<WeightRows, 2> weights;  // reused by every regression for its window weights
  // Regresses each half with NL-means weights from the other (yB guides yA,
  // yA guides yB; with only one buffer it guides itself); F is their mean,
  // E its dual-buffer MSE estimate against the input halves.
  struct Dual {
    Plane FA, FB, F, E, S, Q;  // Q: the estimate reported for choosing between filters
  };
  // The candidates are chosen on MSE estimates smoothed relative to each
  // pixel's colour squared (what is reported stays the absolute estimate,
  // smoothed as it is, which tracks the true error better): a
  // bright pixel's estimate (a light's edge pixel, its halves noisy) would
  // swamp its dim neighbours' and hide a candidate's leak into them.
  Plane scale(w, h, 3);
  for (size_t j = 0; j < scale.data.size(); ++j)
    scale.data[j] = float(color.data[j] * color.data[j] + 1e-2);
  auto smoothRelative = [&](Plane E) {
    for (size_t j = 0; j < E.data.size(); ++j) E.data[j] /= scale.data[j];
    E = boxBlur(E, selectBlur);
    for (size_t j = 0; j < E.data.size(); ++j) E.data[j] *= scale.data[j];
    return E;
  };
  auto dual = [&](const Plane& yA, const Plane& yB, const Plane& guideVar, int patch, float k,
                  int windowRadius, int windowStride) {
    Dual d;
    d.FA = regress(yA, feat, featVar, nf, yB, guideVar, patch, k, windowRadius, ridge, featNoise,
                   windowStride, spatial, symmetric, tileBytes, weights);
    d.FB = full ? regress(yB, feat, featVar, nf, yA, guideVar, patch, k, windowRadius, ridge,
                          featNoise, windowStride, spatial, symmetric, tileBytes, weights)
                : d.FA;
    d.F = Plane(w, h, 3);
    for (size_t j = 0; j < d.F.data.size(); ++j) d.F.data[j] = 0.5f * (d.FA.data[j] + d.FB.data[j]);
    const Plane mse = dualBufferMSE(d.FA, d.FB, A, B, halfVar);
    d.E = boxBlur(mse, selectBlur);
    d.S = smoothRelative(mse);
    d.Q = dualBufferMSESmoothed(d.FA, d.FB, A, B, halfVar, 3);
    return d;
  };
  std::vector<Plane> outs, errs, sels, outsA, outsB, choices;
  for (size_t i = 0; i < ks.size(); ++i) {
    Dual d = dual(A, B, sv, f, ks[i], r, stride);
    outs.push_back(std::move(d.F));
    errs.push_back(std::move(d.E));
    sels.push_back(std::move(d.S));
    choices.push_back(std::move(d.Q));
    outsA.push_back(std::move(d.FA));
    outsB.push_back(std::move(d.FB));
    if (progress && !progress(0.2 + 0.8 * double(i + 1) / steps)) return;
  }
  std::vector<Plane> sel;
  blendByError(outs, sels, errs, sharpness, out, error_, &sel);
  choice_ = blendByWeights(choices, sel);
  if (!secondPass || !full) return;
  // Sec. 5.4, the second pass: the first pass's selected halves, now far
  // less noisy, guide a new regression. Their squared difference / 4 is the
  // variance of their mean; each half is regressed with weights from the
  // other, so the dual-buffer MSE estimate still applies to the result.
  const Plane SA = blendByWeights(outsA, sel), SB = blendByWeights(outsB, sel),
              selError = blendByWeights(sels, sel);
  Plane sVar(w, h, 3);
  for (size_t j = 0; j < SA.data.size(); ++j) {
    const float d = SB.data[j] - SA.data[j];
    sVar.data[j] = std::max(0.25f * d * d, 1e-8f);
  }
  outsA.clear();
  outsB.clear();
  const Dual pass2 = dual(SA, SB, boxBlur(sVar, 3), f2, 1.0f, r2, stride2);
  // The two passes blended per pixel by their estimated errors, the second
  // pass's scaled by `second_scale`. That scale is measured, not derived
  // (docs/reconstruction.md): both passes' estimates overstate the error
  // most in dark regions (the max(0, .) of a noisy bias term), the first
  // pass's more.
  Plane pass2Sel = pass2.S;
  for (float& v : pass2Sel.data) v *= secondScale;
  std::vector<Plane> finals = {out, pass2.F}, finalSels = {selError, pass2Sel},
                     finalErrs = {error_, pass2.E};
  std::vector<Plane> finalWeights;
  blendByError(finals, finalSels, finalErrs, 2.0, out, error_, &finalWeights);
  choice_ = blendByWeights({choice_, pass2.Q}, finalWeights);
  if (progress) progress(1.0);
}

bool NFORFilter::ownErrorEstimate(Plane& error, Plane& selection) {
  // The candidates were chosen on finely resolved estimates (select_blur);
  // what is reported is smoothed over the 7 x 7 pixels the other filters'
  // estimates cover: on the Cornell box (128^2, 16 spp) its correlation with
  // the true error is 0.89 (0.81 when the candidates were chosen on absolute estimates).
  const int reportBlur = std::max(0, 3 - int(param("select_blur")));
  error = reportBlur > 0 ? boxBlur(error_, reportBlur) : error_;
  selection = choice_;
  return true;
}

}  // namespace kiln
