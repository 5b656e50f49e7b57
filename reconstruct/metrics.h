// Image error metrics shared by tests, benchmarks and (later) `kiln compare`.
// They work on images alone, never on renderer internals.
#pragma once

#include <vector>

#include "image_io.h"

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

// Box-downsamples by an integer factor (the sizes must divide exactly).
RGBImage boxDownsample(const RGBImage& img, int factor);

// relMSE = mean over pixels and channels of (x - r)^2 / (r^2 + 0.01), over the
// pixels where mask is non-zero (all when mask is empty). Non-finite x counts
// as an error of (r^2 + 1e6): large, finite, and visible.
double relMSE(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask = {});

}  // namespace kiln
