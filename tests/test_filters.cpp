// Reconstruction filters: properties every filter must have, and error bounds
// on a rendered scene. Random inputs come from a fixed hash, so each test is
// deterministic; the thresholds state the margin they leave.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

#include "reconstruct/filters/coarse_scale.h"
#include "reconstruct/filters/filter.h"
#include "reconstruct/filters/filter_io.h"
#include "reconstruct/filters/nlmeans.h"
#include "reconstruct/filters/plane_ops.h"
#include "reconstruct/metrics/metrics.h"
#include "reconstruct/metrics/regions.h"
#include "render/core/error.h"
#include "render/core/hash.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

float gauss(uint64_t a, uint64_t b, uint64_t c) {
  const float u1 = std::max(toUnitFloat(hash4(a, b, c, 1)), 1e-7f),
              u2 = toUnitFloat(hash4(a, b, c, 2));
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
}

// A clean image `clean`, noisy halves with per-half variance 2 v, their mean as
// colour and v as the variance of the mean; features as given.
struct Synthetic {
  Plane clean, color, variance, halfA, halfB, albedo, normal, depth;
};

Synthetic makeSynthetic(int w, int h, float v, const std::function<float(int, int)>& value,
                        const std::function<float(int, int)>& albedo) {
  Synthetic s;
  s.clean = Plane(w, h, 3);
  s.color = s.variance = s.halfA = s.halfB = s.albedo = s.normal = s.clean;
  s.depth = Plane(w, h, 1, 2.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const float m = value(x, y);
        const float a = m + std::sqrt(2 * v) * gauss(uint64_t(x), uint64_t(y), uint64_t(c)),
                    b = m + std::sqrt(2 * v) * gauss(uint64_t(x) + 1000, uint64_t(y), uint64_t(c));
        s.clean.at(x, y, c) = m;
        s.halfA.at(x, y, c) = a;
        s.halfB.at(x, y, c) = b;
        s.color.at(x, y, c) = 0.5f * (a + b);
        s.variance.at(x, y, c) = v;
        s.albedo.at(x, y, c) = albedo(x, y);
        s.normal.at(x, y, c) = c == 2 ? 1.0f : 0.0f;
      }
  return s;
}

// The filter with the synthetic inputs (the features unless told not to)
// and `params`, committed. Parameters go in before commit(), as the CLI sets
// them: a later commit() clamps the already clamped inputs again.
std::unique_ptr<ReconstructionFilter> make(const std::string& name, const Synthetic& s,
                                           const std::map<std::string, double>& params = {},
                                           bool features = true) {
  auto f = createFilter(name);
  for (const auto& [n, v] : params) f->setParameter(n, v);
  f->setInput("color", s.color);
  f->setInput("variance", s.variance);
  f->setInput("halfA", s.halfA);
  f->setInput("halfB", s.halfB);
  if (features) {
    f->setInput("albedo", s.albedo);
    f->setInput("normal", s.normal);
    f->setInput("depth", s.depth);
  }
  f->commit();
  return f;
}

double mse(const Plane& a, const Plane& b) {
  double s = 0;
  for (size_t i = 0; i < a.data.size(); ++i)
    s += double(a.data[i] - b.data[i]) * (a.data[i] - b.data[i]);
  return s / double(a.data.size());
}

class EveryFilter : public testing::TestWithParam<std::string> {};

TEST_P(EveryFilter, ConstantImageStaysConstant) {
  Synthetic s = makeSynthetic(
      24, 20, 0.01f, [](int, int) { return 0.5f; }, [](int, int) { return 0.7f; });
  s.color = s.halfA = s.halfB = s.clean;  // no noise, but a non-zero variance
  auto f = make(GetParam(), s);
  ASSERT_TRUE(f->execute());
  for (float v : f->output().data) EXPECT_NEAR(v, 0.5f, 1e-5f);
}

TEST_P(EveryFilter, ZeroVarianceGivesBackTheInput) {
  // Identical halves: the variance is zero, so a consistent filter must not
  // touch anything.
  Synthetic s = makeSynthetic(
      24, 20, 0.0f, [](int x, int y) { return 0.1f + 0.03f * float((x * 7 + y * 13) % 11); },
      [](int, int) { return 0.7f; });
  auto f = make(GetParam(), s);
  ASSERT_TRUE(f->execute());
  for (size_t i = 0; i < s.color.data.size(); ++i)
    EXPECT_NEAR(f->output().data[i], s.color.data[i], 1e-5f) << i;
}

TEST_P(EveryFilter, NonFiniteAndNegativeInputGiveFiniteOutput) {
  Synthetic s = makeSynthetic(
      16, 16, 0.01f, [](int, int) { return 0.5f; }, [](int, int) { return 0.5f; });
  s.color.at(3, 3, 0) = NAN;
  s.color.at(5, 7, 1) = INFINITY;
  s.color.at(9, 2, 2) = -4;
  s.halfA.at(3, 3, 0) = NAN;
  s.variance.at(8, 8, 0) = NAN;
  auto f = make(GetParam(), s);
  ASSERT_TRUE(f->execute());
  for (float v : f->output().data) EXPECT_TRUE(std::isfinite(v));
  for (float v : f->errorEstimate().data) EXPECT_TRUE(std::isfinite(v));
  EXPECT_FALSE(f->warnings().empty());
}

