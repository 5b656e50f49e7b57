// White furnace: the camera inside a closed cube whose diffuse walls have albedo
// a and emit 1. Every path gains a factor a per bounce, so every pixel is
// sum_k a^k: 1/(1-a) with max_depth -1, 1 + a + a^2 with max_depth 3.
//
// Which albedos each estimator is tested at, and why: a z-test needs a finite
// variance, and the sample variance it divides by must itself be well behaved,
// so we test where the estimator's 4th moment is finite too. Per bounce the
// k-th moment grows by p_reflect^(1-k) * E[(2 a cos)^k] = p^(1-k) (2a)^k / (k+1)
// for uniform hemisphere directions:
//   naive (p = 1/2):         k=2: 8a^2/3 < 1 <=> a < 0.61; k=4: 25.6 a^4 < 1 <=> a < 0.44
//   emit-reflect (p = 0.1):  k=2: 13.3 a^2 < 1 <=> a < 0.27; k=4: 3200 a^4 < 1 <=> a < 0.13
// so naive is tested at a = 0.4 and emit-reflect at a = 0.1 with unlimited depth.
// bsdf, nee and path sample the cosine exactly (weight a per bounce, bounded),
// so they are tested at a = 0.5 and 0.8, with 16384 spp because Russian
// roulette skews their samples (see InsideSphere below). With max_depth 3 every moment of every
// estimator is finite, so all five are tested at a = 0.5 there.
//
// Significance: per test, a family-wise level of 1e-3 over the 64 pixels (Sidak),
// plus a pooled z-test of the image mean at 1e-3.
#include <gtest/gtest.h>

#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

struct FurnaceCase {
  std::string integrator;
  double albedo;
  int maxDepth;
  int spp;
  std::string integratorExtra = "";
  std::string sampler = "independent";
};

void PrintTo(const FurnaceCase& c, std::ostream* os) {
  *os << c.integrator << " a=" << c.albedo << " max_depth=" << c.maxDepth << " spp=" << c.spp
      << " sampler=" << c.sampler << (c.integratorExtra.empty() ? "" : " rr=threshold");
}

std::string caseName(const testing::TestParamInfo<FurnaceCase>& info) {
  std::string n =
      info.param.integrator + "_a" + std::to_string(int(info.param.albedo * 100)) + "_depth" +
      (info.param.maxDepth < 0 ? std::string("inf") : std::to_string(info.param.maxDepth));
  if (!info.param.integratorExtra.empty()) n += "_rrthreshold";
  if (info.param.sampler != "independent") n += "_" + info.param.sampler;
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

class Furnace : public testing::TestWithParam<FurnaceCase> {};

TEST_P(Furnace, EveryPixelMatchesTheGeometricSeries) {
  const FurnaceCase& fc = GetParam();
  double expected = 0;
  if (fc.maxDepth < 0) {
    expected = 1 / (1 - fc.albedo);
  } else {
    for (int k = 0; k < fc.maxDepth; ++k) expected += std::pow(fc.albedo, k);
  }
  auto scene = sceneFromString(furnaceScene(fc.albedo, 1.0, fc.maxDepth, fc.integratorExtra));
  Film film = renderScene(*scene, fc.integrator, fc.spp, 0, 0, fc.sampler);
  const size_t P = size_t(film.width()) * film.height();
  const double zCrit = normalCritical(sidak(1e-3, P));
  double sumMean = 0, sumVar = 0;
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x) {
      const PixelStats& p = film.pixel(x, y);
      ASSERT_EQ(p.n, uint32_t(fc.spp));
      const double v = p.varianceOfMean(0);
      if (v == 0) {
        // A zero-variance estimator (cosine sampling with a depth limit and no
        // roulette gives exactly 1 + a + a^2): it must be exact, to float rounding.
        EXPECT_NEAR(p.mean[0], expected, 1e-6 * expected);
        sumMean += p.mean[0];
        continue;
      }
      const double z = (p.mean[0] - expected) / std::sqrt(v);
      EXPECT_LT(std::abs(z), zCrit)
          << "pixel " << x << "," << y << " mean " << p.mean[0] << " expected " << expected;
      // Grey walls: the three channels carry the same samples.
      EXPECT_EQ(p.mean[0], p.mean[2]);
      sumMean += p.mean[0];
      sumVar += v;
    }
  const double pooled = sumMean / double(P), pooledSd = std::sqrt(sumVar) / double(P);
  if (sumVar > 0) {
    EXPECT_LT(std::abs(pooled - expected) / pooledSd, normalCritical(1e-3))
        << "image mean " << pooled << " +- " << pooledSd << ", expected " << expected;
  }
  EXPECT_EQ(film.rejectedSamples(), 0u);
}

