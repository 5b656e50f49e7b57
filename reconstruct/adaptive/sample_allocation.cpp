#include "reconstruct/adaptive/sample_allocation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "render/core/error.h"

namespace kiln {

uint32_t minimumSpp(double targetSpp, double minFraction) {
  const double t = std::max(targetSpp, 0.0);
  return uint32_t(std::max(std::ceil(std::sqrt(t)), std::floor(minFraction * t)));
}

namespace {

// Every pixel of a tile takes the tile's 95th-percentile error: a pixel whose
// few samples happened to agree is judged by its neighbours.
void poolTiles(Plane& e, int t) {
  std::vector<float> v;
  for (int ty = 0; ty < e.height; ty += t)
    for (int tx = 0; tx < e.width; tx += t) {
      v.clear();
      for (int y = ty; y < std::min(e.height, ty + t); ++y)
        for (int x = tx; x < std::min(e.width, tx + t); ++x) v.push_back(e.at(x, y, 0));
      const size_t k = std::min(v.size() - 1, size_t(0.95 * double(v.size())));
      std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
      for (int y = ty; y < std::min(e.height, ty + t); ++y)
        for (int x = tx; x < std::min(e.width, tx + t); ++x) e.at(x, y, 0) = v[k];
    }
}

}  // namespace

Plane prepareErrorMap(const Plane& error, const AllocationOptions& opt) {
  if (error.channels != 1) throw Error("the error map must have one channel");
  Plane e = error;
  for (float& v : e.data)
    if (!std::isfinite(v) || v < 0) v = 0;
  if (opt.clampQuantile < 1 && !e.data.empty()) {
    std::vector<float> sorted(e.data.begin(), e.data.end());
    const size_t k = std::min(sorted.size() - 1, size_t(opt.clampQuantile * double(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
    const float cap = sorted[k];
    for (float& v : e.data) v = std::min(v, cap);
  }
  if (opt.pool > 1) poolTiles(e, opt.pool);
  cv::Mat m(e.height, e.width, CV_32F, e.data.data());
  if (opt.smooth > 0) {
    cv::Mat out;
    const int size = 2 * opt.smooth + 1;
    cv::blur(m, out, cv::Size(size, size), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    out.copyTo(m);
    // OpenCV's running sums can leave tiny negative values.
    for (float& v : e.data) v = std::max(v, 0.f);
  }
  if (opt.dilate > 0) {
    const int size = 2 * opt.dilate + 1;
    cv::Mat out;
    cv::dilate(m, out, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(size, size)),
               cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    out.copyTo(m);
  }
  return e;
}

Plane missedEventPrior(const Plane& error, const std::vector<uint32_t>& current, int radius) {
  Plane out = error;
  const int W = error.width, H = error.height;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      if (error.at(x, y, 0) != 0.f) continue;
      const double ni = std::max<uint32_t>(current[size_t(y) * W + x], 1);
      double prior = 0;
      for (int yy = std::max(0, y - radius); yy <= std::min(H - 1, y + radius); ++yy)
        for (int xx = std::max(0, x - radius); xx <= std::min(W - 1, x + radius); ++xx) {
          const double e = error.at(xx, yy, 0);
          if (!std::isfinite(e) || e <= 0) continue;
          const double nj = std::max<uint32_t>(current[size_t(yy) * W + xx], 1);
          prior = std::max(prior, 3.0 * e * (nj / ni) * (nj / ni));
        }
      out.at(x, y, 0) = float(prior);
    }
  return out;
}

namespace {

void checkAllocation(const Plane& error, const std::vector<uint32_t>& current, double targetSpp,
                     const AllocationOptions& opt) {
  const size_t P = size_t(error.width) * error.height;
  if (error.channels != 1 || current.size() != P)
    throw Error("the error map (" + std::to_string(error.width) + "x" +
                std::to_string(error.height) + ") and the film (" + std::to_string(current.size()) +
                " pixels) differ in size");
  if (!(opt.maxFactor >= 1)) throw Error("the per-pixel maximum factor must be at least 1");
  if (!(opt.minFraction >= 0 && opt.minFraction <= 1))
    throw Error("the per-pixel minimum fraction must be in [0, 1]");
  if (!(targetSpp > 0) || !std::isfinite(targetSpp))
    throw Error("the sample budget must be a positive number of samples per pixel");
}

// Each pixel's weight (its share of the samples grows with it) and the
// bounds on its total count: at least what it has and the minimum, at most
// the maximum factor times the budget.
struct PixelBounds {
  std::vector<double> weight, lo, hi;
  // The pixels' totals at scale s: each weight times s, within its bounds.
  double total(double s) const {
    double t = 0;
    for (size_t i = 0; i < weight.size(); ++i) t += std::clamp(s * weight[i], lo[i], hi[i]);
    return t;
  }
};

PixelBounds pixelBounds(const Plane& error, const std::vector<uint32_t>& current, double targetSpp,
                        uint64_t target, uint64_t have, const AllocationOptions& opt) {
  const size_t P = current.size();
  // The minimum, lowered until the budget can afford it.
  uint64_t m = minimumSpp(targetSpp, opt.minFraction);
  auto floorTotal = [&](uint64_t mm) {
    uint64_t t = 0;
    for (uint32_t c : current) t += std::max<uint64_t>(c, mm);
    return t;
  };
  while (m > 0 && floorTotal(m) > target) --m;
  const double hiCap = std::ceil(opt.maxFactor * targetSpp);
  const double growth =
      opt.maxGrowth > 0 && have > 0 ? std::max(opt.maxGrowth, double(target) / double(have)) : 0;
  const Plane e = prepareErrorMap(
      opt.missedPrior ? missedEventPrior(error, current, std::max(1, opt.smooth)) : error, opt);
  PixelBounds b{std::vector<double>(P), std::vector<double>(P), std::vector<double>(P)};
  double wmax = 0;
  for (size_t i = 0; i < P; ++i) {
    const double n = std::max<uint32_t>(current[i], 1);
    b.weight[i] = std::sqrt(std::max(0.0, double(e.data[i])) * n);
    wmax = std::max(wmax, b.weight[i]);
    b.lo[i] = double(std::max<uint64_t>(current[i], m));
    b.hi[i] = std::max(b.lo[i], growth > 0 ? std::min(hiCap, std::ceil(growth * n)) : hiCap);
  }
  // Pixels with no estimated error still share what is left, a little.
  const double floorWeight = wmax > 0 ? 1e-6 * wmax : 1.0;
  for (double& w : b.weight) w = std::max(w, floorWeight);
  return b;
}

// The smallest scale (by bisection) whose totals reach the target: they
// rise from sum(lo) <= target to sum(hi) >= target (maxFactor >= 1).
double scaleForTarget(const PixelBounds& b, uint64_t target) {
  double sLo = 0, sHi = 1;
  while (b.total(sHi) < double(target)) sHi *= 2;
  for (int it = 0; it < 200 && sHi > sLo; ++it) {
    const double mid = 0.5 * (sLo + sHi);
    if (mid <= sLo || mid >= sHi) break;
    (b.total(mid) < double(target) ? sLo : sHi) = mid;
  }
  return sHi;
}

// Whole samples from the totals at scale s: each pixel's floor, then the
// rest of the target one each to the largest fractional parts.
std::vector<uint32_t> roundToTarget(const PixelBounds& b, double s,
                                    const std::vector<uint32_t>& current, uint64_t target) {
  const size_t P = current.size();
  std::vector<uint32_t> add(P, 0);
  std::vector<double> t(P);
  uint64_t assigned = 0;
  for (size_t i = 0; i < P; ++i) {
    t[i] = std::clamp(s * b.weight[i], b.lo[i], b.hi[i]);
    const uint64_t f = uint64_t(std::floor(t[i]));
    add[i] = uint32_t(f - current[i]);
    assigned += f;
  }
  if (assigned > target) throw Error("sample allocation overshot its budget (internal error)");
  uint64_t rest = target - assigned;
  if (rest == 0) return add;
  std::vector<uint32_t> order(P);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) {
    return t[x] - std::floor(t[x]) > t[y] - std::floor(t[y]);
  });
  for (size_t j = 0; j < P && rest > 0; ++j) {
    const uint32_t i = order[j];
    if (double(current[i] + add[i]) + 1 > b.hi[i]) continue;
    ++add[i];
    --rest;
  }
  // Only when every pixel sits at its maximum: spread what is left evenly.
  for (size_t i = 0; rest > 0; i = (i + 1) % P, --rest) ++add[i];
  return add;
}

}  // namespace

std::vector<uint32_t> allocateSamples(const Plane& error, const std::vector<uint32_t>& current,
                                      double targetSpp, const AllocationOptions& opt) {
  checkAllocation(error, current, targetSpp, opt);
  const size_t P = current.size();
  const uint64_t target = uint64_t(std::llround(targetSpp * double(P)));
  const uint64_t have = std::accumulate(current.begin(), current.end(), uint64_t(0));
  if (have >= target || P == 0) return std::vector<uint32_t>(P, 0);
  const PixelBounds b = pixelBounds(error, current, targetSpp, target, have, opt);
  return roundToTarget(b, scaleForTarget(b, target), current, target);
}

}  // namespace kiln