TEST_P(EveryFilter, MissingInputIsAClearError) {
  auto f = createFilter(GetParam());
  f->setInput("color", Plane(4, 4, 3, 0.5f));
  try {
    f->commit();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"variance\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(f->setInput("albedo", Plane(4, 4, 1)), Error);  // wrong channel count
  f->setInput("variance", Plane(4, 4, 3, 0.1f));
  f->setParameter("no_such_parameter", 1);
  EXPECT_THROW(f->commit(), Error);
}

TEST_P(EveryFilter, RankDeficientFeaturesGiveFiniteSaneOutput) {
  // Black constant albedo, zero normals, zero depth: every feature column of a
  // regression is constant (or zero), and every feature distance vanishes.
  Synthetic s = makeSynthetic(
      24, 20, 0.01f, [](int x, int) { return 0.2f + 0.02f * float(x); },
      [](int, int) { return 0.0f; });
  for (float& v : s.normal.data) v = 0;
  for (float& v : s.depth.data) v = 0;
  auto f = make(GetParam(), s);
  ASSERT_TRUE(f->execute());
  for (float v : f->output().data) ASSERT_TRUE(std::isfinite(v));
  for (float v : f->errorEstimate().data) ASSERT_TRUE(std::isfinite(v));
  // Sane: no worse than the input against the clean image (box is the input).
  EXPECT_LE(mse(f->output(), s.clean), mse(s.color, s.clean) * 1.0001);
}

TEST_P(EveryFilter, NoFeaturesGiveFiniteSaneOutput) {
  // The features are optional inputs: with only the colour, its variance and
  // halves, a regression has the constant alone.
  const Synthetic s = makeSynthetic(
      24, 20, 0.01f, [](int x, int) { return 0.2f + 0.02f * float(x); },
      [](int, int) { return 0.5f; });
  auto f = make(GetParam(), s, {}, false);
  ASSERT_TRUE(f->execute());
  for (float v : f->output().data) ASSERT_TRUE(std::isfinite(v));
  for (float v : f->errorEstimate().data) ASSERT_TRUE(std::isfinite(v));
  EXPECT_LE(mse(f->output(), s.clean), mse(s.color, s.clean) * 1.0001);
}

TEST_P(EveryFilter, OneSampleInputGivesFiniteSaneOutput) {
  // At 1 spp the variance of the mean is undefined (written as 0) and one
  // half buffer is empty: the filter must stay finite and keep the energy.
  static const Image img = [] {
    SceneOverrides ov;
    ov.defines = {{"resx", "32"}, {"resy", "32"}};
    auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
    return filmToImage(renderScene(*scene, "path", 1, 0, 5), {});
  }();
  const FilterResult r = runFilter(img, GetParam(), {}, "1spp");
  double in = 0, out = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(r.color.at(x, y, c)));
        ASSERT_GE(r.color.at(x, y, c), 0.f);
        in += img.at(x, y, c);
        out += r.color.at(x, y, c);
      }
  // The firefly clamp may take some energy at 1 spp; no more than 10%.
  EXPECT_NEAR(out / in, 1.0, 0.1) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(All, EveryFilter,
                         testing::Values("box", "gaussian", "bilateral", "nlmeans", "atrous",
                                         "nfor", "auto"),
                         integratorParamName);

// Noise falls on a smooth image with a known answer: every smoothing filter at
// least halves the MSE (measured: 5-20x).
class Smoothing : public testing::TestWithParam<std::string> {};

TEST_P(Smoothing, NoiseFallsOnASmoothImage) {
  const Synthetic s = makeSynthetic(
      48, 40, 0.004f,
      [](int x, int y) { return 0.3f + 0.2f * std::sin(x * 0.1f) * std::cos(y * 0.08f); },
      [](int, int) { return 0.6f; });
  auto f = make(GetParam(), s);
  ASSERT_TRUE(f->execute());
  const double before = mse(s.color, s.clean), after = mse(f->output(), s.clean);
  std::printf("%s: MSE %.3g -> %.3g\n", GetParam().c_str(), before, after);
  EXPECT_LT(after, before / 2);
}

// An albedo edge (a checkerboard in the albedo and the colour) survives the
// feature-guided filters: the mean contrast across cells keeps 90%.
TEST_P(Smoothing, AlbedoEdgesSurvive) {
  auto checker = [](int x, int y) { return ((x / 8) + (y / 8)) % 2 ? 0.8f : 0.2f; };
  const Synthetic s = makeSynthetic(48, 48, 0.002f, checker, checker);
  auto f = make(GetParam(), s);
  ASSERT_TRUE(f->execute());
  double hi = 0, lo = 0;
  int nh = 0, nl = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      if (x % 8 != 0 && x % 8 != 7) continue;  // pixels on a cell's border
      (checker(x, y) > 0.5f ? hi : lo) += f->output().at(x, y, 1);
      (checker(x, y) > 0.5f ? nh : nl) += 1;
    }
  const double contrast = hi / nh - lo / nl;
  EXPECT_GT(contrast, 0.9 * 0.6) << "border contrast " << contrast;
}

INSTANTIATE_TEST_SUITE_P(Filters, Smoothing,
                         testing::Values("gaussian", "bilateral", "nlmeans", "atrous", "auto"),
                         integratorParamName);

// Per-pixel means and variances of the mean: halves drawn around the mean
// with twice the variance, clamped at 0 as a renderer's samples are.
void setNoise(Synthetic& s, const std::function<float(int, int)>& mean,
              const std::function<float(int, int)>& var) {
  for (int y = 0; y < s.color.height; ++y)
    for (int x = 0; x < s.color.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float m = mean(x, y), v = var(x, y);
        const float a = std::max(0.0f, m + std::sqrt(2 * v) * gauss(uint64_t(x), uint64_t(y), c)),
                    b = std::max(0.0f, m + std::sqrt(2 * v) * gauss(uint64_t(x) + 99, y, c));
        s.halfA.at(x, y, c) = a;
        s.halfB.at(x, y, c) = b;
        s.color.at(x, y, c) = 0.5f * (a + b);
        s.variance.at(x, y, c) = v;
      }
}

