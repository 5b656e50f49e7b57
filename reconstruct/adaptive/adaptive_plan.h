// One step of adaptive sampling on a film image alone (so it runs in
// `kiln adapt` on a file as well as inside `kiln render --adaptive`): estimate
// each pixel's error, then allocate the next pass's samples.
#pragma once

#include <string>
#include <vector>

#include "reconstruct/adaptive/error_estimate.h"
#include "reconstruct/adaptive/sample_allocation.h"
#include "render/film/sample_map.h"
#include "render/io/image_io.h"

namespace kiln {

struct AdaptiveSettings {
  std::string estimator = "filtered";  // see error_estimate.h
  std::string filter = "auto";         // the filter whose error "filtered" reads
  std::vector<std::string> filterParams;
  AllocationOptions allocation;
};

// The samples each pixel of a film image has taken (spp + sppRejected).
std::vector<uint32_t> samplesTaken(const Image& img, const std::string& nameForErrors);

struct PassPlan {
  SampleMap map;
  PixelErrorEstimate estimate;  // of the image before the pass
};

// The map that brings `img` to an average of `targetSpp`.
PassPlan planNextPass(const Image& img, double targetSpp, const AdaptiveSettings& s,
                      const std::string& nameForErrors);

// The pass schedule of `kiln render --adaptive --budget B`: a uniform first
// pass of initialSpp(B) = max(2, B/2) samples (a smaller first pass leaves the
// error estimate too noisy to allocate by), then passes whose average spp
// doubles up to B.
int initialSpp(double budget);
std::vector<double> passTargets(double budget);

}  // namespace kiln
