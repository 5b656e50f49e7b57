// Dual-buffer non-local means (Rousselle, Knaus & Zwicker 2012, "Adaptive
// Rendering with Non-Local Means Filtering", sec. 4): the patch distance
//   d^2 = mean over the patch and channels of
//         [(u_p - u_q)^2 - alpha (Var_p + min(Var_p, Var_q))] / [eps + k^2 (Var_p + Var_q)]
// subtracts the expected noise (variance cancellation), weights are
// exp(-max(0, d^2)), and each half buffer is filtered with weights computed on
// the other, so weights and values are independent. Patch sums use separable
// box filters per offset. As the variance falls, any real difference makes d^2
// large and the output tends to the input: consistent.
#pragma once

#include <algorithm>
#include <cmath>

#include "reconstruct/filters/filter.h"
#include "reconstruct/filters/plane_ops.h"

namespace kiln {

class NLMeansFilter final : public ReconstructionFilter {
 public:
  std::string name() const override { return "nlmeans"; }
  std::vector<ParameterInfo> parameters() const override {
    return {{"radius", 7, "search window radius r: (2r+1)^2 candidate pixels"},
            {"patch", 3, "patch radius f: (2f+1)^2 pixels per patch"},
            {"k", 0.45, "sensitivity: larger filters more"},
            {"alpha", 1, "variance cancellation strength"}};
  }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
};

// The NL-means patch distance d^2 of every pixel p to p + (dx, dy), patches of
// radius f (already divided by the patch size and channel count), into `d`;
// `tmp` is scratch of the same size.
// With `geometric` the difference is normalised by k^2 2 sqrt(Var_p Var_q)
// instead of k^2 (Var_p + Var_q) (nfor's regression weights, nfor.h).
void patchDistances(const Plane& guide, const Plane& variance, int dx, int dy, int f, float k,
                    float alpha, std::vector<float>& d, std::vector<float>& tmp,
                    bool geometric = false);

// The weight of a patch distance: exp(-max(0, d)) by the shared polynomial
// exp (expNonPositive: libm's call per weight shows high in perf profiles of
// nfor), and exactly 0 where that would underflow. Written as a product
// with the comparison, not a choice between the two, so that a row's loop
// vectorises (GCC does not if-convert the choice); expNonPositive clamps
// its argument, so it is defined for every d.
inline float nlmeansWeight(float d) {
  return expNonPositive(std::min(0.0f, -d)) * float(d < 87.0f);
}

// Weights from `guide` (with its variance) applied to `values`: the NL-means
// core, shared with the dual-buffer arrangement.
void nlmeansApply(const Plane& guide, const Plane& variance, const Plane& values, Plane& out,
                  int radius, int patch, float k, float alpha, const ProgressCallback& progress);

}  // namespace kiln