// The vectorised patch distances (an inner run of pixels, then the clamped
// ends one at a time) against the formula in filter_nlmeans.h written out
// per pixel, with the border clamping of its box sums. Deterministic; the
// 1e-5 relative bound is float rounding of sums of 9 to 49 terms.
float distanceByDefinition(const Plane& g, const Plane& v, int x, int y, int dx, int dy, int f,
                           float k, float alpha, bool geometric) {
  auto clampX = [&](int i) { return std::clamp(i, 0, g.width - 1); };
  auto clampY = [&](int i) { return std::clamp(i, 0, g.height - 1); };
  double s = 0;
  for (int oy = -f; oy <= f; ++oy)
    for (int ox = -f; ox <= f; ++ox) {
      const int px = clampX(x + ox), py = clampY(y + oy);
      const int qx = clampX(px + dx), qy = clampY(py + dy);
      for (int c = 0; c < g.channels; ++c) {
        const double vp = v.at(px, py, c), vq = v.at(qx, qy, c);
        const double diff = g.at(px, py, c) - g.at(qx, qy, c);
        const double spread = geometric ? 2 * std::sqrt(vp * vq) : vp + vq;
        s += (diff * diff - alpha * (vp + std::min(vp, vq))) / (1e-10 + k * k * spread);
      }
    }
  return float(s / (g.channels * (2 * f + 1) * (2 * f + 1)));
}

TEST(NLMeans, PatchDistancesMatchTheirDefinitionUpToTheBorders) {
  for (int channels : {1, 3}) {
    Plane g(13, 9, channels), v(13, 9, channels);
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 13; ++x)
        for (int c = 0; c < channels; ++c) {
          g.at(x, y, c) = toUnitFloat(hash4(uint64_t(x), uint64_t(y), uint64_t(c), 7));
          v.at(x, y, c) =
              0.01f + 0.1f * toUnitFloat(hash4(uint64_t(x), uint64_t(y), uint64_t(c), 8));
        }
    std::vector<float> d(13 * 9), t(13 * 9);
    for (bool geometric : {false, true})
      for (int f : {0, 1, 3})
        for (auto [dx, dy] : {std::pair{0, 0}, {-3, 1}, {2, -2}, {12, 0}, {-14, 3}}) {
          patchDistances(g, v, dx, dy, f, 0.7f, 1.0f, d, t, geometric);
          for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 13; ++x) {
              const float want = distanceByDefinition(g, v, x, y, dx, dy, f, 0.7f, 1.0f, geometric);
              ASSERT_NEAR(d[size_t(y) * 13 + x], want, 1e-5f * (1 + std::abs(want)))
                  << channels << " channels, patch " << f << ", offset (" << dx << ", " << dy
                  << ") at (" << x << ", " << y << ")" << (geometric ? ", geometric" : "");
            }
        }
  }
}

TEST(NLMeans, AOneChannelGuideFiltersAsItsThreeChannelCopy) {
  Plane g1(20, 16, 1), v1(20, 16, 1, 0.02f), g3(20, 16, 3), v3(20, 16, 3, 0.02f);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 20; ++x) {
      g1.at(x, y, 0) = (x < 10 ? 0.2f : 0.8f) + 0.1f * gauss(uint64_t(x), uint64_t(y), 5);
      for (int c = 0; c < 3; ++c) g3.at(x, y, c) = g1.at(x, y, 0);
    }
  Plane o1, o3;
  nlmeansApply(g1, v1, g1, o1, 3, 2, 1.0f, 1.0f, {});
  nlmeansApply(g3, v3, g3, o3, 3, 2, 1.0f, 1.0f, {});
  ASSERT_EQ(o1.channels, 1);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 20; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(o1.at(x, y, 0), o3.at(x, y, c), 1e-5f);
}

// The estimate `auto` chooses on averages the signed squared bias before
// clamping it. For a perfect filter (its halves the clean image) the true
// error is 0; per pixel, max(0, .) of the noisy bias term leaves E[max(0,
// X/2 - 1)] = 1/e = 0.37 of the half variance for X ~ chi^2 with 2 degrees
// of freedom, and averaging 49 signed terms first leaves about 0.06. With a
// constant bias d (d^2 = the half variance) both should find d^2. 64 x 64
// Gaussian noise from a fixed hash, so the test is deterministic. The
// bounds are chosen, not significance levels: each leaves some 6 to 18
// standard errors of its mean (about 0.007, 0.005 and 0.016 half variances,
// the smoothed values counted as 250 independent 7 x 7 blocks) between the
// expected value and failure; what matters is the gap between 0.37 and 0.06.
TEST(SelectionEstimate, IsNotInflatedWhereTheErrorIsSmallAndFindsABias) {
  const int n = 64;
  const float hv = 0.04f;
  Plane clean(n, n, 3, 0.5f), A(n, n, 3), B(n, n, 3), halfVar(n, n, 3, hv);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c) {
        A.at(x, y, c) = 0.5f + std::sqrt(hv) * gauss(uint64_t(x), uint64_t(y), uint64_t(c) + 20);
        B.at(x, y, c) = 0.5f + std::sqrt(hv) * gauss(uint64_t(x), uint64_t(y), uint64_t(c) + 40);
      }
  auto mean = [](const Plane& p) {
    double s = 0;
    for (float v : p.data) s += v;
    return s / double(p.data.size());
  };
  const double perPixel = mean(dualBufferMSE(clean, clean, A, B, halfVar)) / hv;
  const double smoothed = mean(dualBufferMSESmoothed(clean, clean, A, B, halfVar, 3)) / hv;
  std::printf("perfect filter: per-pixel estimate %.3f, smoothed %.3f (half variances)\n", perPixel,
              smoothed);
  EXPECT_NEAR(perPixel, 1 / std::exp(1.0), 0.05);  // the inflation the smoothing removes
  EXPECT_LT(smoothed, 0.15);
  Plane biased = clean;
  for (float& v : biased.data) v += std::sqrt(hv);
  const double found = mean(dualBufferMSESmoothed(biased, biased, A, B, halfVar, 3)) / hv;
  std::printf("bias^2 = 1 half variance: smoothed estimate %.3f\n", found);
  EXPECT_NEAR(found, 1.0, 0.1);
}

