#include "reconstruct/metrics/metrics.h"

#include <algorithm>
#include <cmath>

#include "reconstruct/metrics/flip.h"
#include "reconstruct/metrics/regions.h"
#include "render/core/error.h"
#include "render/core/plugin_table.h"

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

RGBImage filmMean(const Film& film) {
  RGBImage img;
  img.width = film.width();
  img.height = film.height();
  img.rgb.resize(size_t(img.width) * img.height * 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c)
        img.rgb[(size_t(y) * img.width + x) * 3 + c] = float(film.pixel(x, y).mean[c]);
  return img;
}

RGBImage rgbOf(const Plane& p) {
  if (p.channels != 3)
    throw Error("an RGB image needs 3 channels, not " + std::to_string(p.channels));
  RGBImage img;
  img.width = p.width;
  img.height = p.height;
  img.rgb.assign(p.data.begin(), p.data.end());
  return img;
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
      sum += relativeSquaredError(x.rgb[p * 3 + c], ref.rgb[p * 3 + c]);
      ++n;
    }
  }
  return n ? sum / double(n) : 0.0;
}

namespace {

void checkSizes(const RGBImage& x, const RGBImage& ref, const char* what) {
  if (x.width != ref.width || x.height != ref.height)
    throw Error(std::string(what) + ": image is " + std::to_string(x.width) + "x" +
                std::to_string(x.height) + " but the reference is " + std::to_string(ref.width) +
                "x" + std::to_string(ref.height));
}

// Mean of f(x, r) over the selected pixels and channels; a non-finite value
// in x is read as 0 (the comparison tool reports how many there were).
template <class F>
double meanOver(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask,
                const char* what, F f) {
  checkSizes(x, ref, what);
  double s = 0;
  size_t n = 0;
  for (size_t p = 0; p < size_t(x.width) * x.height; ++p) {
    if (!mask.empty() && !mask[p]) continue;
    for (int c = 0; c < 3; ++c) {
      const double v = x.rgb[p * 3 + c];
      s += f(std::isfinite(v) ? v : 0.0, double(ref.rgb[p * 3 + c]));
      ++n;
    }
  }
  return n ? s / double(n) : 0.0;
}

}  // namespace

double mse(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask) {
  return meanOver(x, ref, mask, "mse", [](double v, double r) { return (v - r) * (v - r); });
}

double mae(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask) {
  return meanOver(x, ref, mask, "mae", [](double v, double r) { return std::abs(v - r); });
}

double smape(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask) {
  return meanOver(x, ref, mask, "smape", [](double v, double r) {
    return 2 * std::abs(v - r) / (std::abs(v) + std::abs(r) + 0.01);
  });
}

double psnr(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask) {
  const double m = meanOver(x, ref, mask, "psnr", [](double v, double r) {
    const double d = srgbEncode(v) - srgbEncode(r);
    return d * d;
  });
  return m > 0 ? 10 * std::log10(1 / m) : INFINITY;
}

double ssim(const RGBImage& x, const RGBImage& ref, const std::vector<unsigned char>& mask) {
  checkSizes(x, ref, "ssim");
  const int w = x.width, h = x.height, r = 5;
  auto lumImage = [&](const RGBImage& im) {
    std::vector<double> l(size_t(w) * h);
    for (size_t p = 0; p < l.size(); ++p) {
      double v[3];
      for (int c = 0; c < 3; ++c) {
        const double t = im.rgb[p * 3 + c];
        v[c] = srgbEncode(std::isfinite(t) ? t : 0.0);
      }
      l[p] = 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
    }
    return l;
  };
  const auto a = lumImage(x), b = lumImage(ref);
  double kern[2 * r + 1], ksum = 0;
  for (int i = -r; i <= r; ++i) ksum += kern[i + r] = std::exp(-i * i / (2 * 1.5 * 1.5));
  const double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
  double s = 0;
  size_t n = 0;
  for (int y = 0; y < h; ++y)
    for (int x0 = 0; x0 < w; ++x0) {
      if (!mask.empty() && !mask[size_t(y) * w + x0]) continue;
      double ws = 0, ma = 0, mb = 0, aa = 0, bb = 0, ab = 0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int u = x0 + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= w || v >= h) continue;
          const double k = kern[dx + r] * kern[dy + r] / (ksum * ksum);
          const double pa = a[size_t(v) * w + u], pb = b[size_t(v) * w + u];
          ws += k, ma += k * pa, mb += k * pb, aa += k * pa * pa, bb += k * pb * pb,
              ab += k * pa * pb;
        }
      ma /= ws, mb /= ws;
      const double va = aa / ws - ma * ma, vb = bb / ws - mb * mb, cov = ab / ws - ma * mb;
      s += ((2 * ma * mb + C1) * (2 * cov + C2)) / ((ma * ma + mb * mb + C1) * (va + vb + C2));
      ++n;
    }
  return n ? s / double(n) : 1.0;
}

std::vector<std::string> metricNames() {
  std::vector<std::string> names = {"relmse", "mse",  "rmse", "mae",
                                    "smape",  "psnr", "ssim", "flip"};
  for (const std::string& r : regionMetricNames()) names.push_back(r);
  return names;
}

double metricByName(const std::string& name, const RGBImage& x, const RGBImage& ref,
                    const std::vector<unsigned char>& mask) {
  if (name == "relmse") return relMSE(x, ref, mask);
  if (name == "mse") return mse(x, ref, mask);
  if (name == "rmse") return std::sqrt(mse(x, ref, mask));
  if (name == "mae") return mae(x, ref, mask);
  if (name == "smape") return smape(x, ref, mask);
  if (name == "psnr") return psnr(x, ref, mask);
  if (name == "ssim") return ssim(x, ref, mask);
  if (name == "flip") return hdrFlip(x, ref, mask);
  if (isRegionMetric(name)) return regionMetric(name, x, ref, mask);
  throw Error("unknown metric \"" + name + "\"; known metrics: " + joinNames(metricNames()));
}

RGBImage crop(const RGBImage& img, int x, int y, int w, int h) {
  if (x < 0 || y < 0 || w <= 0 || h <= 0 || x + w > img.width || y + h > img.height)
    throw Error("crop " + std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(w) +
                "," + std::to_string(h) + " does not fit the " + std::to_string(img.width) + "x" +
                std::to_string(img.height) + " image");
  RGBImage out;
  out.width = w;
  out.height = h;
  out.rgb.resize(size_t(w) * h * 3);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      for (int c = 0; c < 3; ++c) out.rgb[(size_t(j) * w + i) * 3 + c] = img.at(x + i, y + j, c);
  return out;
}

}  // namespace kiln
