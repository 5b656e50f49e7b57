#include "reconstruct/metrics/flip.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "render/core/error.h"

namespace kiln {

namespace {

using Vec = std::array<double, 3>;
constexpr double kPi = 3.14159265358979323846;
constexpr Vec kWhite = {0.950428545, 1.0, 1.088900371};  // D65

double toLinear(double s) {
  return s > 0.04045 ? std::pow((s + 0.055) / 1.055, 2.4) : s / 12.92;
}
double toSrgb(double l) {
  return l > 0.0031308 ? 1.055 * std::pow(l, 1 / 2.4) - 0.055 : 12.92 * l;
}

Vec rgbToXyz(const Vec& c) {
  // Linear Rec. 709 / sRGB primaries, D65.
  return {0.4123908 * c[0] + 0.3575843 * c[1] + 0.1804808 * c[2],
          0.2126390 * c[0] + 0.7151687 * c[1] + 0.0721923 * c[2],
          0.0193308 * c[0] + 0.1191948 * c[1] + 0.9505322 * c[2]};
}
Vec xyzToRgb(const Vec& c) {
  return {3.2409699 * c[0] - 1.5373832 * c[1] - 0.4986108 * c[2],
          -0.9692436 * c[0] + 1.8759675 * c[1] + 0.0415551 * c[2],
          0.0556301 * c[0] - 0.2039770 * c[1] + 1.0569715 * c[2]};
}
Vec xyzToYcxcz(const Vec& c) {
  const double x = c[0] / kWhite[0], y = c[1] / kWhite[1], z = c[2] / kWhite[2];
  return {116 * y - 16, 500 * (x - y), 200 * (y - z)};
}
Vec ycxczToXyz(const Vec& c) {
  const double y = (c[0] + 16) / 116;
  return {(y + c[1] / 500) * kWhite[0], y * kWhite[1], (y - c[2] / 200) * kWhite[2]};
}
// CIELAB with the Hunt adjustment: chroma scaled by lightness / 100.
Vec huntLab(const Vec& rgb) {
  const Vec xyz = rgbToXyz(rgb);
  auto f = [](double t) {
    const double d = 6.0 / 29;
    return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29;
  };
  const double fx = f(xyz[0] / kWhite[0]), fy = f(xyz[1] / kWhite[1]), fz = f(xyz[2] / kWhite[2]);
  const double L = 116 * fy - 16;
  return {L, 0.01 * L * 500 * (fx - fy), 0.01 * L * 200 * (fy - fz)};
}
double hyab(const Vec& a, const Vec& b) {
  return std::abs(a[0] - b[0]) + std::hypot(a[1] - b[1], a[2] - b[2]);
}

// A normalised contrast sensitivity kernel (sum of two Gaussians in degrees).
cv::Mat csfKernel(double ppd, double a1, double b1, double a2, double b2) {
  // One radius for all three channels, from the widest Gaussian (b = 0.04).
  const int r = int(std::ceil(3 * std::sqrt(0.04 / (2 * kPi * kPi)) * ppd));
  cv::Mat k(2 * r + 1, 2 * r + 1, CV_64F);
  double sum = 0;
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x) {
      const double d2 = (double(x) * x + double(y) * y) / (ppd * ppd);
      const double v = a1 * std::sqrt(kPi / b1) * std::exp(-kPi * kPi * d2 / b1) +
                       a2 * std::sqrt(kPi / b2) * std::exp(-kPi * kPi * d2 / b2);
      k.at<double>(y + r, x + r) = v;
      sum += v;
    }
  return k / sum;
}

// The x-derivative kernel of the feature detectors (order 1: edges, 2:
// points), positive and negative weights each normalised to sum to 1.
cv::Mat featureKernel(double ppd, int order) {
  const double sd = 0.5 * 0.082 * ppd;
  const int r = int(std::ceil(3 * sd));
  cv::Mat k(2 * r + 1, 2 * r + 1, CV_64F);
  double pos = 0, neg = 0;
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x) {
      const double g = std::exp(-(double(x) * x + double(y) * y) / (2 * sd * sd));
      const double v = order == 1 ? -x * g : (double(x) * x / (sd * sd) - 1) * g;
      k.at<double>(y + r, x + r) = v;
      (v > 0 ? pos : neg) += v;
    }
  for (int y = 0; y < k.rows; ++y)
    for (int x = 0; x < k.cols; ++x) {
      double& v = k.at<double>(y, x);
      v = v > 0 ? v / pos : v < 0 ? v / -neg : 0;
    }
  return k;
}