// A glossy highlight on black, as veach-mis's plates show its lights: a
// Gaussian lobe (peak 300, sigma 2 pixels) whose variance of the mean follows
// its value (v = m / 2, as for 16 spp of a light's reflection), so the tail's
// pixels are dim and nearly noise-free. NL-means' variance cancellation is
// one-sided: from a brighter, noisier pixel a dim neighbour looks alike
// within its noise, and a regression window centred there spreads its
// prediction over the tail unless each pixel's own side of the weight counts
// too (`symmetric`). Measured over the tail (m < 3, relMSE with its 0.01):
// input 0.090; one-sided with the earlier 7 x 7 variance smoothing 0.157
// (1.7x the input's); the default (symmetric, 5 x 5) 0.035. The bound, 1.25x
// the input, is chosen between the two.
TEST(Nfor, AHighlightDoesNotLeakIntoItsDimTail) {
  const int n = 40, c0 = 20;
  auto lobe = [&](int x, int y) {
    return 300.0f * std::exp(-float((x - c0) * (x - c0) + (y - c0) * (y - c0)) / 8.0f);
  };
  Synthetic s = makeSynthetic(n, n, 0.0f, lobe, [](int, int) { return 0.5f; });
  setNoise(
      s, [&](int x, int y) { return lobe(x, y); }, [&](int x, int y) { return 0.5f * lobe(x, y); });
  auto tail = [&](const Plane& p) {
    double e = 0;
    int k = 0;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        if (lobe(x, y) < 3)
          for (int c = 0; c < 3; ++c, ++k) {
            const double r = s.clean.at(x, y, c), d = p.at(x, y, c) - r;
            e += d * d / (r * r + 0.01);
          }
    return e / k;
  };
  const double input = tail(s.color);
  for (bool old : {true, false}) {
    auto f = make("nfor", s);
    if (old) {  // one-sided, with the earlier 7 x 7 variance smoothing
      f->setParameter("symmetric", 0);
      f->setParameter("var_radius", 3);
      f->setParameter("var_feature", 0.03);
    }
    f->commit();
    f->execute();
    const double e = tail(f->output());
    std::printf("highlight tail relMSE: input %.3g, nfor %s %.3g\n", input,
                old ? "one-sided, 7 x 7 variance" : "default", e);
    if (!old) {
      EXPECT_LT(e, 1.25 * input);
    }
  }
}

// A glossy highlight: a thin diagonal stripe of radiance 30 (a rough metal
// reflecting a hidden light, veach-bidir's spot lamp) on housing of 0.1,
// albedo and normal alike on both, so only the colour tells them apart. At
// 16 spp the stripe is noisy (variance of the mean 56) and the housing
// nearly exact (1e-4). With the patch distance normalised by Var_p + Var_q
// a housing patch beside the stripe borrows the stripe's variance and looks
// like it, and the regression spreads the stripe onto the housing;
// normalised by 2 sqrt(Var_p Var_q) unlike noise levels count as unlike.
// relMSE over the housing within two pixels of the stripe must fall below
// the input's (no region made worse); deterministic noise. Measured: input
// 4.7e-3, arithmetic 1.4e-2, geometric 2.2e-3.
TEST(Nfor, AGlossyStripeDoesNotSpreadOntoItsDarkSurround) {
  const int n = 40;
  auto onStripe = [](int x, int y) { return std::abs(x - y) <= 1; };
  auto mean = [&](int x, int y) { return onStripe(x, y) ? 30.0f : 0.1f; };
  Synthetic s = makeSynthetic(n, n, 0.0f, mean, [](int, int) { return 0.6f; });
  setNoise(s, mean, [&](int x, int y) { return onStripe(x, y) ? 56.0f : 1e-4f; });
  auto surround = [&](const Plane& p) {
    double e = 0;
    int k = 0;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        if (!onStripe(x, y) && std::abs(x - y) <= 3)
          for (int c = 0; c < 3; ++c, ++k) {
            const double d = p.at(x, y, c) - 0.1;
            e += d * d / (0.1 * 0.1 + 0.01);
          }
    return e / k;
  };
  const double input = surround(s.color);
  std::map<int, double> err;
  for (int geometric : {0, 1}) {
    auto f = make("nfor", s);
    f->setParameter("geometric", geometric);
    f->setParameter("fireflies", 0);
    f->commit();
    f->execute();
    err[geometric] = surround(f->output());
    std::printf("glossy stripe's surround relMSE: input %.3g, nfor geometric=%d %.3g\n", input,
                geometric, err[geometric]);
  }
  EXPECT_LT(err[1], input);
  EXPECT_GT(err[0], input);  // the arithmetic normalisation does spread it: the test can fail
}

// The Cornell box's light sits just below the ceiling, with a 2-pixel unlit
// gap between them at 256^2: gap and ceiling share every feature, and only
// the light (albedo 0) differs. Columns here: lit ceiling (0.1, variance of
// the mean 2e-3), the gap (0, noise-free), one column of the light's edge
// (half covered: 8.5, variance 4) and the light (17, noise-free). A plain box
// smoothing of the variance carries the edge's variance onto the gap, whose
// NL-means distances then vanish, and the gap takes in the ceiling; smoothed
// within the features' edges (`var_feature`) far less comes in. Measured:
// the gap's mean output 0.045 with the box, 0.0094 with the default
// var_feature (the ceiling is 0.1); the bound 0.03 is chosen between them.
TEST(Nfor, AnUnlitGapBesideALightStaysDark) {
  const int w = 32, h = 24;
  auto region = [](int x) { return x < 14 ? 0 : x < 16 ? 1 : x == 16 ? 2 : 3; };
  const float mean[4] = {0.1f, 0.0f, 8.5f, 17.0f}, var[4] = {2e-3f, 0.0f, 4.0f, 0.0f},
              alb[4] = {0.7f, 0.7f, 0.35f, 0.0f};
  Synthetic s = makeSynthetic(
      w, h, 0.0f, [&](int x, int) { return mean[region(x)]; },
      [&](int x, int) { return alb[region(x)]; });
  setNoise(
      s, [&](int x, int) { return mean[region(x)]; }, [&](int x, int) { return var[region(x)]; });
  for (bool box : {true, false}) {
    auto f = make("nfor", s);
    double vf = 0;
    for (const auto& p : f->parameters())
      if (!box && p.name == "var_feature") vf = p.defaultValue;
    if (box) f->setParameter("var_feature", 0);
    f->commit();
    f->execute();
    double gap = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 14; x < 16; ++x)
        for (int c = 0; c < 3; ++c) gap += f->output().at(x, y, c) / (2.0 * h * 3);
    std::printf("unlit gap, var_feature=%g: mean %.3g\n", vf, gap);
    if (vf > 0) {
      EXPECT_LT(gap, 0.03);
    }
  }
}

