#include "reconstruct/filters/nfor.h"

#include <tbb/parallel_for.h>

#include <array>
#include <cmath>
#include <cstring>

#include "reconstruct/filters/coarse_scale.h"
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
using SumBuffer = std::vector<double, HugePageAllocator<double>>;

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
void windowWeights(const Plane& guide, const Plane& var, int r, int f, float k, bool geometric,
                   int r0, int r1, WeightRows& out) {
  const int w = guide.width, h = guide.height, side = 2 * r + 1;
  const int c0 = std::max(0, r0 - r - f), c1 = std::min(h, r1 + r + f);
  const bool whole = c0 == 0 && c1 == h;
  const Plane gc = whole ? Plane() : guide.rows(c0, c1), vc = whole ? Plane() : var.rows(c0, c1);
  const Plane &g = whole ? guide : gc, &v = whole ? var : vc;
  const size_t n = size_t(w) * (r1 - r0), cn = size_t(w) * (c1 - c0);
  out.r0 = r0;
  out.r1 = r1;
  // Grown without copying or clearing what it held: every entry is written.
  if (n * side * side > out.data.capacity()) WeightBuffer().swap(out.data);
  out.data.resize(n * side * side);
  std::vector<float> d(cn), t(cn);
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      float* plane = &out.data[size_t((dy + r) * side + (dx + r)) * n];
      patchDistances(g, v, dx, dy, f, k, 1.0f, d, t, geometric);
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

// Sec. 4.2: collaborative first-order regression of a colour on the
// features (packed, scaled: nf values per pixel), weights from NL-means on a
// guide. Each feature coefficient is regularised by the ridge plus its
// window's weighted feature variance (`featVar`, packed alike, times
// `featNoise`): a noisy feature (the albedo at a light's edge, whose
// coverage it samples as the colour does) is trusted less, and an exact one
// (a wall's normal) is hardly shrunk. The design row holds the constant,
// the two screen offsets where `spatial` is on, and the features, padded
// with zeros to W = 8 or 16 floats, one or two vectors: the normal
// equations are accumulated in float a vector at a time; features are
// scaled to unit spread, so float keeps ample precision for the small
// system, which is then solved in double. Without the offsets a Cornell
// box's eight columns fill one vector, where they took two (the offsets'
// zero columns, which change no other coefficient, were carried along).
constexpr int kMaxColumns = 1 + kSpatial + kMaxFeatures;
constexpr int paddedWidth(int columns) {
  return columns <= 8 ? 8 : 16;
}
// The design row's column of the first feature: after the constant and,
// with `spatial`, the two offsets.
constexpr int firstFeatureColumn(bool spatial) {
  return spatial ? 1 + kSpatial : 1;
}

// Every pixel's features placed in a design row of paddedWidth(columns)
// floats, at the columns they take (after the constant and the offsets),
// zero elsewhere: a window's row is then its pixel's less the centre's plus
// the constant and offsets, whole vectors at a time (a row written float by
// float and read back as vectors stalled the loads that followed).
// Without features a row is the constant alone (and the offsets).
std::vector<float> designRows(const std::vector<float>& feat, int nf, bool spatial, size_t pixels) {
  const int f0 = firstFeatureColumn(spatial), width = paddedWidth(f0 + nf);
  std::vector<float> rows(pixels * size_t(width), 0.0f);
  for (size_t i = 0; i < pixels; ++i)
    for (int j = 0; j < nf; ++j)
      rows[i * size_t(width) + size_t(f0 + j)] = feat[i * size_t(nf) + size_t(j)];
  return rows;
}

// The features and settings every regression of one filter() call shares.
struct Regressor {
  const std::vector<float>& rows;  // designRows(), paddedWidth(columns()) floats a pixel
  const std::vector<float>& featVar;
  int nf;
  float ridge, featNoise;
  bool spatial, symmetric, geometric;
  size_t tileBytes;
  // Reused by every regression: the window weights' tiles and the sums of
  // the predictions (a fresh buffer's pages were faulted in by one thread).
  struct Scratch {
    std::array<WeightRows, 2> tiles;
    SumBuffer acc, wacc, wacc1;
  };
  Scratch& scratch;

  // Regresses `y` with NL-means weights from `guide` (radius r, patch
  // radius `patch`, sensitivity k), windows centred on every `stride`-th
  // pixel in x and y (and on pixels they miss): each pixel still collects
  // the predictions of about (2r + 1)^2 / stride^2 windows.
  Plane operator()(const Plane& y, const Plane& guide, const Plane& guideVar, int patch, float k,
                   int r, int stride) const;
  // The design row's columns: the constant, the offsets, the features.
  int columns() const { return firstFeatureColumn(spatial) + nf; }

 private:
  template <int W>
  Plane regress(const Plane& y, const Plane& guide, const Plane& guideVar, int patch, float k,
                int r, int stride) const;
};

using Float8 = float __attribute__((vector_size(32)));

// One window's weighted least-squares system, its design rows, the pixels
// they belong to and the weight each pixel takes the prediction with.
template <int W>
struct WindowSystem {
  static_assert(W % 8 == 0);
  using Row = std::array<float, W>;
  alignas(32) float A[W][W];
  alignas(32) float B[3][W];
  alignas(32) float noise[W];  // the window's weighted feature variances
  double wsum;
  int rows;
  std::vector<Row> X;
  std::vector<int> Q;
  std::vector<float> Wq;

  explicit WindowSystem(int side)
      : X(size_t(side * side)), Q(size_t(side * side)), Wq(size_t(side * side)) {}
  void clear() {
    std::fill(&A[0][0], &A[0][0] + W * W, 0.0f);
    std::fill(&B[0][0], &B[0][0] + 3 * W, 0.0f);
    std::fill(noise, noise + W, 0.0f);
    wsum = 0;
    rows = 0;
  }
};

// Cholesky solve of (A + regularisation) beta = B in double over the first
// m unknowns; false where the system is not positive definite.
template <int W>
bool solveWindow(const WindowSystem<W>& s, int m, float ridge, float featNoise, float beta[3][W]) {
  // Every entry read (row a, column k < a) is written first, so no clearing.
  std::array<double, W * W> L;
  for (int a = 0; a < m; ++a)
    for (int bb = 0; bb <= a; ++bb) {
      double v = s.A[bb][a] + (a == bb && a > 0 ? ridge * s.wsum + featNoise * s.noise[a] : 0.0);
      for (int k = 0; k < bb; ++k) v -= L[size_t(a * W + k)] * L[size_t(bb * W + k)];
      if (a == bb) {
        if (!(v > 1e-12)) return false;
        L[size_t(a * W + a)] = std::sqrt(v);
      } else {
        L[size_t(a * W + bb)] = v / L[size_t(bb * W + bb)];
      }
    }
  for (int c = 0; c < 3; ++c) {
    std::array<double, W> z{}, bt{};
    for (int a = 0; a < m; ++a) {
      double v = s.B[c][a];
      for (int k = 0; k < a; ++k) v -= L[size_t(a * W + k)] * z[size_t(k)];
      z[size_t(a)] = v / L[size_t(a * W + a)];
    }
    for (int a = m - 1; a >= 0; --a) {
      double v = z[size_t(a)];
      for (int k = a + 1; k < m; ++k) v -= L[size_t(k * W + a)] * bt[size_t(k)];
      bt[size_t(a)] = v / L[size_t(a * W + a)];
    }
    for (int a = 0; a < m; ++a) beta[c][a] = float(bt[size_t(a)]);
  }
  return true;
}

// Adds one weighted design row to the first m rows of a window's normal
// equations, each row of the sums as W / 8 vectors (GCC kept the loops
// scalar). Each sum adds the same products in the same order as a scalar
// loop, so the result is bitwise the same.
template <int W>
inline void accumulateRow(WindowSystem<W>& s, const typename WindowSystem<W>::Row& row, int m,
                          float wt, const float* yq) {
  constexpr int V = W / 8;
  Float8 x[V];
  std::memcpy(x, row.data(), sizeof x);
  auto add = [&](float* sums, float w) {
    Float8 a[V];
    std::memcpy(a, sums, sizeof a);
    for (int v = 0; v < V; ++v) a[v] += w * x[v];
    std::memcpy(sums, a, sizeof a);
  };
  for (int a = 0; a < m; ++a) add(s.A[a], wt * row[size_t(a)]);
  for (int c = 0; c < 3; ++c) add(s.B[c], wt * yq[c]);
}

// One regression: the windows' predictions accumulated into every pixel.
template <int W>
class Regression {
 public:
  Regression(const Regressor& g, const Plane& y, int r, int stride)
      : g_(g),
        y_(y),
        r_(r),
        stride_(stride),
        w_(y.width),
        side_(2 * r + 1),
        m_(g.columns()),
        f0_(firstFeatureColumn(g.spatial)),
        leads_(size_t(side_ * side_ * W), 0.0f),
        acc_(zeroed(g.scratch.acc, size_t(y.width) * y.height * 3)),
        wacc_(zeroed(g.scratch.wacc, size_t(y.width) * y.height)),
        wacc1_(zeroed(g.scratch.wacc1, stride > 1 ? size_t(y.width) * y.height : 0)) {
    // Each offset's constant and screen offsets, added to the feature
    // differences: the rows' lanes there are zero.
    const float invR = 1.0f / float(r);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        float* lead = &leads_[size_t((dy + r) * side_ + (dx + r)) * W];
        lead[0] = 1;
        if (g.spatial) {
          lead[1] = float(dx) * invR;
          lead[2] = float(dy) * invR;
        }
      }
  }

  // Fits the windows centred on the pixels of rows [y0, y1) where
  // isCentre(x, y), with the weights of `wr`. Windows overlap, so the rows
  // are processed in bands taller than a window, in two colours: no two
  // bands in flight accumulate into the same pixels.
  template <class IsCentre>
  void sweep(const WeightRows& wr, int y0, int y1, const IsCentre& isCentre, bool first) {
    const int band = 2 * r_ + 1;
    for (int parity = 0; parity < 2; ++parity) {
      tbb::parallel_for(0, (y1 - y0 + band - 1) / band, [&](int b) {
        if (b % 2 != parity) return;
        WindowSystem<W> s(side_);
        for (int py = y0 + b * band; py < std::min(y1, y0 + (b + 1) * band); ++py)
          for (int px = 0; px < w_; ++px)
            if (isCentre(px, py)) fitWindow(wr, px, py, s, first);
      });
    }
  }
  // Pixels the first sweep's windows reached with a total weight below 1.
  bool underweighted(size_t i) const { return wacc1_[i] < 1.0; }
  // The accumulated predictions' weighted mean; the input where none came.
  Plane result() const {
    Plane out(w_, y_.height, 3);
    for (size_t i = 0; i < wacc_.size(); ++i)
      for (int c = 0; c < 3; ++c)
        out.data[i * 3 + c] = wacc_[i] > 0 ? float(acc_[i * 3 + c] / wacc_[i]) : y_.data[i * 3 + c];
    return out;
  }

 private:
  void fitWindow(const WeightRows& wr, int px, int py, WindowSystem<W>& s, bool first) {
    gather(wr, px, py, s);
    alignas(32) float beta[3][W] = {};
    if (!solveWindow(s, m_, g_.ridge, g_.featNoise, beta)) {
      // Degenerate window (only the pixel itself): the weighted mean.
      for (int c = 0; c < 3; ++c)
        beta[c][0] = s.wsum > 0 ? float(s.B[c][0] / s.wsum) : y_.at(px, py, c);
    }
    spread(s, beta, first);
  }

  // The window's design rows and normal equations.
  void gather(const WeightRows& wr, int px, int py, WindowSystem<W>& s) const {
    constexpr int V = W / 8;
    const int r = r_, nf = g_.nf;
    const size_t n = size_t(w_) * (wr.r1 - wr.r0), base = size_t(wr.r0) * w_;
    const float* weights = wr.data.data();
    const size_t p = size_t(py) * w_ + px - base;
    Float8 centre[V];
    std::memcpy(centre, &g_.rows[(size_t(py) * w_ + px) * W], sizeof centre);
    s.clear();
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int o = (dy + r) * side_ + (dx + r);
        const float wt = weights[size_t(o) * n + p];
        if (wt < 1e-6f) continue;
        const int q = (py + dy) * w_ + (px + dx);
        Float8 x[V], lead[V];
        std::memcpy(x, &g_.rows[size_t(q) * W], sizeof x);
        std::memcpy(lead, &leads_[size_t(o) * W], sizeof lead);
        for (int v = 0; v < V; ++v) x[v] = (x[v] - centre[v]) + lead[v];
        auto& xq = s.X[size_t(s.rows)];
        std::memcpy(xq.data(), x, sizeof x);
        accumulateRow(s, xq, m_, wt, &y_.data[size_t(q) * 3]);
        const float* vq = g_.featVar.data() + size_t(q) * nf;
        for (int j = 0; j < nf; ++j) s.noise[f0_ + j] += wt * vq[j];
        s.Q[size_t(s.rows)] = q;
        // The window's prediction lands in q only as far as q, from its own
        // side, takes p as alike: variance cancellation is one-sided, so a
        // noisy p would otherwise claim clean, darker neighbours (a
        // highlight's black surround).
        s.Wq[size_t(s.rows)] =
            g_.symmetric
                ? std::min(wt, weights[size_t((r - dy) * side_ + (r - dx)) * n + size_t(q) - base])
                : wt;
        ++s.rows;
        s.wsum += wt;
      }
  }

  // Every pixel of the window takes this window's prediction.
  void spread(const WindowSystem<W>& s, const float beta[3][W], bool first) {
    for (int i = 0; i < s.rows; ++i) {
      const auto& xq = s.X[size_t(i)];
      const size_t q = size_t(s.Q[size_t(i)]);
      const float wt = s.Wq[size_t(i)];
      for (int c = 0; c < 3; ++c) {
        float pred = 0;
        for (int a = 0; a < m_; ++a) pred += xq[size_t(a)] * beta[c][a];
        acc_[q * 3 + c] += wt * pred;
      }
      wacc_[q] += wt;
      if (first && stride_ > 1) wacc1_[q] += wt;
    }
  }

  // `b` sized to n and cleared, by every thread.
  static SumBuffer& zeroed(SumBuffer& b, size_t n) {
    b.resize(n);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 14), [&](const auto& range) {
      std::fill(b.begin() + ptrdiff_t(range.begin()), b.begin() + ptrdiff_t(range.end()), 0.0);
    });
    return b;
  }

  const Regressor& g_;
  const Plane& y_;
  const int r_, stride_, w_, side_, m_, f0_;
  std::vector<float> leads_;  // per window offset, W floats
  SumBuffer &acc_, &wacc_;
  SumBuffer& wacc1_;  // the first sweep's weights alone
};

