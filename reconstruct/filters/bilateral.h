// Joint (cross) bilateral filtering (Eisemann & Durand 2004; Petschnigg et al.
// 2004), guided by the render's features: a spatial Gaussian times range
// weights on albedo, normal and relative depth, and on colour normalised by the
// centre pixel's variance, exp(-|c_p - c_q|^2 / (2 k^2 Var_p)): a noisy centre
// (a firefly) is averaged freely, a very noisy neighbour (a sub-pixel light)
// cannot bleed into a clean pixel. The
// colour term makes the filter consistent: as the variance vanishes, any real
// difference stops the filter and the output tends to the input.
#pragma once

#include "reconstruct/filters/filter.h"

namespace kiln {

class BilateralFilter final : public ReconstructionFilter {
 public:
  std::string name() const override { return "bilateral"; }
  std::vector<ParameterInfo> parameters() const override {
    return {{"sigma_s", 2, "spatial standard deviation, in pixels (window radius 2 sigma_s)"},
            {"sigma_a", 0.05, "albedo range standard deviation"},
            {"sigma_n", 0.1, "normal range: weight exp(-(1 - n.n') / sigma_n)"},
            {"sigma_z", 0.05, "depth range, relative to the pixel's depth"},
            {"k", 2, "colour range, in standard deviations of the difference"}};
  }
  std::vector<std::string> requiredInputs() const override { return {"color", "variance"}; }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
};

}  // namespace kiln
