// The adaptive sampler's allocation policy: from a per-pixel error map and the
// samples each pixel has, how many samples each pixel gets in the next pass.
//
// Model: a pixel's error falls as 1/n, e_i(n) = c_i / n with c_i = e_i n_i.
// Minimising sum c_i / n_i subject to sum n_i = N gives n_i proportional to
// sqrt(c_i) (a Lagrange multiplier), i.e. samples go where the expected error
// reduction per sample, c_i / n_i^2, is largest. The target counts are
// water-filled between a per-pixel minimum and maximum and rounded so that the
// total is met exactly: floors, then the largest remainders (ties to the lower
// pixel index). Every step is a pure function of the inputs, so the map is
// bitwise the same on any machine and thread count.
//
// Consistency: the minimum, at least ceil(sqrt(target spp)), grows without bound with
// the budget, so every pixel's spp -> infinity as the budget does.
// Robustness: the error map is clamped at its `clampQuantile` (a firefly's
// error estimate is itself an outlier) and dilated by `dilate` pixels (errors
// spread to where the estimate missed them).
#pragma once

#include <cstdint>
#include <vector>

#include "reconstruct/filters/plane.h"

namespace kiln {

struct AllocationOptions {
  double maxFactor = 16;        // per-pixel maximum: this times the target spp
  double minFraction = 0;       // per-pixel minimum: at least this times the target spp
  int smooth = 2;               // radius of the box blur on the error map
  int dilate = 1;               // radius of the max filter on the error map
  double clampQuantile = 0.99;  // errors above this quantile are clamped to it
  int pool = 0;                 // tiles of pool x pool take their 95th-percentile error (0: off)
  bool missedPrior = true;      // see missedEventPrior
  double maxGrowth = 0;         // per pass: a pixel's count grows at most this times (0: off)
};

// The minimum spp every pixel reaches when the image's average reaches
// `targetSpp`: the larger of ceil(sqrt(targetSpp)) and minFraction * targetSpp.
uint32_t minimumSpp(double targetSpp, double minFraction);

// Zero observed error is not zero error: a pixel whose n_i samples all agreed
// may have missed an event a neighbour j saw. A neighbour's error e_j from
// one deviating sample of its n_j is about V^2 / n_j^2 (V the event's size,
// relative); with a hit rate up to 3 / n_i (the rule of three: 95% confidence
// after n_i misses) the missed pixel's error is up to 3 V^2 / n_i^2. Pixels
// with an estimate of exactly zero take the largest such bound over the
// neighbours within `radius`; every other pixel keeps its own.
Plane missedEventPrior(const Plane& error, const std::vector<uint32_t>& current, int radius);

// The error map as allocation uses it: clamped, pooled over tiles when asked,
// box-blurred (the estimate is itself noisy, and sampling by noise is worse
// than sampling uniformly), then dilated (OpenCV).
Plane prepareErrorMap(const Plane& error, const AllocationOptions& opt);

// Samples to add per pixel so the average spp reaches `targetSpp`: sums to
// round(targetSpp * pixels) - sum(current) exactly (zero when the image is
// already there). `current` holds the samples each pixel has taken; `error`
// (1 channel) the relative error per pixel. Throws kiln::Error on mismatched
// sizes or bad options.
std::vector<uint32_t> allocateSamples(const Plane& error, const std::vector<uint32_t>& current,
                                      double targetSpp, const AllocationOptions& opt);

}  // namespace kiln