// Windows centred on every stride-th pixel in x and y, then on every pixel
// those windows left with less weight than its own window would give it
// (1): a pixel unlike all its neighbouring centres still gets its fit. The
// weights are computed in tiles of rows, two tiles held at a time, so
// memory stays bounded on large frames: all rows are one tile while a
// tile's weights fit in `tileBytes`. A tile's second sweep waits for the
// next tile's first, the last that reaches its rows.
Plane Regressor::operator()(const Plane& y, const Plane& guide, const Plane& guideVar, int patch,
                            float k, int r, int stride) const {
  if (paddedWidth(columns()) == 8) return regress<8>(y, guide, guideVar, patch, k, r, stride);
  return regress<16>(y, guide, guideVar, patch, k, r, stride);
}

template <int W>
Plane Regressor::regress(const Plane& y, const Plane& guide, const Plane& guideVar, int patch,
                         float k, int r, int stride) const {
  static_assert(kMaxColumns <= 16);
  const int w = y.width, h = y.height, side = 2 * r + 1;
  Regression<W> reg(*this, y, r, stride);
  const int tileRows = std::clamp(
      int(tileBytes / (sizeof(float) * size_t(w) * side * side)) - 2 * r, std::min(h, 64), h);
  const int nt = (h + tileRows - 1) / tileRows;
  std::vector<char> centre(stride > 1 ? size_t(w) * h : 0, 0);
  for (int t = 0; t <= nt; ++t) {
    if (t < nt) {
      const int y0 = t * tileRows, y1 = std::min(h, y0 + tileRows);
      WeightRows& wr = scratch.tiles[size_t(t % 2)];
      windowWeights(guide, guideVar, r, patch, k, geometric, std::max(0, y0 - r),
                    std::min(h, y1 + r), wr);
      reg.sweep(
          wr, y0, y1, [&](int px, int py) { return px % stride == 0 && py % stride == 0; }, true);
    }
    if (t >= 1 && stride > 1) {
      const int y0 = (t - 1) * tileRows, y1 = std::min(h, y0 + tileRows);
      for (int py = y0; py < y1; ++py)
        for (int px = 0; px < w; ++px)
          centre[size_t(py) * w + px] =
              !(px % stride == 0 && py % stride == 0) && reg.underweighted(size_t(py) * w + px);
      reg.sweep(
          scratch.tiles[size_t((t - 1) % 2)], y0, y1,
          [&](int px, int py) { return centre[size_t(py) * w + px] != 0; }, false);
    }
  }
  return reg.result();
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
      const float* fp = feat.data() + (size_t(y) * w + x) * nf;
      std::fill(acc.begin(), acc.end(), 0.0);
      double ws = 0;
      for (int qy = std::max(0, y - r); qy <= std::min(h - 1, y + r); ++qy)
        for (int qx = std::max(0, x - r); qx <= std::min(w - 1, x + r); ++qx) {
          const float* fq = feat.data() + (size_t(qy) * w + qx) * nf;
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

// The parameters of one filter() call, checked.
struct Settings {
  int radius, patch, stride, secondPatch, secondRadius, secondStride;
  float ridge, featNoise;
  bool spatial, symmetric, secondPass, geometric;
  int selectBlur;
  double sharpness;
  float kLow, kHigh, kWide, secondScale;
  size_t tileBytes;
  int varRadius;
  float varFeature;
  int featRadius, featPatch;
  float featK;
  int coarse;
  float coarseGain;
};

Settings readSettings(const std::function<double(const char*)>& param) {
  Settings s;
  s.radius = int(param("radius"));
  s.patch = int(param("patch"));
  s.ridge = float(param("ridge"));
  s.featNoise = float(param("feature_noise"));
  s.secondPatch = int(param("second_patch"));
  s.secondRadius = int(param("second_radius"));
  s.secondStride = int(param("second_stride"));
  s.stride = int(param("stride"));
  s.spatial = param("spatial") != 0;
  s.selectBlur = int(param("select_blur"));
  s.sharpness = param("sharpness");
  s.kLow = float(param("k_low"));
  s.kHigh = float(param("k_high"));
  s.kWide = float(param("k_wide"));
  s.secondScale = float(param("second_scale"));
  s.symmetric = param("symmetric") != 0;
  s.geometric = param("geometric") != 0;
  s.secondPass = param("second_pass") != 0;
  const double tileMB = param("tile_mb");
  s.varRadius = int(param("var_radius"));
  s.varFeature = float(param("var_feature"));
  s.featRadius = int(param("feature_radius"));
  s.featPatch = int(param("feature_patch"));
  s.featK = float(param("feature_k"));
  s.coarse = int(param("coarse"));
  s.coarseGain = float(param("coarse_gain"));
  auto within = [](int v, int lo, int hi) { return v >= lo && v <= hi; };
  if (!within(s.radius, 1, 16) || !within(s.patch, 0, 5) || !within(s.secondPatch, 0, 5) ||
      !(s.ridge > 0) || !(s.featNoise >= 0) || !within(s.stride, 1, s.radius) || !(s.kLow > 0) ||
      !(s.kHigh > 0) || !within(s.selectBlur, 0, 16) || !(s.sharpness > 0) ||
      !within(s.varRadius, 0, 16) || !(s.varFeature >= 0) || !(s.kWide >= 0) ||
      !(s.secondScale > 0) || !(tileMB >= 1) || !within(s.secondRadius, 1, 16) ||
      !within(s.secondStride, 1, s.secondRadius) || !within(s.featRadius, 0, 16) ||
      !within(s.featPatch, 0, 5) || !(s.featK > 0) || !within(s.coarse, 0, 4) ||
      !(s.coarseGain > 0 && s.coarseGain <= 1))
    throw Error(
        "nfor: need 1 <= radius <= 16, 0 <= patch, second_patch <= 5, ridge > 0, "
        "feature_noise >= 0, 1 <= stride <= radius, k_low > 0, k_high > 0, 0 <= select_blur <= 16, "
        "sharpness > 0, 0 <= var_radius <= 16, var_feature >= 0, k_wide >= 0, "
        "second_scale > 0, tile_mb >= 1, 1 <= second_radius <= 16, "
        "1 <= second_stride <= second_radius, 0 <= feature_radius <= 16, "
        "0 <= feature_patch <= 5, feature_k > 0, 0 <= coarse <= 4 and 0 < coarse_gain <= 1");
  s.tileBytes = size_t(tileMB * double(1 << 20));
  return s;
}

// A feature's values (prefiltered where its halves are given, sec. 4.1)
// and the variance of its unfiltered mean, where given.
struct StoredFeature {
  Plane values;
  const Plane* variance;
};

std::vector<StoredFeature> gatherFeatures(const ReconstructionFilter& f, const Settings& st) {
  struct Names {
    const char *mean, *a, *b, *var;
  };
  std::vector<StoredFeature> out;
  out.reserve(3);
  for (const Names& ft : {Names{"albedo", "albedoHalfA", "albedoHalfB", "albedoVariance"},
                          Names{"normal", "normalHalfA", "normalHalfB", "normalVariance"},
                          Names{"depth", "depthHalfA", "depthHalfB", "depthVariance"}}) {
    if (!f.hasInput(ft.mean)) continue;
    const Plane* var = f.hasInput(ft.var) ? &f.input(ft.var) : nullptr;
    if (f.hasInput(ft.a) && f.hasInput(ft.b))
      out.push_back({prefilterFeature(f.input(ft.a), f.input(ft.b), var, st.featRadius,
                                      st.featPatch, st.featK),
                     var});
    else
      out.push_back({f.input(ft.mean), var});
  }
  return out;
}

// Features packed per pixel and scaled by their spread over the image, so
// the ridge term weighs every feature alike; their variances alike (those
// of the unfiltered features' means: the prefilter lowers them by an
// unknown factor, which `feature_noise` absorbs).
struct PackedFeatures {
  int nf = 0;
  std::vector<float> values, variance;
};

PackedFeatures packFeatures(const std::vector<StoredFeature>& stored, int w, int h) {
  PackedFeatures pf;
  for (const StoredFeature& st : stored) pf.nf += st.values.channels;
  const int nf = pf.nf;
  pf.values.assign(size_t(w) * h * size_t(nf), 0.0f);
  pf.variance.assign(pf.values.size(), 0.0f);
  int off = 0;
  for (const StoredFeature& st : stored) {
    const Plane& p = st.values;
    for (int c = 0; c < p.channels; ++c) {
      double m = 0, s2 = 0;
      for (int i = 0; i < w * h; ++i) m += p.data[size_t(i) * p.channels + c];
      m /= w * h;
      for (int i = 0; i < w * h; ++i) s2 += std::pow(p.data[size_t(i) * p.channels + c] - m, 2);
      const float scale = float(1 / (std::sqrt(s2 / (w * h)) + 1e-3));
      for (int i = 0; i < w * h; ++i)
        pf.values[size_t(i) * nf + size_t(off + c)] = p.data[size_t(i) * p.channels + c] * scale;
      if (st.variance)
        for (int i = 0; i < w * h; ++i)
          pf.variance[size_t(i) * nf + size_t(off + c)] =
              st.variance->data[size_t(i) * p.channels + c] * scale * scale;
    }
    off += p.channels;
  }
  return pf;
}

// A regression of each half with NL-means weights from the other (yB guides
// yA, yA guides yB; with only one buffer it guides itself): F is their mean,
// E its dual-buffer MSE estimate against the input halves, S the same
// smoothed relative to the colour (what candidates are chosen on), Q the
// estimate reported for choosing between filters.
struct Dual {
  Plane FA, FB, F, E, S, Q;
};

struct DualRegression {
  const Regressor& regress;
  const Plane &A, &B, &halfVar;
  bool full;
  int selectBlur;
  // The candidates are chosen on MSE estimates smoothed relative to this
  // colour squared (relativeBoxBlur; what is reported stays the absolute
  // estimate, smoothed as it is, which tracks the true error better): a
  // bright pixel's estimate (a light's edge pixel, its halves noisy) would
  // swamp its dim neighbours' and hide a candidate's leak into them.
  const Plane& colour;

  Dual operator()(const Plane& yA, const Plane& yB, const Plane& guideVar, int patch, float k,
                  int radius, int stride) const {
    Dual d;
    d.FA = regress(yA, yB, guideVar, patch, k, radius, stride);
    d.FB = full ? regress(yB, yA, guideVar, patch, k, radius, stride) : d.FA;
    d.F = Plane(yA.width, yA.height, 3);
    for (size_t j = 0; j < d.F.data.size(); ++j) d.F.data[j] = 0.5f * (d.FA.data[j] + d.FB.data[j]);
    const Plane mse = dualBufferMSE(d.FA, d.FB, A, B, halfVar);
    d.E = boxBlur(mse, selectBlur);
    d.S = relativeBoxBlur(mse, colour, selectBlur);
    d.Q = dualBufferMSESmoothed(d.FA, d.FB, A, B, halfVar, 3);
    return d;
  }
};

// The first pass's candidates (sec. 4.3), one per NL-means sensitivity.
struct Candidates {
  std::vector<Plane> outs, errs, sels, outsA, outsB, choices;
  void add(Dual d) {
    outs.push_back(std::move(d.F));
    errs.push_back(std::move(d.E));
    sels.push_back(std::move(d.S));
    choices.push_back(std::move(d.Q));
    outsA.push_back(std::move(d.FA));
    outsB.push_back(std::move(d.FB));
  }
};

// Sec. 5.4, the second pass: the first pass's selected halves, now far less
// noisy, guide a new regression. Their squared difference / 4 is the
// variance of their mean; each half is regressed with weights from the
// other, so the dual-buffer MSE estimate still applies to the result. The
// two passes are blended per pixel by their estimated errors, the second
// pass's scaled by `second_scale`. That scale is measured, not derived
// (docs/reconstruction.md): both passes' estimates overstate the error most
// in dark regions (the max(0, .) of a noisy bias term), the first pass's
// more.
void secondPass(const DualRegression& dual, const Settings& st, Candidates& cand,
                const std::vector<Plane>& sel, Plane& out, Plane& error, Plane& choice, Plane& outA,
                Plane& outB) {
  const Plane SA = blendByWeights(cand.outsA, sel), SB = blendByWeights(cand.outsB, sel),
              selError = blendByWeights(cand.sels, sel);
  Plane sVar(SA.width, SA.height, 3);
  for (size_t j = 0; j < SA.data.size(); ++j) {
    const float d = SB.data[j] - SA.data[j];
    sVar.data[j] = std::max(0.25f * d * d, 1e-8f);
  }
  cand.outsA.clear();
  cand.outsB.clear();
  const Dual pass2 =
      dual(SA, SB, boxBlur(sVar, 3), st.secondPatch, 1.0f, st.secondRadius, st.secondStride);
  Plane pass2Sel = pass2.S;
  for (float& v : pass2Sel.data) v *= st.secondScale;
  std::vector<Plane> finals = {out, pass2.F}, finalSels = {selError, pass2Sel},
                     finalErrs = {error, pass2.E};
  std::vector<Plane> finalWeights;
  blendByError(finals, finalSels, finalErrs, 2.0, out, error, &finalWeights);
  choice = blendByWeights({choice, pass2.Q}, finalWeights);
  outA = blendByWeights({SA, pass2.FA}, finalWeights);
  outB = blendByWeights({SB, pass2.FB}, finalWeights);
}

}  // namespace

void NFORFilter::filter(const Plane& color, const Plane& variance, Plane& out,
                        const ProgressCallback& progress) {
  const Settings st = readSettings([this](const char* name) { return param(name); });
  const int w = color.width, h = color.height;
  const PackedFeatures pf = packFeatures(gatherFeatures(*this, st), w, h);
  if (progress && !progress(0.2)) return;
  const bool full = &color == &input("color");
  const Plane& A = full ? input("halfA") : color;
  const Plane& B = full ? input("halfB") : color;
  Plane halfVar = full ? halfVariance(variance) : variance;
  for (float& v : halfVar.data) v = std::max(v, 1e-8f);
  // Bandwidth candidates (sec. 4.3); the variance is smoothed as for
  // nlmeans, but within the features' edges.
  const Plane sv = st.varFeature > 0
                       ? featureGuidedBlur(halfVar, pf.values, pf.nf, st.varRadius, st.varFeature)
                       : boxBlur(halfVar, st.varRadius);
  std::vector<float> ks = {st.kLow, st.kHigh};
  if (st.kWide > 0) ks.push_back(st.kWide);
  const double steps = double(ks.size()) + (st.secondPass ? 1 : 0);
  Regressor::Scratch scratch;
  const std::vector<float> rows = designRows(pf.values, pf.nf, st.spatial, size_t(w) * h);
  const Regressor regress{rows,       pf.variance,  pf.nf,        st.ridge,     st.featNoise,
                          st.spatial, st.symmetric, st.geometric, st.tileBytes, scratch};
  const DualRegression dual{regress, A, B, halfVar, full, st.selectBlur, color};
  Candidates cand;
  for (size_t i = 0; i < ks.size(); ++i) {
    cand.add(dual(A, B, sv, st.patch, ks[i], st.radius, st.stride));
    if (progress && !progress(0.2 + 0.8 * double(i + 1) / steps)) return;
  }
  std::vector<Plane> sel;
  blendByError(cand.outs, cand.sels, cand.errs, st.sharpness, out, blendError_, &sel);
  blendSelection_ = blendByWeights(cand.choices, sel);
  if (!full) return;
  // The output's own halves (each filtered with weights from the other),
  // for the coarse scale's error estimate.
  Plane outA, outB;
  if (st.secondPass)
    secondPass(dual, st, cand, sel, out, blendError_, blendSelection_, outA, outB);
  else if (st.coarse > 0) {
    outA = blendByWeights(cand.outsA, sel);
    outB = blendByWeights(cand.outsB, sel);
  }
  if (st.coarse > 0 && w >= 8 && h >= 8) coarseScale(st.coarse, st.coarseGain, out, outA, outB);
  if (progress) progress(1.0);
}

// The inputs as this filter holds them after commit() (the rest of the
// radiance) go to an nfor of one fewer scale at half the size, with the
// same parameters and the spatial regressors.
void NFORFilter::coarseScale(int scales, float gain, Plane& out, const Plane& outA,
                             const Plane& outB) {
  NFORFilter coarse;
  // The colour and halves go before the firefly clamp: the coarse filter
  // clamps at its own scale, where a cluster of outliers that the fine
  // clamp took for a feature (each of its pixels has bright neighbours) is
  // one outlier among its coarse neighbours.
  std::map<std::string, Plane> inputs;
  for (const auto& [name, p] : allInputs()) {
    const auto u = unclamped().find(name);
    inputs[name] = downsampleInput(name, u != unclamped().end() ? u->second : p);
  }
  for (const auto& [name, p] : inputs) coarse.setInput(name, p);
  for (const ParameterInfo& pi : parameters()) coarse.setParameter(pi.name, param(pi.name));
  coarse.setParameter("coarse", scales - 1);
  coarse.setParameter("fireflies", param("fireflies"));
  // Its windows span twice the fine ones' width in the image, over which a
  // gradient the features do not carry (a wall's falloff from a light) is no
  // longer flat: the screen offsets join the regressors.
  coarse.setParameter("spatial", 1);
  coarse.execute();
  // The fine output's 2x2 means get their own dual-buffer estimate, from
  // its halves and the input halves downsampled alike, smoothed as the
  // coarse filter's reported estimate is: both are then estimates of the
  // same kind, of the same coarse pixels.
  const Plane boxError =
      boxBlur(dualBufferMSE(downsampleMean(outA), downsampleMean(outB),
                            downsampleMean(input("halfA")), downsampleMean(input("halfB")),
                            halfVariance(downsampleInput("variance", input("variance")))),
              coarse.reportBlur());
  Plane error = boxBlur(blendError_, reportBlur());
  const Plane before = error;
  Plane clampError;
  addCoarseScale(coarse.output(), coarse.errorEstimate(), coarse.clampRemoved(), boxError, gain,
                 allInputs(), inputs, out, error, clampError);
  // The estimates keep their own smoothing: each moves by the reported
  // estimate's change, and the reported one by what the coarse clamp took.
  for (size_t i = 0; i < error.data.size(); ++i) {
    const float d = error.data[i] - before.data[i];
    blendError_.data[i] = std::max(0.0f, blendError_.data[i] + d + clampError.data[i]);
    blendSelection_.data[i] = std::max(0.0f, blendSelection_.data[i] + d);
  }
}

// The candidates were chosen on finely resolved estimates (select_blur);
// what is reported is smoothed over the 7 x 7 pixels the other filters'
// estimates cover, which tracks the true error better pixel by pixel
// (docs/reconstruction.md).
int NFORFilter::reportBlur() const {
  return std::max(0, 3 - int(param("select_blur")));
}

}  // namespace kiln