// The firefly clamp at 16 spp beside a light (17, every sample on it, so exact)
// on a dim wall (0.1): the light's corner pixel, half covered (8.5), is
// coverage and must survive; a pixel beside the light with two samples on it
// (2.2, both in half A) and an isolated outlier on the wall (6, its one
// sample in half B) are clamped, and what they lost enters the error
// estimate; a bright wall pixel (6) whose halves agree is a feature the
// samples share and survives. Deterministic; before the exact-neighbour rule
// the corner was clamped to 1.9.
TEST(Fireflies, ALightsPartlyCoveredCornerSurvivesButOutliersAreClamped) {
  const int w = 32, h = 24;
  auto light = [](int x, int y) { return x >= 16 && y >= 12; };
  Synthetic s = makeSynthetic(
      w, h, 0.0f, [&](int x, int y) { return light(x, y) ? 17.0f : 0.1f; },
      [&](int x, int y) { return light(x, y) ? 0.0f : 0.7f; });
  setNoise(
      s, [&](int x, int y) { return light(x, y) ? 17.0f : 0.1f; },
      [&](int x, int y) { return light(x, y) ? 0.0f : 2e-3f; });
  // The halves' means: the excess m - base all in half A (side 1), all in B
  // (side -1), or shared (0).
  auto put = [&](int x, int y, float m, float v, float base, int side) {
    for (int c = 0; c < 3; ++c) {
      s.color.at(x, y, c) = m;
      s.halfA.at(x, y, c) = side > 0 ? 2 * m - base : side < 0 ? base : m;
      s.halfB.at(x, y, c) = side < 0 ? 2 * m - base : side > 0 ? base : m;
      s.variance.at(x, y, c) = v;
    }
  };
  put(15, 11, 8.5f, 4.0f, 8.5f, 0);   // the corner, half covered
  put(20, 11, 2.2f, 1.97f, 0.1f, 1);  // two of 16 samples on the light
  put(5, 5, 6.0f, 2.0f, 0.1f, -1);    // an outlier on the wall
  put(9, 5, 6.0f, 2.0f, 6.0f, 0);     // a bright feature both halves see
  auto f = make("box", s);
  f->setInput("spp", Plane(w, h, 1, 16.0f));
  f->setParameter("fireflies", 5);
  f->commit();
  f->execute();
  const Plane& o = f->output();
  std::printf("corner %.3g, two samples %.3g, outlier %.3g, feature %.3g\n", o.at(15, 11, 0),
              o.at(20, 11, 0), o.at(5, 5, 0), o.at(9, 5, 0));
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(o.at(15, 11, c), 8.5f);
    EXPECT_LT(o.at(20, 11, c), 2.1f);
    EXPECT_LT(o.at(5, 5, c), 3.0f);
    EXPECT_EQ(o.at(9, 5, c), 6.0f);
    EXPECT_EQ(o.at(16, 12, c), 17.0f);
    // The clamped outlier's loss, squared, is in its error estimate.
    const float lost = 6.0f - o.at(5, 5, c);
    EXPECT_GE(f->errorEstimate().at(5, 5, c), 0.99f * lost * lost);
  }
}

// After adaptive sampling a pixel may hold nine times its neighbours'
// samples. The clamp's bound takes each neighbour's per-sample deviation at
// the neighbour's own count: with the pixel's count in its place the
// neighbours' spread (0.4 a sample here) read as 1.2, and an outlier of 15
// above a wall of 1 passed (bound 21.8 instead of 7.9). Deterministic.
TEST(Fireflies, NeighboursSpreadIsTakenAtTheirOwnSampleCount) {
  const int w = 9, h = 9;
  Synthetic s = makeSynthetic(
      w, h, 0.01f, [](int, int) { return 1.0f; }, [](int, int) { return 0.5f; });
  Plane spp(w, h, 1, 16.0f);
  spp.at(4, 4, 0) = 144;
  for (int c = 0; c < 3; ++c) {
    s.color.at(4, 4, c) = 15;
    s.halfA.at(4, 4, c) = 29;  // the outlier's samples all in half A
    s.halfB.at(4, 4, c) = 1;
    s.variance.at(4, 4, c) = 1.0f;
  }
  auto f = createFilter("box");
  f->setInput("color", s.color);
  f->setInput("variance", s.variance);
  f->setInput("halfA", s.halfA);
  f->setInput("halfB", s.halfB);
  f->setInput("spp", spp);
  f->setParameter("fireflies", 5);
  f->commit();
  f->execute();
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(f->output().at(4, 4, c), 9.0f) << c;
    EXPECT_GT(f->output().at(4, 4, c), 6.0f) << c;
    EXPECT_EQ(f->output().at(3, 4, c), s.color.at(3, 4, c)) << c;
  }
}

// Pearson correlation of a filter's estimated squared error (per pixel, the
// mean over channels) with the true squared error averaged over 5x5 pixels.
double estimateCorrelation(const RGBImage& out, const RGBImage& ref, const Plane& error) {
  const int w = out.width, h = out.height;
  std::vector<double> est, tru;
  for (int y = 2; y < h - 2; ++y)
    for (int x = 2; x < w - 2; ++x) {
      double e = 0, t = 0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          for (int c = 0; c < 3; ++c) {
            const double d = out.at(x + dx, y + dy, c) - ref.at(x + dx, y + dy, c);
            t += d * d;
          }
      for (int c = 0; c < 3; ++c) e += error.at(x, y, c);
      est.push_back(e / 3);
      tru.push_back(t / 75);
    }
  double me = 0, mt = 0;
  for (size_t i = 0; i < est.size(); ++i) me += est[i], mt += tru[i];
  me /= double(est.size()), mt /= double(tru.size());
  double se = 0, st = 0, sc = 0;
  for (size_t i = 0; i < est.size(); ++i) {
    se += (est[i] - me) * (est[i] - me);
    st += (tru[i] - mt) * (tru[i] - mt);
    sc += (est[i] - me) * (tru[i] - mt);
  }
  return sc / std::sqrt(se * st);
}

