// Operations on planes that several filters share.
#pragma once

#include "plane.h"

namespace kiln {

// Mean over the (2r+1)^2 window of each pixel, per channel, counting only the
// pixels inside the image (so borders are not darkened). Separable.
Plane boxBlur(const Plane& p, int r);

// The variance of a half buffer's mean: it holds half the samples, so twice
// the variance of the full mean.
Plane halfVariance(const Plane& variance);

// The dual-buffer MSE estimate of a filter's output (Rousselle et al. 2012;
// Bitterli et al. 2016 sec. 5), per pixel and channel, before smoothing: FA and
// FB are the filtered halves A and B, whose means have variance halfVar. Since
// the halves are independent, E[(F_A - c_B)^2] = MSE(F_A) + Var(c_B) and
// E[(F_A - F_B)^2] = 2 Var(F_half); the full output's MSE is bias^2 +
// Var(F_half) / 2.
Plane dualBufferMSE(const Plane& FA, const Plane& FB, const Plane& A, const Plane& B,
                    const Plane& halfVar);

}  // namespace kiln
