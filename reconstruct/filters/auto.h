// `auto`: per pixel and channel, a blend of candidate filters (box and nfor;
// bilateral, nlmeans and atrous on request) weighted by the inverse of each
// one's own error estimate raised to `sharpness`, so that where nfor is
// estimated to do badly (a sub-pixel light, a firefly, a caustic edge) the
// unfiltered input takes over. In the spirit of Rousselle et al. 2011's
// per-pixel selection by estimated error, made soft to avoid seams. It blends
// on the candidates' selection estimates (the squared bias averaged over 7 x 7
// pixels before it is clamped, filter.h), and reports the same blend of their
// reported estimates.
// Measured at 16 spp, 256 px wide, seeds 1 and 2 (the Cornell box against
// our 16384-spp render):
//  - On the reported estimates, clamped per pixel, all five candidates at
//    sharpness 2 gave Cornell 8.36e-4 and 9.06e-4, veach-mis 5.08e-3 and
//    5.11e-3, veach-bidir 0.083 and 0.084. The clamp had made nfor look some
//    20 times worse than it is in dim regions.
//  - On the selection estimates at sharpness 1: 6.42e-4 and 6.72e-4, 4.38e-3
//    and 4.88e-3, 0.037 and 0.042.
//  - With box and nfor alone, sharpness 4 and fireflies 5: 3.48e-4 and
//    3.77e-4, 4.54e-3 and 5.50e-3, 0.0191 and 0.0193, in two thirds of the
//    time. nfor alone gives 3.35e-4 and 3.60e-4, 4.75e-3 and 5.77e-3, 0.0190
//    and 0.0193. The other filters' errors are several times nfor's, and a
//    soft blend mixed them in; sharpness 2, 4 and 8 with box and nfor gave
//    the Cornell box 3.95e-4, 3.67e-4 and 3.63e-4 (fireflies 3).
//  - box's selection estimate counts `box_margin` (4) times. The estimates
//    are not equally far off: on the Cornell box (16 spp, seeds 1-6, away
//    from the light's rows 17-26) nfor's averages 12-36 times its true MSE
//    (the clamped bias term's floor) and box's 1.7-2.1 times, so box took
//    weight where nfor is far better (in the row below the light box's
//    estimate is a tenth of its true error). Over seeds 1-6 of the Cornell
//    box, 7-12 of it, and 1-4 of veach-mis and veach-bidir, margin 1 -> 4
//    (with nfor's ridge 3e-3 of then):
//    3.70e-4 -> 3.40e-4, 4.51e-4 -> 4.19e-4 (nfor alone: 3.40e-4, 4.19e-4),
//    4.12e-3 -> 4.25e-3 (nfor 4.56e-3), 0.0180 -> 0.0177 (nfor 0.0177);
//    2, 3, 6 and 10 gave the Cornell box 3.44e-4, 3.41e-4, 3.40e-4, 3.40e-4
//    and veach-mis 4.20e-3, 4.23e-3, 4.26e-3, 4.29e-3.
#pragma once

#include "reconstruct/filters/filter.h"

namespace kiln {

class AutoFilter final : public ReconstructionFilter {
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
  bool ownErrorEstimate(Plane& error, Plane& selection) override;
  // Fireflies on by default: with all five candidates, k = 3 took veach-bidir
  // at 16 spp (256^2) from 0.89 to 0.093 and cost the Cornell box 3%
  // (1.16e-3 -> 1.19e-3). With box and nfor, k = 5 (nfor's own) against 3:
  // Cornell 3.67e-4 and 3.82e-4 -> 3.48e-4 and 3.77e-4, veach-bidir 0.0235
  // and 0.0237 -> 0.0191 and 0.0193, veach-mis 4.49e-3 and 5.41e-3 ->
  // 4.54e-3 and 5.50e-3.
  double defaultFireflies() const override { return 5; }

 private:
  Plane error_, choice_;
};

}  // namespace kiln
