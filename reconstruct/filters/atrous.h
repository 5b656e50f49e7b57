// Edge-avoiding A-Trous wavelet filtering (Dammertz et al. 2010, "Edge-Avoiding
// A-Trous Wavelet Transform for fast Global Illumination Filtering", sec. 3),
// with the luminance edge-stopping function scaled by the per-pixel standard
// deviation, and the variance carried through the iterations, as SVGF does
// (Schied et al. 2017, sec. 4.2-4.3). Each level applies the 5x5 B3-spline
// kernel with holes 2^i; weights are stopped by luminance, normal, depth and
// albedo. As the variance falls the luminance weight of any real difference
// falls to zero, so the output tends to the input: consistent.
#pragma once

#include "reconstruct/filters/filter.h"

namespace kiln {

class AtrousFilter final : public ReconstructionFilter {
 public:
  std::string name() const override { return "atrous"; }
  std::vector<ParameterInfo> parameters() const override {
    return {{"levels", 5, "wavelet levels (kernel footprint 2^levels * 4 + 1 pixels)"},
            {"sigma_l", 4, "luminance edge stop, in standard deviations"},
            {"sigma_n", 128, "normal edge stop: weight max(0, n.n')^sigma_n"},
            {"sigma_z", 1, "depth edge stop, relative to the local depth gradient"},
            {"sigma_a", 0.1, "albedo edge stop: weight exp(-|a - a'|^2 / sigma_a^2)"}};
  }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
};

}  // namespace kiln
