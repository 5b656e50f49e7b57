// Image error metrics shared by tests, benchmarks and (later) `kiln compare`.
// They work on images alone, never on renderer internals.
#pragma once

#include <cmath>
#include <vector>

#include "reconstruct/filters/plane.h"
#include "render/film/film.h"
#include "render/io/image_io.h"

namespace kiln {

// A plain RGB float image, row-major, 3 floats per pixel.
struct RGBImage {
  int width = 0, height = 0;
  std::vector<float> rgb;
  float at(int x, int y, int c) const { return rgb[(size_t(y) * width + x) * 3 + c]; }
};

// Channels R, G, B of an image read by readImage; throws when absent.
RGBImage rgbOf(const Image& img, const std::string& nameForErrors);
// Same, for a named layer ("variance" gives variance.R/G/B).
RGBImage layerOf(const Image& img, const std::string& layer, const std::string& nameForErrors);

// A Film's per-pixel mean, and a 3-channel plane, as RGB images.
RGBImage filmMean(const Film& film);
RGBImage rgbOf(const Plane& plane);

// Box-downsamples by an integer factor (the sizes must divide exactly).
RGBImage boxDownsample(const RGBImage& img, int factor);

// relMSE's epsilon: dark pixels' errors count as if the pixel had 0.1.
inline constexpr double kRelMSEEpsilon = 0.01;

// relMSE = mean over pixels and channels of (x - r)^2 / (r^2 + 0.01), over the
// pixels where mask is non-zero (all when mask is empty). Non-finite x counts
// as an error of (r^2 + 1e6): large, finite, and visible.
double relMSE(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask = {});
// One value's term of relMSE: (x - r)^2 / (r^2 + 0.01), or the large, finite
// (r^2 + 1e6) / (r^2 + 0.01) for a non-finite x.
inline double relativeSquaredError(double x, double r) {
  const double denom = r * r + kRelMSEEpsilon;
  return std::isfinite(x) ? (x - r) * (x - r) / denom : (r * r + 1e6) / denom;
}

// Mean squared error over pixels and channels (mask as for relMSE).
double mse(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask = {});
// Mean absolute error.
double mae(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask = {});
// Symmetric mean absolute percentage error: mean of 2|x - r| / (|x| + |r| + 0.01).
double smape(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask = {});
// PSNR in dB of the tone-mapped images: each value clamped to [0, 1] and
// sRGB-encoded, peak 1: 10 log10(1 / MSE). +inf for identical images.
double psnr(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask = {});
// SSIM (Wang et al. 2004) of the tone-mapped (clamped, sRGB) Rec. 709
// luminance: 11x11 Gaussian window, sigma 1.5, C1 = 0.01^2, C2 = 0.03^2;
// the mean over pixels (the mask selects which).
double ssim(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask = {});

// The named metric ("relmse", "mse", "rmse", "mae", "smape", "psnr", "ssim", "flip":
// HDR-FLIP, see flip.h; and the regional ones of regions.h).
double metricByName(const std::string& name, const RGBImage& x, const RGBImage& ref,
                    const std::vector<unsigned char>& mask = {});
std::vector<std::string> metricNames();

// A crop (x, y, w, h) of an image; throws when it does not fit.
RGBImage crop(const RGBImage& img, int x, int y, int w, int h);

}  // namespace kiln