cv::Mat filtered(const cv::Mat& m, const cv::Mat& kernel) {
  cv::Mat out;
  cv::filter2D(m, out, CV_64F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  return out;
}

// Magnitude of the x and y responses of a kernel.
cv::Mat featureMagnitude(const cv::Mat& y, const cv::Mat& kx) {
  const cv::Mat gx = filtered(y, kx), gy = filtered(y, kx.t());
  cv::Mat mag;
  cv::magnitude(gx, gy, mag);
  return mag;
}

struct Prepared {
  cv::Mat channel[3];  // YyCxCz
};

Prepared opponent(const RGBImage& srgb) {
  Prepared p;
  for (auto& c : p.channel) c = cv::Mat(srgb.height, srgb.width, CV_64F);
  // Rows in parallel: every pixel's transform is its own (and most of the
  // metric's time, in pow).
  tbb::parallel_for(0, srgb.height, [&](int y) {
    for (int x = 0; x < srgb.width; ++x) {
      Vec lin;
      for (int c = 0; c < 3; ++c) {
        const double v = srgb.at(x, y, c);
        lin[size_t(c)] = toLinear(std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0);
      }
      const Vec o = xyzToYcxcz(rgbToXyz(lin));
      for (int c = 0; c < 3; ++c) p.channel[c].at<double>(y, x) = o[size_t(c)];
    }
  });
  return p;
}

}  // namespace

std::vector<float> ldrFlipMap(const RGBImage& test, const RGBImage& ref, double ppd) {
  if (test.width != ref.width || test.height != ref.height)
    throw Error("flip: the images differ in size (" + std::to_string(test.width) + "x" +
                std::to_string(test.height) + " against " + std::to_string(ref.width) + "x" +
                std::to_string(ref.height) + ")");
  constexpr double qc = 0.7, qf = 0.5, pc = 0.4, pt = 0.95;
  const cv::Mat csf[3] = {csfKernel(ppd, 1, 0.0047, 0, 1e-5), csfKernel(ppd, 1, 0.0053, 0, 1e-5),
                          csfKernel(ppd, 34.1, 0.04, 13.5, 0.025)};
  const cv::Mat edgeK = featureKernel(ppd, 1), pointK = featureKernel(ppd, 2);
  const double cmax = std::pow(hyab(huntLab({0, 1, 0}), huntLab({0, 0, 1})), qc);

  const Prepared pTest = opponent(test), pRef = opponent(ref);
  cv::Mat ft[3], fr[3];
  for (int c = 0; c < 3; ++c) {
    ft[c] = filtered(pTest.channel[c], csf[c]);
    fr[c] = filtered(pRef.channel[c], csf[c]);
  }
  // Features on the normalised achromatic channel of the unfiltered images.
  const cv::Mat yt = (pTest.channel[0] + 16) / 116, yr = (pRef.channel[0] + 16) / 116;
  const cv::Mat edgeT = featureMagnitude(yt, edgeK), edgeR = featureMagnitude(yr, edgeK);
  const cv::Mat pointT = featureMagnitude(yt, pointK), pointR = featureMagnitude(yr, pointK);

  std::vector<float> out(size_t(ref.width) * ref.height);
  tbb::parallel_for(0, ref.height, [&](int y) {
    for (int x = 0; x < ref.width; ++x) {
      auto lab = [&](const cv::Mat* f) {
        Vec rgb = xyzToRgb(
            ycxczToXyz({f[0].at<double>(y, x), f[1].at<double>(y, x), f[2].at<double>(y, x)}));
        for (double& v : rgb) v = std::clamp(v, 0.0, 1.0);
        return huntLab(rgb);
      };
      const double d = std::pow(hyab(lab(fr), lab(ft)), qc);
      const double pcc = pc * cmax;
      const double dc = d < pcc ? pt / pcc * d : pt + (d - pcc) / (cmax - pcc) * (1 - pt);
      const double df = std::max(std::abs(edgeR.at<double>(y, x) - edgeT.at<double>(y, x)),
                                 std::abs(pointR.at<double>(y, x) - pointT.at<double>(y, x)));
      const double ef = std::pow(df / std::sqrt(2.0), qf);
      out[size_t(y) * ref.width + x] = float(std::pow(std::min(dc, 1.0), 1 - ef));
    }
  });
  return out;
}

