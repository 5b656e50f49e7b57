// `kiln bench consistency`: whether each filter tends to its input as the
// samples grow (issue 22's contract: biased but consistent). The scene is
// rendered at every --spp (default 16 to 1024, doubling) with one seed; each
// filter's output is compared with its own input, on the whole image and on
// the brightest 0.5% of the highest-spp input's pixels (dilated; regions.h),
// with the energy the filter keeps there. A consistent filter's distance
// shrinks at every doubling; the verdict names the first budget at which it
// did not. Printed, never asserted.
#include <cstdio>
#include <string>
#include <vector>

#include "bench/bench.h"
#include "reconstruct/filters/filter_io.h"
#include "reconstruct/metrics/regions.h"
#include "render/core/error.h"
#include "render/core/progress.h"
#include "render/integrators/renderer.h"

namespace kiln::cli {

namespace {

struct Row {
  double whole, bright, kept;
};

// The first budget whose distance did not shrink, or 0.
int firstGrowth(const std::vector<Row>& rows, const std::vector<int>& spps, bool bright) {
  for (size_t i = 1; i < rows.size(); ++i)
    if ((bright ? rows[i].bright >= rows[i - 1].bright : rows[i].whole >= rows[i - 1].whole))
      return spps[i];
  return 0;
}

std::string verdict(int growth) {
  return growth ? "grew at " + std::to_string(growth) + " spp" : "shrinks at every doubling";
}

}  // namespace

void runBenchConsistency(const BenchConsistencyArgs& a) {
  for (size_t i = 1; i < a.spps.size(); ++i)
    if (a.spps[i] <= a.spps[i - 1]) throw Error("--spp: give the budgets in ascending order");
  SceneOverrides ov;
  ov.defines = parseDefines(a.defines);
  ov.rfilter = "box";
  const auto scene = Scene::load(a.scene, ov);
  std::vector<std::string> filters;
  for (const std::string& f : filterNames())
    if (f != "box") filters.push_back(f);
  Progress progress("bench consistency", a.spps.size() * (1 + filters.size()),
                    Progress::stderrIsTerminal());
  std::vector<Image> inputs;
  std::vector<RGBImage> inputRGB;
  for (int spp : a.spps) {
    inputs.push_back(filmToImage(
        renderWith(*scene, scene->integratorType(), "independent", spp, a.seed, a.threads), {}));
    inputRGB.push_back(rgbOf(inputs.back(), a.scene));
    progress.advance(1);
  }
  const std::vector<unsigned char> bright = regionMasks(inputRGB.back()).bright;
  std::printf("scene %s, %dx%d, seed %llu; each filter against its own input\n", a.scene.c_str(),
              scene->width(), scene->height(), static_cast<unsigned long long>(a.seed));
  std::printf("%-10s %6s %12s %14s %12s\n", "filter", "spp", "distance", "bright dist.",
              "bright kept");
  for (const std::string& f : filters) {
    std::vector<Row> rows;
    for (size_t i = 0; i < a.spps.size(); ++i) {
      const RGBImage& in = inputRGB[i];
      const RGBImage out = rgbOf(runFilter(inputs[i], f, {}, a.scene).color);
      rows.push_back({relMSE(out, in), relMSE(out, in, bright), keptEnergy(out, in, bright)});
      std::printf("%-10s %6d %12.4g %14.4g %12.4f\n", f.c_str(), a.spps[i], rows.back().whole,
                  rows.back().bright, rows.back().kept);
      progress.advance(1);
    }
    std::printf("%-10s whole image: %s; bright pixels: %s\n", f.c_str(),
                verdict(firstGrowth(rows, a.spps, false)).c_str(),
                verdict(firstGrowth(rows, a.spps, true)).c_str());
  }
  progress.finish();
}

}  // namespace kiln::cli
