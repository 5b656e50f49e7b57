// `kiln adapt`: the staged adaptive sampler. Reads a render's EXR, estimates
// each pixel's error and writes the sample map of the next pass, which
// `kiln render --sample-map MAP --accumulate IN` renders.
#include <cstdio>
#include <memory>

#include "pipeline/adaptive_render.h"
#include "reconstruct/filters/filter_io.h"
#include "tools/commands.h"
#include "tools/option_groups.h"

namespace kiln::cli {

namespace {

struct AdaptCommandArgs {
  std::string input, output, errorMap;
  double budget = 0;
  AdaptiveArgs adapt;
};

void runAdapt(const AdaptCommandArgs& a) {
  checkErrorEstimator(a.adapt.settings.estimator);
  if (a.adapt.settings.estimator == "filtered") createFilter(a.adapt.settings.filter);
  checkWritable(a.output);
  if (!a.errorMap.empty()) checkWritable(a.errorMap);
  const Image img = readImage(a.input);
  const PassPlan plan = planNextPass(img, a.budget, a.adapt.settings, a.input);
  for (const auto& w : plan.estimate.warnings)
    std::fprintf(stderr, "kiln: warning: %s: %s\n", a.input.c_str(), w.c_str());
  writeSampleMap(plan.map, a.output);
  if (!a.errorMap.empty()) {
    Image e;
    e.width = img.width;
    e.height = img.height;
    setChannels(e, {"error"}, plan.estimate.error);
    if (!plan.estimate.unseen.empty()) setChannels(e, {"unseen"}, plan.estimate.unseen);
    RenderMetadata md;
    md.strings["adaptiveError"] = plan.map.estimator;
    writeImageEXR(e.data, e.width, e.height, e.channels, a.errorMap, md);
  }
  uint32_t lo = ~0u, hi = 0;
  const std::vector<uint32_t> taken = samplesTaken(img, a.input);
  for (size_t i = 0; i < taken.size(); ++i) {
    lo = std::min(lo, taken[i] + plan.map.samples[i]);
    hi = std::max(hi, taken[i] + plan.map.samples[i]);
  }
  std::printf(
      "kiln adapt: %s: estimated relMSE %.4g (%s); %llu more samples -> %.4g spp average, "
      "%u to %u per pixel -> %s\n",
      a.input.c_str(), meanError(plan.estimate.error), plan.map.estimator.c_str(),
      (unsigned long long)plan.map.total(), a.budget, lo, hi, a.output.c_str());
}

}  // namespace

void addAdaptCommand(CLI::App& app) {
  const auto [cmd, args] = addCommand<AdaptCommandArgs>(
      app, "adapt",
      "Plan the next adaptive pass: estimate each pixel's error in a render's EXR and write a "
      "sample map bringing it to --budget spp on average (render it with kiln render "
      "--sample-map MAP --accumulate IN)");
  addInputAndOutput(cmd, "input", args->input, "A render's EXR (kiln render)", args->output,
                    "Sample map to write (EXR)");
  cmd->add_option("--budget", args->budget, "Average spp the film reaches with this pass")
      ->required()
      ->check(CLI::Range(1.0, double(1 << 24)));
  cmd->add_option("--error-map", args->errorMap,
                  "Also write the per-pixel error estimate (relative MSE) here, as channel "
                  "`error`; with 'filtered' and an emission AOV also `unseen`, the light its "
                  "samples may have missed, which sampling weighs beside it (docs/adaptive.md)");
  addAdaptiveOptions(cmd, args->adapt, true);
  cmd->callback([args] { runAdapt(*args); });
}

}  // namespace kiln::cli