std::vector<float> hdrFlipMap(const RGBImage& test, const RGBImage& ref, double ppd) {
  if (test.width != ref.width || test.height != ref.height)
    throw Error("flip: the images differ in size");
  // The ACES fit as a rational function k0 x^2 + k1 x over k3 x^2 + k4 x + k5,
  // with its 0.6 pre-exposure folded in.
  const double k0 = 0.6 * 0.6 * 2.51, k1 = 0.6 * 0.03, k3 = 0.6 * 0.6 * 2.43, k4 = 0.6 * 0.59,
               k5 = 0.14;
  auto tone = [&](double x) {
    x = std::max(x, 0.0);
    if (!std::isfinite(x)) return 1.0;
    return std::clamp((k0 * x * x + k1 * x) / (k3 * x * x + k4 * x + k5), 0.0, 1.0);
  };
  // The x the curve maps to t: the positive root of (k0 - k3 t) x^2 +
  // (k1 - k4 t) x - k5 t = 0.
  auto inverse = [&](double t) {
    const double c0 = (k1 - k4 * t) / (k0 - k3 * t), c1 = -k5 * t / (k0 - k3 * t);
    return -0.5 * c0 + std::sqrt(0.25 * c0 * c0 - c1);
  };
  std::vector<double> lum;
  lum.reserve(size_t(ref.width) * ref.height);
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x) {
      const double l =
          0.2126 * ref.at(x, y, 0) + 0.7152 * ref.at(x, y, 1) + 0.0722 * ref.at(x, y, 2);
      lum.push_back(std::isfinite(l) ? std::max(l, 0.0) : 0.0);
    }
  const double hi = *std::max_element(lum.begin(), lum.end());
  std::vector<float> best(lum.size(), 0.f);
  if (hi <= 0) {
    // A black reference: one exposure.
    return ldrFlipMap(test, ref, ppd);
  }
  std::nth_element(lum.begin(), lum.begin() + std::ptrdiff_t(lum.size() / 2), lum.end());
  const double median = std::max(lum[lum.size() / 2], 1e-6 * hi);
  const double start = std::log2(inverse(0.85) / hi), stop = std::log2(inverse(0.85) / median);
  const int n = int(std::max(2.0, std::ceil(stop - start)));
  for (int i = 0; i < n; ++i) {
    const double e = start + (stop - start) * i / (n - 1);
    auto mapped = [&](const RGBImage& im) {
      RGBImage o = im;
      const double k = std::exp2(e);
      tbb::parallel_for(size_t(0), o.rgb.size(), size_t(4096), [&](size_t i0) {
        const size_t i1 = std::min(o.rgb.size(), i0 + 4096);
        for (size_t i = i0; i < i1; ++i) o.rgb[i] = float(toSrgb(tone(double(o.rgb[i]) * k)));
      });
      return o;
    };
    const std::vector<float> m = ldrFlipMap(mapped(test), mapped(ref), ppd);
    for (size_t p = 0; p < best.size(); ++p) best[p] = std::max(best[p], m[p]);
  }
  return best;
}

double hdrFlip(const RGBImage& test, const RGBImage& ref, const std::vector<unsigned char>& mask) {
  const std::vector<float> m = hdrFlipMap(test, ref);
  double s = 0;
  size_t n = 0;
  for (size_t p = 0; p < m.size(); ++p) {
    if (!mask.empty() && !mask[p]) continue;
    s += m[p];
    ++n;
  }
  return n ? s / double(n) : 0.0;
}

}  // namespace kiln
