// A coarser scale for a filter's residual low-frequency noise. A regression
// over a 9x9 window leaves noise at wavelengths longer than its window:
// blotches over whole walls. The same filter run on the image downsampled by
// two sees those blotches at half their size and removes them; its output
// replaces the fine output's low frequencies where its error estimate says
// it is better (the multi-scale reconstruction of Vogels et al. 2018, with
// the weight from error estimates instead of a network).
#pragma once

#include <map>
#include <string>

#include "reconstruct/filters/plane.h"

namespace kiln {

// A plane downsampled by two (2x2 boxes; an odd last row or column is
// dropped): its means averaged.
Plane downsampleMean(const Plane& p);
// The filter input called `name` downsampled so: means averaged, variances
// of the mean summed and divided by 16, sample counts summed.
Plane downsampleInput(const std::string& name, const Plane& p);

// The fine output's low frequencies moved toward the coarse output's. Per
// coarse pixel c the change is g (C_c - D_c), D the fine output's 2x2 mean
// and g the `gain`. Its default, 4/5, is the inverse-variance weight of two
// unbiased estimates of the same mean of which one has a quarter of the
// other's variance: what a 2x2 box does to the input's variance, with both
// filters averaging alike windows of their own pixels. The error estimates
// cannot choose g themselves (at low sample counts they overstate both
// scales' errors many times over, docs/reconstruction.md); bias is kept out
// instead by likeness. Each fine pixel takes its four nearest coarse
// pixels' changes with bilinear weights times their likeness (features,
// the fine pixel's colour against D, and C against D beyond D's estimated
// error, so that a coarse value far from the fine mean, a highlight's blur
// onto the dark beside it, is not taken), and the sum is not renormalised:
// a fine pixel unlike every coarse pixel near it (a dark pixel beside a
// light) keeps its own value.
//
// The error estimate moves by the same weights: toward the mix
// (1 - g) e_D + g e_C where that is lower, never up (e_D = boxError, the
// estimate of D itself, for the mean of the fine pixels' estimates would
// count their independent errors four times over; e_C the coarse filter's
// estimate less its clamp's removed values squared): the coarse estimate
// overstates its error more than the fine one does, and g does not rest on
// them. `clampError` is set to what the coarse clamp took (`coarseRemoved`,
// may be empty), squared, times g and the same weights: the caller adds it
// to the reported estimate, which must still see it, and not to the
// estimate candidates are chosen by, beside which an unclamped candidate
// (auto's box) would win wherever the clamp acted and pass the fireflies
// through. `features` are the fine inputs (albedo, normal and depth are
// read; any may be absent), `coarseFeatures` theirs downsampled.
inline constexpr double kCoarseGain = 0.8;
void addCoarseScale(const Plane& coarseOut, const Plane& coarseError, const Plane& coarseRemoved,
                    const Plane& boxError, float gain, const std::map<std::string, Plane>& features,
                    const std::map<std::string, Plane>& coarseFeatures, Plane& out, Plane& error,
                    Plane& clampError);

}  // namespace kiln
