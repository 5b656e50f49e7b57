// Image metrics against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "reconstruct/metrics/flip.h"
#include "reconstruct/metrics/metrics.h"
#include "reconstruct/metrics/regions.h"
#include "render/core/error.h"
#include "render/core/hash.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

TEST(Metrics, IdenticalImagesHaveZeroError) {
  RGBImage a = constantImage(16, 12, 0.3f);
  for (size_t i = 0; i < a.rgb.size(); ++i) a.rgb[i] = 0.01f * float(i % 37);
  EXPECT_EQ(relMSE(a, a), 0);
  EXPECT_EQ(mse(a, a), 0);
  EXPECT_EQ(mae(a, a), 0);
  EXPECT_EQ(smape(a, a), 0);
  EXPECT_TRUE(std::isinf(psnr(a, a)));
  EXPECT_NEAR(ssim(a, a), 1.0, 1e-12);
  EXPECT_EQ(hdrFlip(a, a), 0);
  EXPECT_EQ(metricByName("flip", a, a), 0);
}

TEST(Flip, BlackAgainstWhiteIsTheRemappedHyABDistance) {
  // Constant images: the CSF filters and feature detectors do nothing, so
  // LDR-FLIP is the remapped colour term alone. Black and white differ by
  // dL = 100 in CIELAB; by hand, from the published CIELAB values of sRGB
  // green (87.7347, -86.1827, 83.1793) and blue (32.3026, 79.1967, -107.8637),
  // Hunt-adjusted HyAB(green, blue) = 203.302, cmax = 203.302^0.7 = 41.276,
  // 100^0.7 = 25.119 > 0.4 cmax, so dE = 0.95 + (25.119 - 16.510) /
  // (41.276 - 16.510) * 0.05 = 0.96738.
  const std::vector<float> m = ldrFlipMap(constantImage(24, 24, 1.0f), constantImage(24, 24, 0.0f));
  for (float v : m) EXPECT_NEAR(v, 0.96738, 2e-4);
}

TEST(Flip, GrowsWithNoiseAndIsSymmetricInSize) {
  RGBImage ref = constantImage(48, 32, 0.5f);
  for (int y = 0; y < 32; ++y)
    for (int x = 24; x < 48; ++x)
      for (int c = 0; c < 3; ++c) ref.rgb[(size_t(y) * 48 + x) * 3 + c] = 2.0f;  // an edge
  auto noisy = [&](float sigma) {
    RGBImage n = ref;
    for (size_t i = 0; i < n.rgb.size(); ++i)
      n.rgb[i] = std::max(0.f, n.rgb[i] * (1 + sigma * (toUnitFloat(hash4(9, i, 0, 0)) - 0.5f)));
    return n;
  };
  const double f1 = hdrFlip(noisy(0.05f), ref), f2 = hdrFlip(noisy(0.2f), ref),
               f3 = hdrFlip(noisy(0.8f), ref);
  EXPECT_GT(f1, 0);
  EXPECT_LT(f1, f2);
  EXPECT_LT(f2, f3);
  EXPECT_LE(f3, 1.0);
  EXPECT_THROW(hdrFlip(constantImage(4, 4, 1), constantImage(5, 4, 1)), Error);
}

TEST(Metrics, KnownOffsetAndScale) {
  const RGBImage r = constantImage(8, 8, 0.5f), off = constantImage(8, 8, 0.6f),
                 twice = constantImage(8, 8, 1.0f);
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
  EXPECT_TRUE(std::isinf(psnr(constantImage(4, 4, 2), constantImage(4, 4, 3))));
  // SSIM of constant images: only the luminance term, (2ab + C1)/(a^2 + b^2 + C1).
  const double a = srgb(double(0.6f));  // grey: luminance = the channel value
  const double b = srgb(0.5);
  EXPECT_NEAR(ssim(off, r), (2 * a * b + 1e-4) / (a * a + b * b + 1e-4), 1e-9);
}

TEST(Metrics, NonFiniteValuesAndMismatchesAreHandled) {
  RGBImage x = constantImage(4, 4, 0.5f);
  x.rgb[5] = NAN;
  x.rgb[7] = INFINITY;
  for (const auto& m : metricNames())
    EXPECT_TRUE(std::isfinite(metricByName(m, x, constantImage(4, 4, 0.4f)))) << m;
  EXPECT_THROW(mse(constantImage(4, 4, 0), constantImage(4, 5, 0)), Error);
  EXPECT_THROW(ssim(constantImage(4, 4, 0), constantImage(5, 4, 0)), Error);
  EXPECT_THROW(metricByName("nope", x, x), Error);
  EXPECT_THROW(crop(x, 2, 2, 3, 1), Error);
  EXPECT_EQ(crop(x, 1, 1, 2, 2).width, 2);
}

// The regions: one bright pixel (the brightest 0.5% of 400) and its 3 x 3
// neighbourhood are the bright mask, a step of 4x contrast is an edge, the
// rest is the rest; halving the bright pixels' energy keeps half of it.
TEST(Regions, BrightEdgesAndRestFromTheReference) {
  RGBImage ref = constantImage(20, 20, 0.2f);
  for (int c = 0; c < 3; ++c) ref.rgb[(size_t(5) * 20 + 5) * 3 + c] = 100.0f;
  for (int y = 0; y < 20; ++y)
    for (int x = 15; x < 20; ++x)
      for (int c = 0; c < 3; ++c) ref.rgb[(size_t(y) * 20 + x) * 3 + c] = 0.8f;
  const RegionMasks m = regionMasks(ref);
  int bright = 0, edges = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) {
      const size_t i = size_t(y) * 20 + x;
      EXPECT_EQ(m.bright[i] + m.edges[i] + m.rest[i], 1) << x << "," << y;
      bright += m.bright[i];
      edges += m.edges[i];
      if (std::abs(x - 5) <= 1 && std::abs(y - 5) <= 1) {
        EXPECT_TRUE(m.bright[i]) << x << "," << y;
      }
      if (x == 14 || x == 15) {
        EXPECT_TRUE(m.edges[i]) << x << "," << y;
      }
    }
  EXPECT_EQ(bright, 9);
  EXPECT_EQ(edges, 40);
  RGBImage dim = ref;
  for (int y = 4; y <= 6; ++y)
    for (int x = 4; x <= 6; ++x)
      for (int c = 0; c < 3; ++c) dim.rgb[(size_t(y) * 20 + x) * 3 + c] *= 0.5f;
  EXPECT_NEAR(keptEnergy(dim, ref, m.bright), 0.5, 1e-6);
  EXPECT_NEAR(metricByName("bright-energy", ref, ref), 1.0, 1e-12);
  EXPECT_GT(metricByName("bright-relmse", dim, ref), 0.2);
  EXPECT_EQ(metricByName("rest-relmse", dim, ref), 0.0);
}

}  // namespace
}  // namespace kiln::test
