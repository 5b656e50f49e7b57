// Chi-squared goodness-of-fit of the direction warps against their densities,
// each at significance 1e-3 with 10^6 samples, plus pdf normalisation.
#include <gtest/gtest.h>

#include <functional>

#include "render/core/hash.h"
#include "render/core/warp.h"
#include "render/film/rfilter.h"
#include "tests/direction_chi2.h"

namespace kiln::test {
namespace {

Vec2 rand2(size_t i) {
  const uint64_t h = hash4(42, i, 0, 0);
  return {toUnitFloat(h), toUnitFloat(mix64(h))};
}

// The chi-squared p-value of `warp` applied to n hashed points of the unit
// square, against `pdf` over the directions with z >= zMin.
double warpPValue(size_t n, double zMin, const std::function<Vec3(Vec2)>& warp,
                  const std::function<double(const Vec3&)>& pdf, int* dof = nullptr) {
  DirectionChi2 t;
  t.zMin = zMin;
  return t.pValue(
      n,
      [&](size_t i, Vec3& d) {
        d = warp(rand2(i));
        return true;
      },
      pdf, dof);
}

TEST(Warp, CosineHemisphereFitsItsPdf) {
  int dof = 0;
  const double p = warpPValue(
      1000000, 0, squareToCosineHemisphere,
      [](const Vec3& d) { return double(cosineHemispherePdf(d)); }, &dof);
  EXPECT_GT(p, 1e-3) << "dof " << dof;
}

TEST(Warp, UniformHemisphereFitsItsPdf) {
  EXPECT_GT(warpPValue(1000000, 0, squareToUniformHemisphere,
                       [](const Vec3& d) { return double(uniformHemispherePdf(d)); }),
            1e-3);
}

TEST(Warp, UniformSphereFitsItsPdf) {
  EXPECT_GT(warpPValue(1000000, -1, squareToUniformSphere,
                       [](const Vec3&) { return double(uniformSpherePdf()); }),
            1e-3);
}

TEST(Warp, ConeFitsItsPdf) {
  const float cosMax = 0.8f;
  EXPECT_GT(warpPValue(
                1000000, 0, [&](Vec2 u) { return squareToUniformCone(u, 1.0 - cosMax); },
                [&](const Vec3& d) {
                  return d.z >= cosMax ? double(uniformConePdf(1.0 - cosMax)) : 0.0;
                }),
            1e-3);
}

// The test must be able to fail: a cosine sampler checked against the uniform
// density is rejected.
TEST(Warp, ChiSquaredRejectsAWrongPdf) {
  EXPECT_LT(warpPValue(100000, 0, squareToCosineHemisphere,
                       [](const Vec3& d) { return double(uniformHemispherePdf(d)); }),
            1e-6);
}

TEST(Warp, TrianglePointsAreUniform) {
  // Barycentrics binned on a 10x10 grid of the unit square's lower triangle.
  std::vector<double> obs(100, 0), exp(100, 0);
  const size_t n = 1000000;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 b = squareToUniformTriangle(rand2(i));
    ASSERT_GE(b.x, 0);
    ASSERT_GE(b.y, 0);
    ASSERT_LE(b.x + b.y, 1.0001f);
    obs[size_t(std::min(9, int(b.x * 10))) * 10 + size_t(std::min(9, int(b.y * 10)))] += 1;
  }
  for (int a = 0; a < 10; ++a)
    for (int b = 0; b < 10; ++b) {
      // Area of cell [a,a+1]x[b,b+1]/10 under x + y <= 1: whole, half (on the
      // diagonal) or none.
      const double area = (a + b <= 8 ? 1.0 : (a + b == 9 ? 0.5 : 0.0)) / 100;
      exp[size_t(a * 10 + b)] = area * 2 * double(n);
    }
  EXPECT_GT(chiSquaredTest(obs, exp), 1e-3);
}

// Filter importance sampling: the offsets of each pixel filter follow the
// filter's own 1-D profile (chi-squared on 40 bins over its support, 1e-3).
void expectFilterProfile(const PixelFilter& f, double support,
                         const std::function<double(double)>& profile) {
  const int bins = 40;
  const size_t n = 400000;
  std::vector<double> obs(bins, 0), exp(bins, 0);
  for (size_t i = 0; i < n; ++i) {
    const Vec2 o = f.sample(rand2(i));
    const int b = int((o.x + support) / (2 * support) * bins);
    if (b >= 0 && b < bins) obs[size_t(b)] += 1;
  }
  double total = 0;
  for (int b = 0; b < bins; ++b) {
    double s = 0;
    for (int k = 0; k < 200; ++k)
      s += profile(-support + (b + (k + 0.5) / 200) * 2 * support / bins);
    exp[size_t(b)] = s;
    total += s;
  }
  for (double& e : exp) e *= double(n) / total;
  EXPECT_GT(chiSquaredTest(obs, exp), 1e-3) << f.name();
}

TEST(PixelFilter, OffsetsFollowTheFilter) {
  expectFilterProfile(pixelFilterByName("box"), 0.5, [](double) { return 1.0; });
  expectFilterProfile(pixelFilterByName("tent"), 1.0,
                      [](double x) { return std::max(0.0, 1 - std::abs(x)); });
  // Mitsuba's gaussian: stddev 0.5, truncated at 4 sigma.
  expectFilterProfile(pixelFilterByName("gaussian"), 2.0,
                      [](double x) { return std::exp(-x * x / (2 * 0.25)); });
}

}  // namespace
}  // namespace kiln::test
