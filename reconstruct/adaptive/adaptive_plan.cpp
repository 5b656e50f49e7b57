#include "reconstruct/adaptive/adaptive_plan.h"

#include <cmath>
#include <numeric>

#include "render/core/error.h"

namespace kiln {

std::vector<uint32_t> samplesTaken(const Image& img, const std::string& path) {
  const int spp = img.channel("spp");
  if (spp < 0)
    throw Error(path, 0, "has no 'spp' channel; adaptive sampling needs each pixel's count");
  const int rejected = img.channel("sppRejected");
  std::vector<uint32_t> n(size_t(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double v = double(img.at(x, y, spp)) + (rejected >= 0 ? img.at(x, y, rejected) : 0.f);
      if (!(v >= 0 && v <= double(1 << 24)) || v != std::floor(v))
        throw Error(path, 0,
                    "pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                        ") has a sample count of " + std::to_string(v) + "; the file is corrupt");
      n[size_t(y) * img.width + x] = uint32_t(v);
    }
  return n;
}

PassPlan planNextPass(const Image& img, double targetSpp, const AdaptiveSettings& s,
                      const std::string& path) {
  PassPlan plan;
  const std::vector<uint32_t> taken = samplesTaken(img, path);
  plan.estimate = estimatePixelError(img, s.estimator, s.filter, s.filterParams, path);
  plan.map.width = img.width;
  plan.map.height = img.height;
  plan.map.samples = allocateSamples(samplingWeight(plan.estimate), taken, targetSpp, s.allocation);
  plan.map.filmSamples = std::accumulate(taken.begin(), taken.end(), uint64_t(0));
  plan.map.budget = targetSpp;
  plan.map.estimator = s.estimator == "filtered" ? "filtered:" + s.filter : s.estimator;
  return plan;
}

int initialSpp(double budget) {
  const int b = int(std::floor(budget));
  return std::max(1, std::min(b, std::max(2, b / 2)));
}

std::vector<double> passTargets(double budget) {
  std::vector<double> t;
  for (double s = 2.0 * initialSpp(budget); s < budget; s *= 2) t.push_back(s);
  if (budget > initialSpp(budget)) t.push_back(budget);
  return t;
}

}  // namespace kiln
