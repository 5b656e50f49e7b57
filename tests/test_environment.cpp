// Environment emitters: the envmap's importance sampling against its density
// (chi-squared, 1e-3), Mitsuba's orientation, and a convex diffuse object under
// uniform light (it reflects albedo x L exactly: every point sees the whole
// sky) for every integrator, with `constant` and with a constant `envmap`;
// significance 1e-3 per render over its 64 pixels (Sidak).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "render/core/error.h"
#include "render/core/hash.h"
#include "render/io/image_io.h"
#include "render/lights/environment.h"
#include "tests/direction_chi2.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

std::vector<float> syntheticMap(int w, int h) {
  std::vector<float> rgb(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(size_t(y) * w + x) * 3 + c] =
            0.05f + float((x * 7 + y * 3) % 5) + (x == 3 && y == 2 ? 40.0f : 0.0f) + 0.1f * c;
  return rgb;
}

TEST(EnvironmentMap, SamplingFitsThePdf) {
  const auto T = Transform::rotate(Vec3(1, 2, 0), 35);
  EnvironmentMap env(syntheticMap(16, 8), 16, 8, T);
  DirectionChi2 t;
  t.subdiv = 32;
  int dof = 0;
  const double p = t.pValue(
      1000000,
      [&](size_t i, Vec3& d) {
        const uint64_t h = hash4(5, i, 0, 0);
        float pdf;
        return env.sample({toUnitFloat(h), toUnitFloat(mix64(h))}, d, pdf);
      },
      [&](const Vec3& d) { return double(env.pdf(d)); }, &dof);
  EXPECT_GT(p, 1e-3) << "dof " << dof;
}

TEST(EnvironmentMap, FollowsMitsubasOrientation) {
  EnvironmentMap env(syntheticMap(16, 8), 16, 8, Transform());
  const Vec3 center = env.uvToDirection({0.5f, 0.5f});
  EXPECT_NEAR(center.z, 1, 1e-6);  // the image centre looks down +z
  const Vec3 quarter = env.uvToDirection({0.25f, 0.5f});
  EXPECT_NEAR(quarter.x, 1, 1e-6);
  EXPECT_NEAR(env.uvToDirection({0.3f, 0.0f}).y, 1, 1e-6);  // top row is +y
  for (Vec2 uv : {Vec2{0.1f, 0.3f}, Vec2{0.8f, 0.9f}}) {
    const Vec2 back = env.directionToUV(env.uvToDirection(uv));
    EXPECT_NEAR(back.x, uv.x, 1e-5);
    EXPECT_NEAR(back.y, uv.y, 1e-5);
  }
}

// Le is Mitsuba 3's bilinear lookup: texel centres along phi (the seam
// interpolating the last column with the first), rows from pole to pole
// along theta.
TEST(EnvironmentMap, LeInterpolatesAsMitsuba3) {
  const int w = 8, h = 5;
  std::vector<float> rgb(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) rgb[(size_t(y) * w + x) * 3 + c] = float(10 * y + x + c);
  const EnvironmentMap env(rgb, w, h, Transform());
  auto le = [&](float u, float v) { return env.Le(env.uvToDirection({u, v})).x; };
  EXPECT_NEAR(le(2.5f / w, 0.5f), 22, 1e-3);                // row 2 at v = 2 / 4, texel 2's centre
  EXPECT_NEAR(le(3.0f / w, 0.5f), 22.5f, 1e-3);             // halfway between texels 2 and 3
  EXPECT_NEAR(le(2.5f / w, 0.625f), 27, 1e-3);              // halfway between rows 2 and 3
  EXPECT_NEAR(le(0.01f / w, 0.25f), 10 + 7 * 0.49f, 1e-3);  // across the seam: 7 and 0
}

