// The regions a render is judged on beside the whole image, found from the
// reference alone: its brightest pixels (lights, their reflections, sharp
// highlights), its edges, and the rest. Each metric on a region says whether
// a stage lost a feature, which the whole image's error averages away.
#pragma once

#include <string>
#include <vector>

#include "reconstruct/metrics/metrics.h"

namespace kiln {

struct RegionMasks {
  // Reference pixels whose luminance is above the `brightQuantile`
  // quantile (and above zero), dilated by one pixel.
  std::vector<unsigned char> bright;
  // Not bright; the reference's luminance differs from a 4-neighbour's by
  // more than a factor of two (log contrast above ln 2).
  std::vector<unsigned char> edges;
  // Everything else.
  std::vector<unsigned char> rest;
};

inline constexpr double kBrightQuantile = 0.995;  // the brightest 0.5%

RegionMasks regionMasks(const RGBImage& ref, double brightQuantile = kBrightQuantile);

// The luminance x holds over the mask as a fraction of the reference's:
// 1 when the energy is kept, below 1 when a stage removed it.
double keptEnergy(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask);

// The regional metrics by name ("bright-relmse", "bright-energy",
// "edge-relmse", "rest-relmse"), within `mask` too where it is given.
bool isRegionMetric(const std::string& name);
double regionMetric(const std::string& name, const RGBImage& x, const RGBImage& ref,
                    const std::vector<unsigned char>& mask);
std::vector<std::string> regionMetricNames();

}  // namespace kiln