// The shared Cornell box at 128x128, 16 spp, against our own 1024-spp render:
// each filter must lower relMSE by a stated factor, and its error estimate must
// correlate with its true squared error (both over 5x5 pixels, Pearson r).
// Measured here: relMSE 1.29e-2 -> bilateral 3.1e-3 (4.2x), nlmeans 1.9e-3
// (6.8x), atrous 2.9e-3 (4.5x), auto 9.1e-4 (14.2x), nfor 9.1e-4 (14.2x),
// gaussian 7.8e-3 (1.6x); r = 0.93-0.94 for each, 0.90 for auto and nfor.
// The bounds sit below those factors (regressions fail, seed changes do not)
// and r > 0.5.
TEST(CornellFilters, LowerRelMSEAndEstimateTheirError) {
  const std::string path = sharedPath("scenes/cornell-box/scene.xml");
  SceneOverrides ov;
  ov.defines = {{"resx", "128"}, {"resy", "128"}};
  ov.rfilter = "box";
  auto scene = Scene::load(path, ov);
  const Film noisy = renderScene(*scene, "path", 16, 0, 1);
  const Film refFilm = renderScene(*scene, "path", 1024, 0, 2);
  const Image img = filmToImage(noisy, {});
  const RGBImage ref = filmMean(refFilm);
  const double input = relMSE(rgbOf(img, "noisy"), ref);
  const std::map<std::string, double> factor = {{"bilateral", 3},  {"nlmeans", 4}, {"atrous", 3},
                                                {"gaussian", 1.2}, {"auto", 4},    {"nfor", 4}};
  for (const auto& [name, minFactor] : factor) {
    const FilterResult r = runFilter(img, name, {}, "noisy");
    const RGBImage out = rgbOf(r.color);
    const double rel = relMSE(out, ref);
    const double corr = estimateCorrelation(out, ref, r.error);
    std::printf("cornell 128^2 16spp %-9s relMSE %.4g -> %.4g (%.1fx), error-estimate r = %.2f\n",
                name.c_str(), input, rel, input / rel, corr);
    EXPECT_LT(rel, input / minFactor) << name;
    EXPECT_GT(corr, 0.5) << name;
  }
  // nfor's regression windows on every second pixel (the default) lose
  // little against windows on every pixel: measured 9.12e-4 against 9.00e-4
  // here; the bound, within 5%, is chosen.
  const RGBImage nforOut = rgbOf(runFilter(img, "nfor", {}, "noisy").color);
  const double strided = relMSE(nforOut, ref);
  const double every = relMSE(rgbOf(runFilter(img, "nfor", {"stride=1"}, "noisy").color), ref);
  std::printf("cornell 128^2 16spp nfor stride 2 %.4g, stride 1 %.4g\n", strided, every);
  EXPECT_LT(strided, 1.05 * every);
  EXPECT_THROW(runFilter(img, "nfor", {"stride=5"}, "noisy"), Error);  // above the radius 4
  // Window weights in tiles of rows (tile_mb=1: two 64-row tiles here) give
  // the one-tile output up to rounding: a tile's patch distances are box-
  // summed from its own first row, so they differ in the last bits.
  // Measured 1.7e-9 apart (relMSE of one output against the other). The
  // bounds (1e-6, 1/1000 of nfor's error here, and 1% on the error) are
  // chosen: symmetric weights read one row off measured 3.1e-6 apart and
  // fail; tiles whose distances lack their r + f rows of margin measured
  // 2e-8 and pass, so this does not guard that margin. At 256^2 with 64-row
  // tiles both outputs measured 2.80e-4 (seed 1, against our 16384-spp render).
  const RGBImage tiledOut = rgbOf(runFilter(img, "nfor", {"tile_mb=1"}, "noisy").color);
  const double apart = relMSE(tiledOut, nforOut), tiled = relMSE(tiledOut, ref);
  std::printf("cornell 128^2 16spp nfor tiled %.4g, one tile %.4g, apart %.3g\n", tiled, strided,
              apart);
  EXPECT_LT(apart, 1e-6);
  EXPECT_NEAR(tiled, strided, 0.01 * strided);
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

// The shared scenes at 16 spp through `auto` and `nfor`, against the Tungsten
// references box-downsampled (veach-mis at depth 2, veach-bidir at depth 6):
// neither `auto` nor `nfor` may be worse than the unfiltered input, on any
// scene (Bitterli's NFOR takes veach-mis from 0.033 to 8.2); `nfor` must
// reach NFOR's published quality on veach-bidir (relMSE 0.029, Bitterli's
// implementation on Tungsten's own 16-spp render at 256^2), so veach-bidir is
// rendered at 256^2 too. Measured here: cornell 1.3e-2 -> auto 1.7e-3, nfor
// 1.7e-3; veach-mis 2.4e-2 -> auto 1.12e-2, nfor 1.16e-2; veach-bidir 256^2:
// 43 -> auto 0.0183, nfor 0.0183.
TEST(SharedScenesFilters, AutoAndNforNeverWorseAndNforMatchesNforOnBidir) {
  struct Case {
    std::string scene;
    int w, h, depth;
  };
  for (const Case& c : {Case{"cornell-box", 128, 128, 65}, Case{"veach-mis", 128, 72, 2},
                        Case{"veach-bidir", 256, 256, 6}}) {
    SceneOverrides ov;
    ov.defines = {{"resx", std::to_string(c.w)},
                  {"resy", std::to_string(c.h)},
                  {"max_depth", std::to_string(c.depth)}};
    ov.rfilter = "box";
    auto scene = Scene::load(sharedPath("scenes/" + c.scene + "/scene.xml"), ov);
    const Image img = filmToImage(renderScene(*scene, "path", 16, 0, 1), {});
    const std::string refPath = sharedPath("scenes/" + c.scene + "/TungstenRender.exr");
    const RGBImage full = rgbOf(readImage(refPath), refPath);
    const RGBImage ref = boxDownsample(full, full.width / c.w);
    const double input = relMSE(rgbOf(img, "input"), ref);
    std::map<std::string, double> rel;
    for (const char* f : {"auto", "nfor"}) {
      const FilterResult r = runFilter(img, f, {}, "input");
      rel[f] = relMSE(rgbOf(r.color), ref);
    }
    std::printf("%-12s 16spp: input %.4g, auto %.4g, nfor %.4g\n", c.scene.c_str(), input,
                rel["auto"], rel["nfor"]);
    EXPECT_LT(rel["auto"], input) << c.scene;
    EXPECT_LT(rel["nfor"], input) << c.scene;
    if (c.scene == "veach-bidir") {
      EXPECT_LT(rel["nfor"], 0.029);
    }
  }
}

TEST(SharedScenesFilters, EveryFilterRemovesBidirsFireflies) {
  // veach-bidir at 16 spp is heavy-tailed: caustic paths through the lamp's
  // glass leave isolated values hundreds of times their neighbours', and
  // they hold nearly all of the input's error. A filter must remove them,
  // not spread them (NL-means turned each into a square of its patch size):
  // every filter's relMSE on the whole image and on the reference's edges is
  // at least 10 times below its input's. Without the firefly clamp nlmeans
  // measured 9.2 and 2.2 times, atrous 1.1 and 1.2, gaussian 3.9 and 4.0;
  // with it every filter measures over 100 times. Deterministic (seed 1).
  ASSERT_TRUE(std::filesystem::exists(sharedPath("scenes/veach-bidir/scene.xml")))
      << sharedMissing(sharedPath("scenes/veach-bidir/scene.xml"));
  SceneOverrides ov;
  ov.defines = {{"resx", "256"}, {"resy", "256"}, {"max_depth", "6"}};
  ov.rfilter = "box";
  auto scene = Scene::load(sharedPath("scenes/veach-bidir/scene.xml"), ov);
  const Image img = filmToImage(renderScene(*scene, "path", 16, 0, 1), {});
  const std::string refPath = sharedPath("scenes/veach-bidir/TungstenRender.exr");
  const RGBImage full = rgbOf(readImage(refPath), refPath);
  const RGBImage ref = boxDownsample(full, full.width / 256);
  const RegionMasks masks = regionMasks(ref);
  const RGBImage in = rgbOf(img, "input");
  const double wholeIn = relMSE(in, ref), edgeIn = relMSE(in, ref, masks.edges);
  for (const std::string& f : filterNames()) {
    if (f == "box") continue;
    const RGBImage out = rgbOf(runFilter(img, f, {}, "input").color);
    const double whole = relMSE(out, ref), edge = relMSE(out, ref, masks.edges);
    std::printf("veach-bidir 16 spp %-9s relMSE %.4g (input %.4g), edges %.4g (input %.4g)\n",
                f.c_str(), whole, wholeIn, edge, edgeIn);
    EXPECT_LT(10 * whole, wholeIn) << f;
    EXPECT_LT(10 * edge, edgeIn) << f;
  }
}

// nfor with its coarse scale on images of odd size (the last row and column
// have no 2x2 box of their own): with identical halves (zero variance) it
// gives back the input, and on a noisy horizontal gradient (a wall's falloff,
// which no feature carries) it leaves less error than nfor without it. The
// image is fixed (hashed Gaussian noise), so the comparison is
// deterministic. Without the screen offsets among the coarse pass's
// regressors it failed: MSE 1.11e-4 against 9.46e-5 without the coarse
// scale, the error at the borders, where the coarse windows are one-sided.
TEST(CoarseScale, NforWithItGivesBackExactInputAndFollowsAGradient) {
  Synthetic exact = makeSynthetic(
      45, 31, 0.0f, [](int x, int y) { return 0.1f + 0.03f * float((x * 7 + y * 13) % 11); },
      [](int, int) { return 0.7f; });
  auto f = make("nfor", exact, {{"coarse", 1}});
  ASSERT_TRUE(f->execute());
  for (size_t i = 0; i < exact.color.data.size(); ++i)
    ASSERT_NEAR(f->output().data[i], exact.color.data[i], 1e-5f) << i;
  Synthetic noisy = makeSynthetic(
      45, 31, 0.01f, [](int x, int) { return 0.3f + 0.004f * float(x); },
      [](int, int) { return 0.7f; });
  double err[2];
  for (int coarse = 0; coarse < 2; ++coarse) {
    auto g = make("nfor", noisy, {{"coarse", coarse}});
    ASSERT_TRUE(g->execute());
    for (float v : g->output().data) ASSERT_TRUE(std::isfinite(v));
    for (float v : g->errorEstimate().data) ASSERT_TRUE(std::isfinite(v) && v >= 0);
    err[coarse] = mse(g->output(), noisy.clean);
  }
  std::printf("noisy gradient 45x31: nfor MSE %.4g, with the coarse scale %.4g (input %.4g)\n",
              err[0], err[1], mse(noisy.color, noisy.clean));
  EXPECT_LT(err[1], err[0]);
}

// A cluster of fireflies (3x3 pixels, each with one outlier sample in half
// A): every pixel of it has bright neighbours, so the fine clamp takes it for
// a feature and keeps it, and nfor spreads it. At the coarse scale it is one
// outlier among its coarse neighbours: the coarse filter, given the colour
// before the fine clamp, clamps it there, and what it removed raises the
// error estimate. Measured in the test output; with the coarse filter fed
// the fine clamp's output and no clamp of its own (the first version) it
// failed.
TEST(CoarseScale, AClusterOfFirefliesIsClampedAtTheCoarseScale) {
  Synthetic s = makeSynthetic(
      32, 32, 0.0004f, [](int, int) { return 0.5f; }, [](int, int) { return 0.7f; });
  for (int y = 14; y < 17; ++y)
    for (int x = 14; x < 17; ++x)
      for (int c = 0; c < 3; ++c) {
        s.halfA.at(x, y, c) += 40;
        s.color.at(x, y, c) += 20;
        s.variance.at(x, y, c) = 400;  // of the mean, for one sample in 16 at +320
      }
  double excess[2], err[2];
  for (int coarse = 0; coarse < 2; ++coarse) {
    auto f = make("nfor", s, {{"coarse", coarse}});
    ASSERT_TRUE(f->execute());
    excess[coarse] = err[coarse] = 0;
    for (int y = 8; y < 23; ++y)
      for (int x = 8; x < 23; ++x) {
        excess[coarse] += f->output().at(x, y, 1) - 0.5;
        err[coarse] += f->errorEstimate().at(x, y, 1);
      }
  }
  std::printf(
      "firefly cluster: excess energy %.4g without the coarse scale, %.4g with it; "
      "error estimates %.4g and %.4g (input excess %.4g)\n",
      excess[0], excess[1], err[0], err[1], 9 * 20.0);
  EXPECT_LT(excess[1], 0.5 * excess[0]);
  EXPECT_GT(err[1], err[0]);
}

// nfor's coarse scale: inputs are downsampled as means, variances of the
// mean and counts; a change moves a flat region toward the coarse output by
// the gain, times the likeness of C and D; a coarse value far from the fine
// mean is not taken, and a fine pixel unlike every coarse pixel near it
// takes only its like neighbours' changes.
TEST(CoarseScale, DownsamplesMeansVariancesAndCounts) {
  std::map<std::string, Plane> in;
  in["color"] = Plane(4, 2, 3);
  in["variance"] = Plane(4, 2, 3);
  in["spp"] = Plane(4, 2, 1);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      for (int c = 0; c < 3; ++c) {
        in["color"].at(x, y, c) = float(x + 4 * y);
        in["variance"].at(x, y, c) = 2;
      }
      in["spp"].at(x, y, 0) = 16;
    }
  std::map<std::string, Plane> out;
  for (const auto& [name, p] : in) out[name] = downsampleInput(name, p);
  ASSERT_EQ(out.at("color").width, 2);
  ASSERT_EQ(out.at("color").height, 1);
  EXPECT_FLOAT_EQ(out.at("color").at(0, 0, 0), (0 + 1 + 4 + 5) / 4.0f);
  EXPECT_FLOAT_EQ(out.at("color").at(1, 0, 2), (2 + 3 + 6 + 7) / 4.0f);
  EXPECT_FLOAT_EQ(out.at("variance").at(1, 0, 1), 4 * 2 / 16.0f);
  EXPECT_FLOAT_EQ(out.at("spp").at(0, 0, 0), 64);
}