// A map dark but for one texel: the importance-sampled estimate of the
// integral of Le (Le / pdf, 2e5 samples) equals its quadrature (z-test at
// 1e-3): sampling reaches everywhere the interpolation spreads the texel to.
TEST(EnvironmentMap, SamplingCoversTheInterpolatedRadiance) {
  const int w = 16, h = 8;
  std::vector<float> rgb(size_t(w) * h * 3, 0.0f);
  for (int c = 0; c < 3; ++c) rgb[(size_t(3) * w + 5) * 3 + c] = 100;
  const EnvironmentMap env(rgb, w, h, Transform::rotate(Vec3(0.3f, 1, 0.2f), 40));
  Welford est;
  for (size_t i = 0; i < 200000; ++i) {
    const uint64_t k = hash4(17, i, 0, 0);
    Vec3 d;
    float pdf = 0;
    est.add(env.sample({toUnitFloat(k), toUnitFloat(mix64(k))}, d, pdf) ? env.Le(d).x / pdf : 0.0);
  }
  // Quadrature over the sphere in (u, v): dw = 2 pi^2 sin(theta) du dv.
  double quad = 0;
  const int n = 2000;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < 2 * n; ++i) {
      const Vec2 uv{(i + 0.5f) / (2 * n), (j + 0.5f) / n};
      quad += env.Le(env.uvToDirection(uv)).x * std::sin(kPi * uv.y);
    }
  quad *= 2 * kPi * kPi / (2.0 * n * n);
  EXPECT_GT(quad, 0);
  EXPECT_LT(std::abs(est.mean - quad) / std::sqrt(est.varianceOfMean()), normalCritical(1e-3))
      << est.mean << " vs " << quad;
}

std::string skyScene(const std::string& emitter) {
  return R"(<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="30"/>
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
      <rfilter type="box"/></film></sensor>
  <shape type="sphere"><float name="radius" value="1"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape>
  )" + emitter +
         "</scene>";
}

class UniformSky : public testing::TestWithParam<std::string> {};

TEST_P(UniformSky, ConvexDiffuseObjectReflectsAlbedoTimesSky) {
  const auto dir = std::filesystem::temp_directory_path() / "kiln_test_sky";
  std::filesystem::create_directories(dir);
  {
    Film flat(4, 2);
    PathSample s;
    s.L = Color(2);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 4; ++x) flat.add(x, y, 0, s);
    writeFilmEXR(flat, (dir / "sky.exr").string(), {});
  }
  for (const std::string& emitter :
       {std::string(R"(<emitter type="constant"><rgb name="radiance" value="2"/></emitter>)"),
        std::string(
            R"(<emitter type="envmap"><string name="filename" value="sky.exr"/>)"
            R"(<transform name="to_world"><rotate y="1" angle="40"/></transform></emitter>)")}) {
    auto scene = Scene::fromString(skyScene(emitter), dir.string());
    Film film = renderScene(*scene, GetParam(), GetParam() == "naive" ? 16384 : 4096);
    const double zc = normalCritical(sidak(1e-3, 64));
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        Hit hit;
        const bool onSphere =
            scene->intersect(scene->camera().generateRay(x + 0.5f, y + 0.5f), hit);
        const PixelStats& p = film.pixel(x, y);
        const double v = p.varianceOfMean(0);
        // Pixels the sphere's outline crosses mix the two values: skip them.
        bool mixed = false;
        for (int j = 0; j <= 8 && !mixed; ++j)
          for (int i = 0; i <= 8 && !mixed; ++i) {
            Hit h2;
            mixed = scene->intersect(scene->camera().generateRay(x + i / 8.0f, y + j / 8.0f), h2) !=
                    onSphere;
          }
        if (mixed) continue;
        const double expected = onSphere ? 1.0 : 2.0;
        if (v == 0) {
          EXPECT_NEAR(p.mean[0], expected, 1e-5);
          continue;
        }
        EXPECT_LT(std::abs(p.mean[0] - expected) / std::sqrt(v), zc)
            << emitter << " pixel " << x << "," << y << " mean " << p.mean[0];
      }
  }
}

INSTANTIATE_TEST_SUITE_P(AllIntegrators, UniformSky,
                         testing::Values("naive", "emit-reflect", "bsdf", "nee", "path", "bdpt"),
                         integratorParamName);

TEST(EnvironmentMap, BadInputIsAClearError) {
  try {
    Scene::fromString(skyScene(R"(<emitter type="envmap">
<string name="filename" value="missing.exr"/></emitter>)"),
                      ".");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("<string>:9:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.exr"), std::string::npos) << e.what();
  }
  const auto dir = std::filesystem::temp_directory_path() / "kiln_test_sky_bad";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "notanimage.exr") << "this is not an image";
  EXPECT_THROW(Scene::fromString(skyScene(R"(<emitter type="envmap"><string name="filename" )"
                                          R"(value="notanimage.exr"/></emitter>)"),
                                 dir.string()),
               Error);
  EXPECT_THROW(Scene::fromString(skyScene(R"(<emitter type="sunsky"/>)"), "."), Error);
}

}  // namespace
}  // namespace kiln::test
