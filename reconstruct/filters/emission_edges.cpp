#include "reconstruct/filters/emission_edges.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace kiln {

namespace {

double luminance(const float* v) {
  return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
}

// A pixel every sample of which saw the same emission: its variance of the
// mean is zero up to the rounding of the film's sums (a relative 1e-7).
constexpr double kCoveredRelativeVariance = 1e-6;

// Which side of a pixel its one fully covered 4-neighbour is on; kNone for
// none or more than one (a corner, a gap between two lights).
enum Side : uint8_t { kNone, kAbove, kBelow, kLeft, kRight };
constexpr std::array<std::array<int, 2>, 5> kOffset = {{{0, 0}, {0, -1}, {0, 1}, {-1, 0}, {1, 0}}};

}  // namespace

SmoothedEmission smoothEmissionEdges(const Plane& emission, const Plane& variance, int radius) {
  if (emission.channels != 3 || variance.channels != 3 || !emission.sameSize(variance))
    throw std::invalid_argument("smoothEmissionEdges: two 3-channel planes of one size");
  const int w = emission.width, h = emission.height;
  const size_t n = size_t(w) * h;
  std::vector<double> L(n), V(n);
  std::vector<uint8_t> covered(n), side(n, kNone);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      L[i] = luminance(emission.px(x, y));
      V[i] = std::max(0.0, luminance(variance.px(x, y)));
      covered[i] = L[i] > 0 && V[i] <= kCoveredRelativeVariance * L[i] * L[i];
    }
  });
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (covered[i]) continue;
      int found = 0;
      uint8_t s = kNone;
      for (uint8_t k = kAbove; k <= kRight; ++k) {
        const int nx = x + kOffset[k][0], ny = y + kOffset[k][1];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || !covered[size_t(ny) * w + nx]) continue;
        ++found;
        s = k;
      }
      side[i] = found == 1 ? s : uint8_t(kNone);
    }
  });
  // Each edge pixel's run: the pixels along the edge, up to `radius` either
  // side, unbroken, beside the light on the same side. Membership is
  // symmetric (j in i's run exactly when i is in j's).
  auto forRun = [&](int x, int y, auto&& visit) {
    const uint8_t s = side[size_t(y) * w + x];
    // The run goes along the edge: across the direction to the light.
    const int tx = kOffset[s][0] == 0 ? 1 : 0, ty = 1 - tx;
    for (int dir = -1; dir <= 1; dir += 2)
      for (int k = 1; k <= radius; ++k) {
        const int nx = x + dir * k * tx, ny = y + dir * k * ty;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) break;
        const size_t j = size_t(ny) * w + nx;
        if (side[j] != s) break;
        visit(j);
      }
  };
  // How much of its own value a pixel keeps against its run's mean: the
  // share of the run's spread its noise does not explain. 1 (kept) off the
  // edge, on runs of fewer than 3 pixels and where no sample varied.
  std::vector<double> keep(n, 1.0);
  // The run's per-channel variance of the mean and its length, for the
  // error of the smoothed value.
  std::vector<std::array<double, 3>> pooled(n);
  std::vector<int> members(n, 0);
  tbb::parallel_for(0, h, [&](int y) {
    std::vector<size_t> run;
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (side[i] == kNone) continue;
      run.assign(1, i);
      forRun(x, y, [&](size_t j) { run.push_back(j); });
      if (run.size() < 3) continue;
      const double m = double(run.size());
      double meanV = 0, meanL = 0;
      for (size_t j : run) {
        meanV += V[j];
        meanL += L[j];
      }
      meanV /= m;
      meanL /= m;
      if (!(meanV > 0)) continue;
      double spread = 0;
      for (size_t j : run) spread += (L[j] - meanL) * (L[j] - meanL);
      const double tau2 = std::max(0.0, spread / (m - 1) - meanV);
      keep[i] = tau2 / (meanV + tau2);
      members[i] = int(run.size());
      for (int c = 0; c < 3; ++c) {
        double v = 0;
        for (size_t j : run) v += std::max(0.0f, variance.data[j * 3 + size_t(c)]);
        pooled[i][size_t(c)] = v / m;
      }
    }
  });
  // Each pair of run members exchanges a share of its difference, the same
  // share both ways (the mean of what the two give up, over the whole run's
  // length): the run's energy is kept exactly, and a pixel amid a run of
  // one noise moves to keep * its value + (1 - keep) * the run's mean.
  const double share = 1.0 / (2 * radius + 1);
  SmoothedEmission out{emission, variance};
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (side[i] == kNone) continue;
      double moved[3] = {0, 0, 0};
      forRun(x, y, [&](size_t j) {
        const double give = share * (1 - 0.5 * (keep[i] + keep[j]));
        for (int c = 0; c < 3; ++c)
          moved[c] += give * (double(emission.data[j * 3 + size_t(c)]) -
                              double(emission.data[i * 3 + size_t(c)]));
      });
      for (int c = 0; c < 3; ++c)
        out.emission.data[i * 3 + size_t(c)] =
            float(std::max(0.0, double(emission.data[i * 3 + size_t(c)]) + moved[c]));
      // The shrunk value's expected squared error where the run's spread
      // is its noise plus tau^2: keep * v (the shrinkage's Bayes risk) plus
      // the run mean's own variance in the part taken from it. A pixel no
      // sample hit thus reports its run's noise, not its own zero.
      if (members[i] == 0) continue;
      const double k = keep[i], m = members[i];
      for (int c = 0; c < 3; ++c) {
        const double v = pooled[i][size_t(c)];
        out.variance.data[i * 3 + size_t(c)] = float(k * v + (1 - k) * (1 - k) * v / m);
      }
    }
  });
  return out;
}

}  // namespace kiln
