// `kiln bench filters`: every filter on a scene's 16-spp renders (seeds 1..N)
// against a reference (benchReference's choice): relMSE as the mean, min and
// max over the seeds, seconds (with the error estimate, and for the output
// alone) and seconds per megapixel as means, and on the reference's
// brightest 0.5% of pixels (dilated; regions.h) the relMSE and the energy
// kept as means. Printed, never asserted. One
// seed misleads: on the Cornell box at 256^2, nfor's relMSE ranged over
// 3.0e-4 to 6.6e-4 across twelve seeds, most of it from the few light
// samples that land in the light's partly covered edge pixels.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "bench/bench.h"
#include "bench/child_process.h"
#include "reconstruct/filters/filter_io.h"
#include "reconstruct/metrics/metrics.h"
#include "reconstruct/metrics/regions.h"
#include "render/core/error.h"
#include "render/core/progress.h"
#include "render/integrators/renderer.h"

namespace kiln::cli {

namespace {
struct Tally {
  double sum = 0, min = 1e300, max = 0, seconds = 0, outputSeconds = 0;
  double bright = 0, kept = 0;  // sums over the seeds
  void add(const RGBImage& x, const RGBImage& ref, const RegionMasks& m) {
    const double e = relMSE(x, ref);
    sum += e;
    min = std::min(min, e);
    max = std::max(max, e);
    bright += relMSE(x, ref, m.bright);
    kept += keptEnergy(x, ref, m.bright);
  }
};
// Open Image Denoise's network on one noisy render, through the anchor's
// PyTorch script (OIDN's own training code and weights; never a dependency of
// Kiln). Returns the denoised colour and sets the seconds the script gives
// for denoising alone (model load excluded), the faster of two runs.
RGBImage runOidn(const BenchFiltersArgs& a, const Image& noisy, double& seconds) {
  namespace fs = std::filesystem;
  fs::create_directories(a.folder);
  const std::string in = (fs::path(a.folder) / "oidn-in.exr").string();
  const std::string out = (fs::path(a.folder) / "oidn-out.exr").string();
  writeImageEXR(noisy.data, noisy.width, noisy.height, noisy.channels, in, RenderMetadata{});
  const std::string script = std::string(KILN_SHARED_DIR) + "/anchors/oidn/oidn_torch.py";
  const ChildRun r =
      runProgram("/usr/bin/python3",
                 {script, in, out, "--weights", a.oidnWeights, "--training", a.oidnTraining,
                  "--threads", std::to_string(a.threads > 0 ? a.threads : 2), "--repeat", "2"});
  fs::remove(in);
  if (r.status != 0) {
    fs::remove(out);
    throw Error("bench filters: " + script + " failed (see ../shared/anchors/oidn/README.md):\n" +
                r.output);
  }
  // The second run's time: the first pays for PyTorch's warm-up.
  seconds = numberAfter(r.output, "fastest", script);
  RGBImage rgb = rgbOf(readImageChannels(out, {"R", "G", "B"}), out);
  fs::remove(out);
  return rgb;
}

}  // namespace

void runBenchFilters(const BenchFiltersArgs& a) {
  const BenchScene measured = loadBenchScene(a);
  const auto& scene = measured.scene;
  const RGBImage& refRGB = measured.reference;
  std::vector<std::string> names = {"input"};
  for (const std::string& f : filterNames())
    if (f != "box") names.push_back(f);
  const bool oidn = !a.oidnTraining.empty() && !a.oidnWeights.empty();
  std::map<std::string, Tally> tally;
  const RegionMasks regions = regionMasks(refRGB);
  Progress progress("bench filters", uint64_t(a.seeds) * names.size(),
                    Progress::stderrIsTerminal());
  for (int seed = 1; seed <= a.seeds; ++seed) {
    const Image noisy = filmToImage(
        renderWith(*scene, scene->integratorType(), a.sampler, a.spp, uint64_t(seed), a.threads),
        {});
    tally["input"].add(rgbOf(noisy, "input"), refRGB, regions);
    progress.advance(1);
    for (size_t i = 1; i < names.size(); ++i) {
      const FilterResult r = runFilter(noisy, names[i], {}, "input");
      Tally& t = tally[names[i]];
      t.add(rgbOf(r.color), refRGB, regions);
      t.seconds += r.seconds;
      t.outputSeconds += r.outputSeconds;
      progress.advance(1);
    }
    if (oidn) {
      double seconds = 0;
      tally["oidn"].add(runOidn(a, noisy, seconds), refRGB, regions);
      tally["oidn"].seconds += seconds;
    }
  }
  progress.finish();
  std::printf("scene %s, %dx%d, %d spp input (%s), seeds 1-%d\n", a.scene.c_str(), scene->width(),
              scene->height(), a.spp, a.sampler.c_str(), a.seeds);
  std::printf("%-10s %12s %10s %10s %13s %11s %10s %10s %12s\n", "filter", "relMSE mean", "min",
              "max", "bright relMSE", "bright kept", "seconds", "output s", "s/Mpixel");
  const double mpix = double(scene->width()) * scene->height() / 1e6, n = a.seeds;
  for (const std::string& f : names) {
    const Tally& t = tally[f];
    std::printf("%-10s %12.4g %10.4g %10.4g %13.4g %11.3f", f.c_str(), t.sum / n, t.min, t.max,
                t.bright / n, t.kept / n);
    if (f == "input")
      std::printf(" %10s %10s %12s\n", "-", "-", "-");
    else
      std::printf(" %10.3f %10.3f %12.3f\n", t.seconds / n, t.outputSeconds / n,
                  t.seconds / n / mpix);
  }
  if (!oidn) {
    std::printf(
        "oidn: not run (give --oidn-training and --oidn-weights: "
        "../shared/anchors/oidn/README.md)\n");
    return;
  }
  const Tally& t = tally["oidn"];
  std::printf("%-10s %12.4g %10.4g %10.4g %13.4g %11.3f %10.3f %10s %12.3f\n", "oidn", t.sum / n,
              t.min, t.max, t.bright / n, t.kept / n, t.seconds / n, "-", t.seconds / n / mpix);
  std::printf(
      "oidn: Open Image Denoise 1.4's network (%s) in PyTorch on colour, albedo and "
      "normals; seconds: its denoising alone\n",
      std::filesystem::path(a.oidnWeights).filename().c_str());
}

}  // namespace kiln::cli
