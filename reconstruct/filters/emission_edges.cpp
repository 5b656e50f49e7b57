#include "reconstruct/filters/emission_edges.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "render/core/math.h"

namespace kiln {

namespace {

double luminanceAt(const Plane& p, size_t i) {
  const float* v = &p.data[i * 3];
  return luminance(Color(v[0], v[1], v[2]));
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
  auto L = [&](size_t i) { return luminanceAt(emission, i); };
  auto V = [&](size_t i) { return std::max(0.0, luminanceAt(variance, i)); };
  std::vector<uint8_t> covered(n), side(n, kNone);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      const double l = L(i);
      covered[i] = l > 0 && V(i) <= kCoveredRelativeVariance * l * l;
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
  // The run's statistics: its length m, the mean variance of the mean v
  // (luminance, and per channel for the error of the smoothed value) and
  // how much of its own value a pixel keeps against the run's mean, the
  // share of the run's spread its noise does not explain (tau^2 / (v +
  // tau^2)). A pixel keeps all (`smoothed` false) off the edge, on runs of
  // fewer than 3 pixels and where no sample varied.
  struct RunStats {
    bool smoothed = false;
    double m = 1, keep = 1;
    std::array<double, 3> v{};
  };
  auto statsOf = [&](int x, int y, std::vector<size_t>& run) {
    RunStats r;
    const size_t i = size_t(y) * w + x;
    if (side[i] == kNone) return r;
    run.assign(1, i);
    forRun(x, y, [&](size_t j) { run.push_back(j); });
    if (run.size() < 3) return r;
    r.m = double(run.size());
    double meanV = 0, meanL = 0;
    for (size_t j : run) {
      meanV += V(j);
      meanL += L(j);
    }
    meanV /= r.m;
    meanL /= r.m;
    if (!(meanV > 0)) return r;
    double spread = 0;
    for (size_t j : run) spread += (L(j) - meanL) * (L(j) - meanL);
    const double tau2 = std::max(0.0, spread / (r.m - 1) - meanV);
    r.smoothed = true;
    r.keep = tau2 / (meanV + tau2);
    for (int c = 0; c < 3; ++c) {
      double v = 0;
      for (size_t j : run) v += std::max(0.0f, variance.data[j * 3 + size_t(c)]);
      r.v[size_t(c)] = v / r.m;
    }
    return r;
  };
  std::vector<double> keep(n, 1.0);
  tbb::parallel_for(0, h, [&](int y) {
    std::vector<size_t> run;
    for (int x = 0; x < w; ++x) keep[size_t(y) * w + x] = statsOf(x, y, run).keep;
  });
  // Each pair of run members exchanges a share of its difference, the same
  // share both ways (the mean of what the two give up, over the whole run's
  // length): the run's energy is kept exactly, and a pixel amid a run of
  // one noise moves to keep * its value + (1 - keep) * the run's mean.
  const double share = 1.0 / (2 * radius + 1);
  SmoothedEmission out{emission, variance};
  tbb::parallel_for(0, h, [&](int y) {
    std::vector<size_t> run;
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
      const RunStats r = statsOf(x, y, run);
      if (!r.smoothed) continue;
      for (int c = 0; c < 3; ++c) {
        const double v = r.v[size_t(c)];
        out.variance.data[i * 3 + size_t(c)] =
            float(r.keep * v + (1 - r.keep) * (1 - r.keep) * v / r.m);
      }
    }
  });
  return out;
}

}  // namespace kiln
