// `auto`: per pixel and channel, a blend of candidate filters (box and nfor;
// bilateral, nlmeans and atrous on request) weighted by the inverse of each
// one's own error estimate raised to `sharpness`, so that where nfor is
// estimated to do badly (a sub-pixel light, a firefly, a caustic edge) the
// unfiltered input takes over. In the spirit of Rousselle et al. 2011's
// per-pixel selection by estimated error, made soft to avoid seams. It blends
// on the candidates' selection estimates (the squared bias averaged over 7 x 7
// pixels before it is clamped, filter.h), and reports the same blend of their
// reported estimates.
// Box's selection estimate counts `box_margin` times: the filters'
// estimates overstate their error far more than box's does (the clamped bias
// term's floor), so without a margin box takes weight where nfor is far
// better. How the defaults were chosen: docs/reconstruction.md.
#pragma once

#include "reconstruct/filters/filter.h"

namespace kiln {

class AutoFilter final : public BlendingFilter {
 public:
  std::string name() const override { return "auto"; }
  std::vector<ParameterInfo> parameters() const override {
    return {{"sharpness", 4, "weights are error^-sharpness: larger picks the best harder"},
            {"bilateral", 0, "1: bilateral is a candidate too"},
            {"nlmeans", 0, "1: nlmeans is a candidate too"},
            {"atrous", 0, "1: atrous is a candidate too"},
            {"box_margin", 4,
             "box's selection estimate counts this many times: the filters' estimates "
             "overstate their error far more than box's does"}};
  }

 protected:
  void filter(const Plane& color, const Plane& variance, Plane& out,
              const ProgressCallback& progress) override;
  // nfor's coarse scale, among the candidates, clamps from the colour
  // before auto's clamp.
  bool keepsUnclamped() const override { return true; }
};

}  // namespace kiln