INSTANTIATE_TEST_SUITE_P(
    AllIntegrators, Furnace,
    testing::Values(
        FurnaceCase{"naive", 0.4, -1, 4096}, FurnaceCase{"emit-reflect", 0.1, -1, 4096},
        FurnaceCase{"bsdf", 0.5, -1, 16384}, FurnaceCase{"bsdf", 0.8, -1, 16384},
        FurnaceCase{"path", 0.5, -1, 16384}, FurnaceCase{"path", 0.8, -1, 16384},
        FurnaceCase{"naive", 0.5, 3, 4096}, FurnaceCase{"emit-reflect", 0.5, 3, 4096},
        FurnaceCase{"bsdf", 0.5, 3, 1024}, FurnaceCase{"path", 0.5, 3, 1024},
        // The lecture's roulette: below weight 0.1, continue with probability w/0.1.
        FurnaceCase{"bsdf", 0.8, -1, 16384, R"(<string name="rr_mode" value="threshold"/>)"},
        FurnaceCase{"path", 0.8, -1, 16384, R"(<string name="rr_mode" value="threshold"/>)"},
        FurnaceCase{"bdpt", 0.5, -1, 4096}, FurnaceCase{"bdpt", 0.5, 3, 1024},
        // Every sampler, with and without a depth limit.
        FurnaceCase{"path", 0.5, -1, 4096, "", "stratified"},
        FurnaceCase{"path", 0.5, -1, 4096, "", "lhs"},
        FurnaceCase{"path", 0.5, -1, 4096, "", "sobol"},
        FurnaceCase{"path", 0.5, 3, 1024, "", "stratified"},
        FurnaceCase{"path", 0.5, 3, 1024, "", "lhs"},
        FurnaceCase{"path", 0.5, 3, 1024, "", "sobol"},
        FurnaceCase{"bdpt", 0.5, -1, 1024, "", "sobol"}),
    caseName);

// Rays leave surfaces robustly far from the origin too: the same furnace,
// 100 units across, placed 10^5 units away (a float ulp there is 0.008). A
// leak or a self-intersection would break the exact answer 1/(1-a) = 2.
TEST(FurnaceFarAway, NoLeaksOrAcne) {
  const std::string xml = R"(<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="90"/>
    <transform name="to_world">
      <lookat origin="100000, -50000, 20000" target="100001, -49999, 20001"/>
    </transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="cube">
    <transform name="to_world"><scale value="50"/><rotate x="1" y="1" angle="30"/>
      <translate x="100000" y="-50000" z="20000"/></transform>
    <boolean name="flip_normals" value="true"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="1"/></emitter>
  </shape>
  <shape type="sphere">
    <point name="center" x="100020" y="-50010" z="20005"/><float name="radius" value="10"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="1"/></emitter>
  </shape>
</scene>)";
  auto scene = sceneFromString(xml);
  Film film = renderScene(*scene, "path", 16384);
  const double zCrit = normalCritical(sidak(1e-3, 64));
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const PixelStats& p = film.pixel(x, y);
      const double z = (p.mean[0] - 2.0) / std::sqrt(p.varianceOfMean(0));
      EXPECT_LT(std::abs(z), zCrit) << "pixel " << x << "," << y << " mean " << p.mean[0];
    }
}

// A camera inside a closed sphere (flip_normals) with albedo a emitting e:
// L = e / (1 - a) everywhere. kd = 0.5 emitting 0.5 gives 1. The sphere has no
// edges, so here nee's light estimate is bounded (from inside, area sampling
// gives every light sample the same weight a * e) and nee can be tested; its
// estimator is the furnace one for a = 0.8 too. Same levels as above.
struct SphereCase {
  std::string integrator;
  double albedo, emit;
  int spp = 32768;
};

void PrintTo(const SphereCase& c, std::ostream* os) {
  *os << c.integrator << " a=" << c.albedo << " emit=" << c.emit;
}

class InsideSphere : public testing::TestWithParam<SphereCase> {};

TEST_P(InsideSphere, SeesTheGeometricSeries) {
  const SphereCase& sc = GetParam();
  auto scene = sceneFromString(insideSphereScene(sc.albedo, sc.emit, 8));
  // Russian roulette makes these samples very skewed: after 5 bounces at
  // a = 0.5 only 1 in 32 paths survives, and the survivors carry the rest of
  // the mean. The z-test needs many survivors per pixel for its normal
  // approximation and for the sample variance to be trustworthy (at 1024 spp,
  // ~32 survivors, it was not), so each pixel gets 32768 samples; bdpt, whose
  // light subpaths and connections make its passes far less skewed, 8192.
  const int spp = sc.spp;
  const double expected = sc.emit / (1 - sc.albedo);
  Film film = renderScene(*scene, sc.integrator, spp);
  const double zCrit = normalCritical(sidak(1e-3, 64));
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const PixelStats& p = film.pixel(x, y);
      const double z = (p.mean[1] - expected) / std::sqrt(p.varianceOfMean(1));
      EXPECT_LT(std::abs(z), zCrit)
          << "pixel " << x << "," << y << " mean " << p.mean[1] << " expected " << expected;
    }
}

// naive and emit-reflect are covered by the cube: at kd 0.5 naive's 4th
// moment and emit-reflect's variance are infinite (see the top of this file).
INSTANTIATE_TEST_SUITE_P(Integrators, InsideSphere,
                         testing::Values(SphereCase{"bsdf", 0.5, 0.5}, SphereCase{"nee", 0.5, 0.5},
                                         SphereCase{"path", 0.5, 0.5}, SphereCase{"nee", 0.8, 1.0},
                                         SphereCase{"path", 0.8, 1.0},
                                         SphereCase{"bdpt", 0.5, 0.5, 8192}),
                         [](const testing::TestParamInfo<SphereCase>& i) {
                           return i.param.integrator + "_a" +
                                  std::to_string(int(i.param.albedo * 100));
                         });

}  // namespace
}  // namespace kiln::test
