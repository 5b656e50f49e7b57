// Operations on planes that several filters share.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "reconstruct/filters/plane.h"

namespace kiln {

// Mean over the (2r+1)^2 window of each pixel, per channel, counting only the
// pixels inside the image (so borders are not darkened). Separable.
Plane boxBlur(const Plane& p, int r);
// The box blur of a squared-error estimate relative to each pixel's
// `colour` squared (relMSE's terms), scaled back: a pixel takes its
// neighbours' relative error, so a bright pixel's large absolute error does
// not land on the dim pixels beside it.
Plane relativeBoxBlur(const Plane& mse, const Plane& colour, int r);

// Replaces NaN, infinite and (unless `signedValues`, as a normal's are)
// negative values by 0: they would poison every weighted sum. Returns how
// many; invalidInputWarning says so for the user.
size_t zeroInvalidValues(Plane& p, bool signedValues = false);
std::string invalidInputWarning(size_t count);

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
// The same over (2 radius + 1)^2 pixels, the squared bias averaged while
// still signed and only then clamped at 0. Per pixel its noise is of the
// order of the half variance, so max(0, .) before the averaging leaves a
// floor of 1/e of it (for an exact filter): where a filter's true error is
// small (nfor in the Cornell box's dim regions) that floor made its estimate
// some 20 times too large, and `auto` handed those regions to worse filters.
Plane dualBufferMSESmoothed(const Plane& FA, const Plane& FB, const Plane& A, const Plane& B,
                            const Plane& halfVar, int radius);

// exp(x) for edge-stopping exponents (x <= 0), to about 3e-5 relative: plain
// arithmetic that the compiler vectorises along a row (with
// -fno-trapping-math, so the clamp if-converts), where a libm call per tap
// was most of a filter's time.
inline float expNonPositive(float x) {
  const float t = std::max(x * 1.44269504f, -125.0f);  // x log2(e), kept normal
  const int n = int(t);                                // toward zero: t - n lies in (-1, 0]
  const float g = (t - float(n)) * 0.69314718f;
  const float p =
      1 + g * (1 + g * (0.5f + g * (1 / 6.0f + g * (1 / 24.0f + g * (1 / 120.0f + g / 720.0f)))));
  return p * std::bit_cast<float>(int32_t(n + 127) << 23);
}

// Channel `ch` of p (or `fill` everywhere without p) as its own plane of
// width * height floats, for row loops over contiguous pixels.
std::vector<float> channelOf(const Plane* p, int ch, float fill, size_t pixels);
// The three channels of p that way (without p, each its own fill).
std::array<std::vector<float>, 3> channelsOf(const Plane* p, std::array<float, 3> fill,
                                             size_t pixels);

}  // namespace kiln
