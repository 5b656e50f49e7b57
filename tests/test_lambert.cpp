// A one-sided rectangular light over a diffuse plane: the radiance leaving the
// plane at x is (rho/pi) E(x), with the irradiance E from Lambert's formula for
// a polygon, E = L/2 * |sum_i theta_i (n . unit(v_i x v_(i+1)))|, computed here
// in double. Rays are shot straight down at 16 points; each of the five
// estimators must agree at a family-wise level of 1e-3 over the 16 x 3 tests
// (Sidak).
#include <gtest/gtest.h>

#include <cmath>

#include "render/samplers/sampler.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

struct LambertCase {
  std::string integrator, sampler;
};

void PrintTo(const LambertCase& c, std::ostream* os) {
  *os << c.integrator << " " << c.sampler;
}

class PolygonLight : public testing::TestWithParam<LambertCase> {};

TEST_P(PolygonLight, MatchesLambertsFormula) {
  auto scene = sceneFromString(polygonLightScene(
      R"(<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/>
    <integer name="height" value="4"/></film></sensor>)"));
  const std::vector<D3> corners = polygonLightCorners();
  const std::string name = GetParam().integrator;
  auto integrator = createIntegrator(name, scene->integratorNode());
  const auto& rayIntegrator = dynamic_cast<const RayIntegrator&>(*integrator);
  const double zCrit = normalCritical(sidak(1e-3, 16 * 3));
  const int n = name == "naive" || name == "emit-reflect" ? 200000 : 20000;
  auto sampler = createSampler(GetParam().sampler, 1, n);
  uint32_t point = 0;
  for (double px : {-1.2, -0.2, 0.4, 1.5})
    for (double py : {-1.0, -0.3, 0.1, 0.9}) {
      const double E = lambertIrradiance({px, py, 0}, {0, 0, 1}, corners);
      Welford w[3];
      uint64_t rays = 0;
      for (int s = 0; s < n; ++s) {
        sampler->startSample(point, uint64_t(s));
        Ray r;
        r.o = Vec3(float(px), float(py), 0.5f);
        r.d = Vec3(0, 0, -1);
        const PathSample ps = rayIntegrator.sample(*scene, r, *sampler, rays);
        for (int c = 0; c < 3; ++c) w[c].add(ps.L[c]);
      }
      for (int c = 0; c < 3; ++c) {
        const double expected = 0.6 / M_PI * E * (c + 1);
        const double z = (w[c].mean - expected) / std::sqrt(w[c].varianceOfMean());
        EXPECT_LT(std::abs(z), zCrit) << "at (" << px << ", " << py << ") channel " << c << ": "
                                      << w[c].mean << " vs " << expected;
      }
      ++point;
    }
}

INSTANTIATE_TEST_SUITE_P(
    AllIntegrators, PolygonLight,
    testing::Values(LambertCase{"naive", "independent"}, LambertCase{"emit-reflect", "independent"},
                    LambertCase{"bsdf", "independent"}, LambertCase{"nee", "independent"},
                    LambertCase{"path", "independent"}, LambertCase{"nee", "stratified"},
                    LambertCase{"path", "stratified"}, LambertCase{"nee", "lhs"},
                    LambertCase{"path", "lhs"}, LambertCase{"nee", "sobol"},
                    LambertCase{"path", "sobol"}),
    [](const testing::TestParamInfo<LambertCase>& i) {
      std::string n = i.param.integrator + "_" + i.param.sampler;
      for (char& c : n)
        if (c == '-') c = '_';
      return n;
    });

}  // namespace
}  // namespace kiln::test
