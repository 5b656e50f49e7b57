#include "reconstruct/adaptive/error_estimate.h"

#include <algorithm>

#include "reconstruct/filters/filter_io.h"
#include "reconstruct/filters/plane_ops.h"
#include "reconstruct/metrics/metrics.h"
#include "render/core/error.h"
#include "render/core/plugin_table.h"

namespace kiln {

namespace {

// The channels, with NaN, infinite and negative values replaced by 0 and
// counted in `bad` (the filters treat their inputs alike).
Plane need(const Image& img, const std::vector<std::string>& names, const std::string& what,
           const std::string& estimator, const std::string& path, size_t& bad) {
  Plane p;
  if (!planeFromImage(img, names, p))
    throw Error(path, 0,
                "has no " + what + " channels, which the '" + estimator +
                    "' error estimate needs; render it with kiln render");
  bad += zeroInvalidValues(p);
  return p;
}

// Per pixel: the mean over channels of mse / (ref^2 + eps).
Plane relative(const Plane& mse, const Plane& ref) {
  Plane e(mse.width, mse.height, 1);
  for (int y = 0; y < mse.height; ++y)
    for (int x = 0; x < mse.width; ++x) {
      double s = 0;
      for (int c = 0; c < mse.channels; ++c) {
        const double r = ref.at(x, y, c);
        s += std::max(0.0, double(mse.at(x, y, c))) / (r * r + kRelMSEEpsilon);
      }
      e.at(x, y, 0) = float(s / mse.channels);
    }
  return e;
}

}  // namespace

std::vector<std::string> errorEstimatorNames() {
  return {"variance", "halves", "filtered"};
}

void checkErrorEstimator(const std::string& estimator) {
  const auto names = errorEstimatorNames();
  if (std::find(names.begin(), names.end(), estimator) != names.end()) return;
  throw Error("unknown error estimate '" + estimator + "'; choose one of " + joinNames(names));
}

PixelErrorEstimate estimatePixelError(const Image& img, const std::string& estimator,
                                      const std::string& filter,
                                      const std::vector<std::string>& params,
                                      const std::string& path) {
  checkErrorEstimator(estimator);
  PixelErrorEstimate out;
  if (estimator == "filtered") {
    FilterResult r = runFilter(img, filter, params, path, {}, true);
    out.error = relative(r.error, r.color);
    // The emission's error as the filter left it: on a light's edge the
    // smoothed value's, elsewhere its variance of the mean.
    if (!r.emissionError.empty()) out.unseen = relative(boxBlur(r.emissionError, 2), r.color);
    out.filtered = std::move(r.color);
    out.mse = std::move(r.error);
    out.filterSeconds = r.seconds;
    out.warnings = std::move(r.warnings);
    return out;
  }
  size_t bad = 0;
  const Plane color = need(img, {"R", "G", "B"}, "R/G/B", estimator, path, bad);
  const Plane smooth = boxBlur(color, 1);
  auto warnBad = [&] {
    if (bad) out.warnings.push_back(invalidInputWarning(bad));
  };
  if (estimator == "variance") {
    out.error = relative(need(img, {"variance.R", "variance.G", "variance.B"}, "variance.R/G/B",
                              estimator, path, bad),
                         smooth);
    warnBad();
    return out;
  }
  // "halves"
  const Plane a = need(img, {"halfA.R", "halfA.G", "halfA.B"}, "halfA.R/G/B", estimator, path, bad);
  const Plane b = need(img, {"halfB.R", "halfB.G", "halfB.B"}, "halfB.R/G/B", estimator, path, bad);
  warnBad();
  Plane d(a.width, a.height, a.channels);
  for (size_t i = 0; i < d.data.size(); ++i) {
    const double diff = double(a.data[i]) - b.data[i];
    d.data[i] = float(0.25 * diff * diff);
  }
  out.error = relative(boxBlur(d, 1), smooth);
  return out;
}

Plane samplingWeight(const PixelErrorEstimate& e) {
  Plane w = e.error;
  if (!e.unseen.empty())
    for (size_t i = 0; i < w.data.size(); ++i) w.data[i] += e.unseen.data[i];
  return w;
}

double meanError(const Plane& error) {
  double s = 0;
  for (float v : error.data) s += v;
  return error.data.empty() ? 0.0 : s / double(error.data.size());
}

}  // namespace kiln
