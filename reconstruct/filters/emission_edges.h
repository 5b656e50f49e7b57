// The partly covered pixels along a directly seen emitter's edge.
//
// The emission bypasses the filters (filter.h): a light's pixels keep what
// their samples saw. Inside a light every sample hits it and the emission
// has no variance; on its edge a pixel's emission is the share of its
// samples that hit, times the radiance, and at a few samples that share is
// a binomial count: one hit in 16 where the truth is a fifth of one, or
// none. The bypass would keep that noise, the largest error left on a scene
// whose light is seen (docs/reconstruction.md, "A light's edge").
//
// Along a straight edge the true share changes slowly from pixel to pixel,
// so each edge pixel moves toward the mean of its run: the pixels in a line
// along the edge (up to `radius` either side, unbroken), each beside the
// light on the same side and on no other. How far is the empirical Bayes
// (James-Stein) shrinkage: 1 - s of the way, s = tau^2 / (v + tau^2), v the
// run's mean variance of the mean (pooled, so a pixel no sample hit shares
// its neighbours'), tau^2 the run's spread beyond that noise. The moves are
// made as exchanges between pairs of run members, the same amount each way,
// so a run's energy is kept exactly. As the samples grow v -> 0: where the
// share truly changes along the edge (a curved light's rim) s -> 1 and
// every pixel keeps its own value; where it does not, the run's values
// agree ever closer. Either way the image tends to its input. A pixel with
// no fully covered neighbour (a light smaller than a pixel, a rare hit
// through a caustic path) is never touched, so no energy moves onto dark
// pixels.
#pragma once

#include "reconstruct/filters/plane.h"

namespace kiln {

struct SmoothedEmission {
  Plane emission;
  // The smoothed emission's expected squared error per pixel: the input's
  // variance of the mean off the edges.
  Plane variance;
};
// `emission` and its `variance` of the mean, 3 channels each; radius >= 1.
// Pixels that are not on a light's edge come back bitwise as they were.
SmoothedEmission smoothEmissionEdges(const Plane& emission, const Plane& variance, int radius);

}  // namespace kiln
