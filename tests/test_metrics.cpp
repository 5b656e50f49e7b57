// Image metrics against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "error.h"
#include "metrics.h"

namespace kiln::test {
namespace {

RGBImage constant(int w, int h, float v) {
  RGBImage img;
  img.width = w;
  img.height = h;
  img.rgb.assign(size_t(w) * h * 3, v);
  return img;
}

TEST(Metrics, IdenticalImagesHaveZeroError) {
  RGBImage a = constant(16, 12, 0.3f);
  for (size_t i = 0; i < a.rgb.size(); ++i) a.rgb[i] = 0.01f * float(i % 37);
  EXPECT_EQ(relMSE(a, a), 0);
  EXPECT_EQ(mse(a, a), 0);
  EXPECT_EQ(mae(a, a), 0);
  EXPECT_EQ(smape(a, a), 0);
  EXPECT_TRUE(std::isinf(psnr(a, a)));
  EXPECT_NEAR(ssim(a, a), 1.0, 1e-12);
}

TEST(Metrics, KnownOffsetAndScale) {
  const RGBImage r = constant(8, 8, 0.5f), off = constant(8, 8, 0.6f), twice = constant(8, 8, 1.0f);
  EXPECT_NEAR(mse(off, r), 0.01, 1e-7);
  EXPECT_NEAR(metricByName("rmse", off, r), 0.1, 1e-6);
  EXPECT_NEAR(mae(off, r), 0.1, 1e-6);
  EXPECT_NEAR(smape(off, r), 2 * 0.1 / (1.1 + 0.01), 1e-6);
  // relMSE = (x - r)^2 / (r^2 + 0.01): scaling 0.5 by 2 gives 0.25 / 0.26.
  EXPECT_NEAR(relMSE(twice, r), 0.25 / 0.26, 1e-6);
  // PSNR on sRGB-encoded values: 10 log10(1 / (srgb(0.6) - srgb(0.5))^2).
  auto srgb = [](double v) { return 1.055 * std::pow(v, 1 / 2.4) - 0.055; };
  const double d = srgb(0.6) - srgb(0.5);
  EXPECT_NEAR(psnr(off, r), 10 * std::log10(1 / (d * d)), 1e-4);
  // Values above 1 clip: 2 and 3 look the same.
  EXPECT_TRUE(std::isinf(psnr(constant(4, 4, 2), constant(4, 4, 3))));
  // SSIM of constant images: only the luminance term, (2ab + C1)/(a^2 + b^2 + C1).
  const double a = srgb(double(0.6f));  // grey: luminance = the channel value
  const double b = srgb(0.5);
  EXPECT_NEAR(ssim(off, r), (2 * a * b + 1e-4) / (a * a + b * b + 1e-4), 1e-9);
}

TEST(Metrics, NonFiniteValuesAndMismatchesAreHandled) {
  RGBImage x = constant(4, 4, 0.5f);
  x.rgb[5] = NAN;
  x.rgb[7] = INFINITY;
  for (const auto& m : metricNames())
    EXPECT_TRUE(std::isfinite(metricByName(m, x, constant(4, 4, 0.4f)))) << m;
  EXPECT_THROW(mse(constant(4, 4, 0), constant(4, 5, 0)), Error);
  EXPECT_THROW(ssim(constant(4, 4, 0), constant(5, 4, 0)), Error);
  EXPECT_THROW(metricByName("flip", x, x), Error);
  EXPECT_THROW(crop(x, 2, 2, 3, 1), Error);
  EXPECT_EQ(crop(x, 1, 1, 2, 2).width, 2);
}

}  // namespace
}  // namespace kiln::test
