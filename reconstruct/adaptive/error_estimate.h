// Per-pixel error estimates that drive adaptive sampling: how wrong each pixel
// of the image the user will see still is, as a relative MSE (DESIGN.md's
// relMSE, per pixel, averaged over R, G, B).
//
// - "variance": the variance of the pixel mean over (c^2 + 0.01), with c the
//   3x3-smoothed mean, so dark pixels are not starved (tone-aware, like
//   Cycles' err / (eps + sqrt L), with relMSE's own epsilon) — Tungsten-style.
// - "halves": (A - B)^2 / 4, windowed over 3x3, over the same denominator: the
//   half-buffer difference estimates the mean's squared error directly
//   (E[(A - B)^2] = 4 Var(mean) for equal halves), as Cycles does.
// - "filtered": the reconstruction filter's own dual-buffer estimate of its
//   output's MSE, smoothed relative to the colour, over (F^2 + 0.01): samples
//   go where the *filtered* image is still wrong. Sampling also weighs
//   `unseen` (below), which is not part of the estimate.
#pragma once

#include <string>
#include <vector>

#include "reconstruct/filters/plane.h"
#include "render/io/image_io.h"

namespace kiln {

std::vector<std::string> errorEstimatorNames();
// Throws kiln::Error for an unknown name, listing the known ones.
void checkErrorEstimator(const std::string& estimator);

struct PixelErrorEstimate {
  Plane error;     // 1 channel: relative MSE per pixel
  Plane filtered;  // the filter's output ("filtered" only)
  Plane mse;       // the filter's own MSE estimate per channel ("filtered" only)
  // What sampling weighs beside `error` ("filtered" only, empty without an
  // emission AOV): light a pixel's samples may all have missed. A pixel
  // near one whose samples saw emission with a variance (a light's edge, a
  // glint through glass) may hold that light too, unseen: zero hits in n
  // samples bound its rate only by 3/n (the rule of three). So the
  // emission's variance, spread over 5 x 5 pixels as it is, relative to
  // each pixel's colour squared. Not an estimate of the image's error, and
  // not part of it.
  Plane unseen;
  double filterSeconds = 0;
  std::vector<std::string> warnings;
};

// Throws kiln::Error for an unknown estimator or filter, or an image lacking
// what the estimator reads (naming `nameForErrors`).
PixelErrorEstimate estimatePixelError(const Image& img, const std::string& estimator,
                                      const std::string& filter,
                                      const std::vector<std::string>& filterParams,
                                      const std::string& nameForErrors);

// Per pixel, what allocating samples weighs: error + unseen.
Plane samplingWeight(const PixelErrorEstimate& e);

// The mean over pixels of the estimate: the estimated relMSE of the image.
double meanError(const Plane& error);

}  // namespace kiln
