// `auto`: per pixel and channel, a blend of candidate filters (box, bilateral,
// nlmeans, atrous, nfor) weighted by the inverse of each one's own dual-buffer
// error estimate raised to `sharpness`, so that where a filter is estimated to
// do badly (a sub-pixel light, a firefly, a caustic edge) the others, or the
// unfiltered input, take over. In the spirit of Rousselle et al. 2011's
// per-pixel selection by estimated error, made soft to avoid seams. It blends
// on the candidates' selection estimates (the squared bias averaged over 7 x 7
// pixels before it is clamped, filter.h), and reports the same blend of their
// reported estimates. With nfor among the candidates (16 spp, 256 px wide):
// Cornell 1.19e-3 -> 8.8e-4, veach-mis 6.4e-3 -> 5.1e-3, veach-bidir 0.093 ->
// 0.083, for about 2.5x the time; the estimate's correlation with the true
// error on the Cornell box (128^2) 0.78 -> 0.89. Blending on the selection
// estimates, with sharpness 2 -> 1 (seeds 1 and 2; the Cornell box against
// our 16384-spp render): Cornell 8.36e-4 and 9.06e-4 -> 6.42e-4 and 6.72e-4,
// veach-mis 5.08e-3 and 5.11e-3 -> 4.38e-3 and 4.88e-3, veach-bidir 0.083
// and 0.084 -> 0.037 and 0.042. The clamped per-pixel estimates had made
// nfor look some 20 times worse than it is in dim regions.
#pragma once

#include "filter.h"

namespace kiln {

class AutoFilter final : public ReconstructionFilter {
 public:
  std::string name() const override { return "auto"; }
  std::vector<ParameterInfo> parameters() const override {
    return {{"sharpness", 1, "weights are error^-sharpness: larger picks the best harder"}};
  }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
  bool ownErrorEstimate(Plane& error, Plane& selection) override;
  // Fireflies on by default (k = 3): on veach-bidir at 16 spp (256^2) it takes
  // relMSE from 0.89 to 0.093, and costs 3% on the Cornell box (1.16e-3 -> 1.19e-3).
  double defaultFireflies() const override { return 3; }

 private:
  Plane error_, choice_;
};

}  // namespace kiln
