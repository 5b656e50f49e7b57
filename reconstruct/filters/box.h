// The two baselines. `box`: the identity (the unfiltered per-pixel mean).
// `gaussian`: a Gaussian blur of width `sigma` pixels, blended back toward the
// input per pixel by the Wiener-style gain v / (v + d^2) (v the input's
// variance, d the blur's change), so as the variance vanishes with growing spp
// the output tends to the input: consistent.
#pragma once

#include "reconstruct/filters/filter.h"

namespace kiln {

class BoxFilter final : public ReconstructionFilter {
 public:
  std::string name() const override { return "box"; }
  // The unfiltered input: nothing is clamped.
  double defaultFireflies() const override { return 0; }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
};

class GaussianFilter final : public ReconstructionFilter {
 public:
  std::string name() const override { return "gaussian"; }
  std::vector<ParameterInfo> parameters() const override {
    return {{"sigma", 1.5, "standard deviation of the blur, in pixels"}};
  }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
};

}  // namespace kiln
