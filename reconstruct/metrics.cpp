#include "metrics.h"

#include <cmath>

#include "error.h"

namespace kiln {

RGBImage layerOf(const Image& img, const std::string& layer, const std::string& name) {
  const std::string prefix = layer.empty() ? "" : layer + ".";
  const int r = img.channel(prefix + "R"), g = img.channel(prefix + "G"),
            b = img.channel(prefix + "B");
  if (r < 0 || g < 0 || b < 0) throw Error(name, 0, "has no " + prefix + "R/G/B channels");
  RGBImage out;
  out.width = img.width;
  out.height = img.height;
  out.rgb.resize(size_t(img.width) * img.height * 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      float* d = &out.rgb[(size_t(y) * img.width + x) * 3];
      d[0] = img.at(x, y, r), d[1] = img.at(x, y, g), d[2] = img.at(x, y, b);
    }
  return out;
}

RGBImage rgbOf(const Image& img, const std::string& name) {
  return layerOf(img, "", name);
}

RGBImage boxDownsample(const RGBImage& img, int f) {
  if (f < 1 || img.width % f || img.height % f)
    throw Error("cannot box-downsample " + std::to_string(img.width) + "x" +
                std::to_string(img.height) + " by " + std::to_string(f));
  RGBImage out;
  out.width = img.width / f;
  out.height = img.height / f;
  out.rgb.assign(size_t(out.width) * out.height * 3, 0);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        double s = 0;
        for (int j = 0; j < f; ++j)
          for (int i = 0; i < f; ++i) s += img.at(x * f + i, y * f + j, c);
        out.rgb[(size_t(y) * out.width + x) * 3 + c] = float(s / (f * f));
      }
  return out;
}

double relMSE(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask) {
  if (x.width != ref.width || x.height != ref.height)
    throw Error("relMSE: image is " + std::to_string(x.width) + "x" + std::to_string(x.height) +
                " but the reference is " + std::to_string(ref.width) + "x" +
                std::to_string(ref.height));
  double sum = 0;
  size_t n = 0;
  for (size_t p = 0; p < size_t(x.width) * x.height; ++p) {
    if (!mask.empty() && !mask[p]) continue;
    for (int c = 0; c < 3; ++c) {
      const double r = ref.rgb[p * 3 + c], v = x.rgb[p * 3 + c];
      const double denom = r * r + 0.01;
      sum += std::isfinite(v) ? (v - r) * (v - r) / denom : (r * r + 1e6) / denom;
      ++n;
    }
  }
  return n ? sum / double(n) : 0.0;
}

}  // namespace kiln
