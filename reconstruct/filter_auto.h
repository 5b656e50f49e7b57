// `auto`: per pixel and channel, a blend of candidate filters (box, bilateral,
// nlmeans, atrous, nfor) weighted by the inverse of each one's own dual-buffer
// error estimate raised to `sharpness`, so that where a filter is estimated to
// do badly (a sub-pixel light, a firefly, a caustic edge) the others, or the
// unfiltered input, take over. In the spirit of Rousselle et al. 2011's
// per-pixel selection by estimated error, made soft to avoid seams. Its error
// estimate is the blend of the candidates' estimates. With nfor among the
// candidates (16 spp, 256 px wide): Cornell 1.19e-3 -> 8.8e-4, veach-mis
// 6.4e-3 -> 5.1e-3, veach-bidir 0.093 -> 0.083, for about 2.5x the time; the
// estimate's correlation with the true error on the Cornell box (128^2)
// 0.78 -> 0.89.
#pragma once

#include "filter.h"

namespace kiln {

class AutoFilter final : public ReconstructionFilter {
 public:
  std::string name() const override { return "auto"; }
  std::vector<ParameterInfo> parameters() const override {
    return {{"sharpness", 2, "weights are error^-sharpness: larger picks the best harder"}};
  }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
  bool ownErrorEstimate(Plane& error) override;
  // Fireflies on by default (k = 3): on veach-bidir at 16 spp (256^2) it takes
  // relMSE from 0.89 to 0.093, and costs 3% on the Cornell box (1.16e-3 -> 1.19e-3).
  double defaultFireflies() const override { return 3; }

 private:
  Plane error_;
};

}  // namespace kiln