TEST(CoarseScale, MovesLikePixelsByTheGainAndKeepsUnlikeOnes) {
  const int W = 16, H = 16;
  const float g = 0.8f;
  Plane out(W, H, 3, 1.0f), error(W, H, 3, 3.0f);
  // A bright block in the right half's top corner; the rest is flat at 1.
  for (int y = 0; y < 4; ++y)
    for (int x = 12; x < 16; ++x)
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = 100;
  // The coarse output is 1.1 where the fine one is flat (its noise at a
  // coarser scale), and 60 over the block: a blur the fine mean is far from.
  Plane coarse(W / 2, H / 2, 3, 1.1f), coarseError(W / 2, H / 2, 3, 1.0f);
  for (int y = 0; y < 2; ++y)
    for (int x = 6; x < 8; ++x)
      for (int c = 0; c < 3; ++c) coarse.at(x, y, c) = 60;
  const Plane fine = out;
  Plane clampError;
  addCoarseScale(coarse, coarseError, Plane(), Plane(W / 2, H / 2, 3, 3.0f), g, {}, {}, out, error,
                 clampError);
  EXPECT_EQ(clampError.data, Plane(W, H, 3).data);
  // Each coarse neighbour's likeness of C and D: exp(-3 (C - D)^2 /
  // (0.4^2 (C^2 + D^2 + 0.01) + e_D)), e_D = 3 here.
  const auto like = [](float c, float d) {
    return std::exp(-3 * (c - d) * (c - d) / (0.16f * (c * c + d * d + 0.01f) + 3));
  };
  // Flat: the four coarse neighbours alike, C 10% above D.
  EXPECT_NEAR(out.at(2, 8, 0), 1 + like(1.1f, 1) * g * 0.1f, 1e-5f);
  EXPECT_NEAR(error.at(2, 8, 0), 3 + like(1.1f, 1) * g * (1 - 3), 1e-5f);
  // The block's coarse value is 40% off its fine mean, far beyond D's
  // error: it moves by a ninth of g (60 - 100).
  EXPECT_NEAR(out.at(13, 1, 0), 100 + like(60, 100) * g * (60 - 100), 1e-3f);
  EXPECT_LT(100 - out.at(13, 1, 0), 0.12f * g * 40);
  // The flat pixel beside it, whose coarse neighbours include the block,
  // takes only its like neighbours' change (the block's would make it
  // negative).
  EXPECT_GT(out.at(11, 1, 0), 1.0f);
  EXPECT_LE(out.at(11, 1, 0), 1 + g * 0.1f + 1e-5f);
  // A coarse estimate above the fine one does not raise the fine
  // estimate; what the coarse clamp removed comes apart, g times its square.
  Plane o2 = fine, e2(W, H, 3, 3.0f), removed(W / 2, H / 2, 3, 0.0f);
  removed.at(1, 4, 0) = 2;
  addCoarseScale(coarse, Plane(W / 2, H / 2, 3, 9.0f), removed, Plane(W / 2, H / 2, 3, 3.0f), g, {},
                 {}, o2, e2, clampError);
  EXPECT_EQ(e2.data, Plane(W, H, 3, 3.0f).data);
  EXPECT_EQ(clampError.at(6, 6, 1), 0.0f);
  EXPECT_GT(clampError.at(2, 8, 0), 0.0f);
  EXPECT_LE(clampError.at(2, 8, 0), g * 4 + 1e-5f);
}

}  // namespace
}  // namespace kiln::test
