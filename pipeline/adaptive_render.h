// `kiln render --adaptive`: passes of rendering and sample allocation in one
// process. Each pass boundary goes through the film's EXR representation
// (filmToImage, then filmFromImage), exactly what the staged pipeline
// (`kiln adapt`, then `kiln render --sample-map --accumulate`) does through
// files, so fused and staged runs give the same image bit for bit.
#pragma once

#include <string>
#include <vector>

#include "reconstruct/adaptive/adaptive_plan.h"
#include "render/integrators/renderer.h"

namespace kiln {

// The allocation and estimator settings that `kiln adapt` and
// `kiln render --adaptive` share.
struct AdaptiveArgs {
  AdaptiveSettings settings;
  bool filterGiven = false;
};

struct AdaptivePassInfo {
  double sppBefore = 0, targetSpp = 0, estimatedError = 0, seconds = 0;
};

struct AdaptiveRun {
  std::vector<AdaptivePassInfo> passes;
  PixelErrorEstimate finalEstimate;  // of the finished film
  RenderStats stats;                 // summed over passes
  bool targetMet = false;
};

// Renders into the empty `film` until its average spp reaches `budget`, the
// estimated relMSE falls to `targetError` (0: off), or opt's time limit or
// cancel flag stops it. `sampler` must be built for initialSpp(budget).
AdaptiveRun renderAdaptive(const Scene& scene, const Integrator& integrator, const Sampler& sampler,
                           Film& film, double budget, double targetError, const AdaptiveSettings& s,
                           RenderOptions opt, const std::string& nameForErrors, bool printPasses);

}  // namespace kiln
