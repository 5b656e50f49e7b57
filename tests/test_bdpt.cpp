// The bidirectional path tracer: its MIS weights over every strategy sum to 1
// on random paths (and equal the weights computed from the path's geometry
// alone), and its images agree with path tracing's pixel by pixel on the
// Cornell box and a mixed scene with glass and a tent filter, and a polygon
// light matches Lambert's formula (veach-mis, four lights, is against its
// reference in test_real_scenes.cpp).
#include <gtest/gtest.h>

#include <map>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

#include "render/core/error.h"
#include "render/core/hash.h"
#include "render/film/film.h"
#include "render/integrators/bdpt.h"
#include "render/integrators/mlt.h"
#include "render/integrators/renderer.h"
#include "render/integrators/shading.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

// A box with a diffuse floor, a rough metal wall, a glass sphere (delta
// lobes), a rectangular light and a spherical one (whose NEE samples a
// visible cone, not its area).
std::unique_ptr<Scene> mixedScene(const SceneOverrides& ov = {}) {
  return Scene::load(std::string(KILN_SOURCE_DIR) + "/tests/scenes/bdpt-mixed.xml", ov);
}

// A camera walk of `want` hits by BSDF sampling from `ray`; fewer when it
// escapes or a lobe cannot be sampled.
std::vector<PathVertexInput> cameraWalk(const Scene& scene, Ray ray, int want, Sampler& sampler) {
  std::vector<PathVertexInput> hits;
  while (int(hits.size()) < want) {
    Hit hit;
    if (!scene.intersect(ray, hit)) break;
    const ShadingPoint sp(hit, ray.d);
    PathVertexInput v{hit.p, hit.ng, hit.ns, sp.bsdf, nullptr, false};
    BSDFSample bs;
    const float uLobe = sampler.get1D();
    if (int(hits.size()) + 1 < want) {
      if (!sp.bsdf->sample(sp.woLocal, uLobe, sampler.get2D(), bs, hit.uv)) break;
      v.delta = bs.delta;
    }
    hits.push_back(v);
    if (int(hits.size()) == want) break;
    ray = spawnRay(hit, sp.frame.toWorld(bs.wi));
  }
  return hits;
}

// Only paths that carry light: a density that is zero because the light
// faces away or a BSDF does not scatter that way comes with zero
// throughput, and the integrator (like pbrt) does not tell such zeros from
// delta lobes'.
bool carriesLight(const std::vector<PathVertexInput>& path) {
  const int n = int(path.size());
  if (!(dot(path[0].ng, path[1].p - path[0].p) > 0)) return false;
  for (int i = 1; i + 1 < n; ++i) {
    if (path[i].delta) continue;
    const Frame f(path[i].ns);
    const Vec3 wo = f.toLocal(normalize(path[i + 1].p - path[i].p));
    const Vec3 wi = f.toLocal(normalize(path[i - 1].p - path[i].p));
    if (isBlack(path[i].bsdf->eval(wo, wi)) || !(path[i].bsdf->pdf(wo, wi) > 0) ||
        !(path[i].bsdf->pdf(wi, wo) > 0))
      return false;
  }
  return true;
}

TEST(Bdpt, MisWeightsOfEveryStrategySumToOne) {
  auto scene = mixedScene();
  auto sampler = createSampler("independent", 7, 1);
  const PerspectiveCamera& cam = scene->camera();
  int checked = 0, withDelta = 0;
  double worst = 0, worstVsDefinition = 0;
  for (uint32_t trial = 0; trial < 20000; ++trial) {
    sampler->startSample(trial, 0);
    const Vec2 u = sampler->get2D();
    const float fx = u.x * float(scene->width()), fy = u.y * float(scene->height());
    const FilmSample film{int(fx), int(fy), fx, fy};
    const int want = 1 + int(trial % 5);
    const std::vector<PathVertexInput> hits =
        cameraWalk(*scene, cam.generateRay(fx, fy), want, *sampler);
    if (int(hits.size()) < want || hits.back().bsdf->isDelta()) continue;
    // Close it on the light.
    EmissionSample es;
    const float a = sampler->get1D(), b = sampler->get1D();
    const Vec2 c = sampler->get2D(), d = sampler->get2D();
    ASSERT_TRUE(scene->sampleEmission(a, b, c, d, es));
    std::vector<PathVertexInput> path{{es.p, es.n, es.n, nullptr, es.light, false}};
    for (auto it = hits.rbegin(); it != hits.rend(); ++it) path.push_back(*it);
    path.push_back({cam.position(), cam.viewAxis(), cam.viewAxis(), nullptr, nullptr, false});
    if (!carriesLight(path)) continue;
    const int n = int(path.size());
    const std::vector<double> reference = misWeightsOfPath(*scene, path, film);
    double sum = 0;
    for (int s = 0; s < n; ++s) {
      const bool valid =
          s == 0 || ((s - 1 == 0 || !path[s - 1].delta) && (s == n - 1 || !path[s].delta));
      if (!valid) continue;
      const double w = misWeightAsIntegrated(*scene, path, s, film);
      EXPECT_TRUE(std::isfinite(w));
      sum += w;
      worstVsDefinition = std::max(worstVsDefinition, std::abs(w - reference[s]));
    }
    worst = std::max(worst, std::abs(sum - 1));
    ++checked;
    for (const auto& v : path) withDelta += v.delta;
  }
  std::printf(
      "MIS weights: %d paths (%d delta vertices), worst |sum - 1| %.3g, worst weight vs "
      "definition %.3g\n",
      checked, withDelta, worst, worstVsDefinition);
  EXPECT_GT(checked, 2000);
  EXPECT_GT(withDelta, 100);
  // Double-precision ratios, to the precision docs/testing.md states: the
  // sums within 8 ulps of 1 (measured: 1 ulp, 2.2e-16) and each weight
  // within 1e-14 of its definition (measured 1.1e-15).
  EXPECT_LE(worst, 8 * 0x1p-52);
  EXPECT_LE(worstVsDefinition, 1e-14);
}

// Per pixel and channel, bdpt's mean and path's mean differ by no more than
// their noise: z-tests at alpha = 1e-3, Sidak-corrected over pixels and
// channels (each pass is an independent sample of every pixel).
void expectAgreesWithPath(const Scene& scene, int bdptSpp, int pathSpp) {
  const Film b = renderScene(scene, "bdpt", bdptSpp, 0, 1);
  const Film p = renderScene(scene, "path", pathSpp, 0, 2);
  const size_t P = size_t(b.width()) * b.height();
  const double zCrit = normalCritical(sidak(1e-3, P * 3));
  double sumB = 0, sumP = 0;
  int failures = 0;
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width(); ++x)
      for (int c = 0; c < 3; ++c) {
        const PixelStats pb = b.pixel(x, y), pp = p.pixel(x, y);
        const double v = pb.varianceOfMean(c) + pp.varianceOfMean(c);
        sumB += pb.mean[c];
        sumP += pp.mean[c];
        if (v == 0) {
          EXPECT_NEAR(pb.mean[c], pp.mean[c], 1e-6) << x << "," << y;
          continue;
        }
        const double z = (pb.mean[c] - pp.mean[c]) / std::sqrt(v);
        if (std::abs(z) >= zCrit && ++failures <= 5)
          ADD_FAILURE() << "pixel " << x << "," << y << " channel " << c << ": bdpt " << pb.mean[c]
                        << " path " << pp.mean[c] << " z " << z;
      }
  std::printf("image mean: bdpt %.5f, path %.5f (ratio %.4f)\n", sumB / double(P * 3),
              sumP / double(P * 3), sumB / sumP);
  EXPECT_EQ(failures, 0);
}

TEST(Bdpt, AgreesWithPathOnTheMixedSceneWithATentFilter) {
  SceneOverrides ov;
  ov.rfilter = "tent";
  auto scene = mixedScene(ov);
  expectAgreesWithPath(*scene, 1024, 8192);
}

TEST(Bdpt, AgreesWithPathOnTheCornellBox) {
  SceneOverrides ov;
  ov.defines = {{"resx", "24"}, {"resy", "24"}};
  ov.rfilter = "box";
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
  expectAgreesWithPath(*scene, 512, 4096);
}

// Rough glass, rough plastic and a thin pane: BSDFs that transmit without a
// delta lobe, where light sampling must reach through the surface.
TEST(Bdpt, AgreesWithPathThroughRoughGlass) {
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/tests/scenes/rough-materials.xml", {});
  expectAgreesWithPath(*scene, 1024, 4096);
}

void expectPlaneMatches(const Scene& scene, int spp, const std::function<double(D3)>& E,
                        const char* what) {
  const Film film = renderScene(scene, "bdpt", spp, 0, 4);
  const double zCrit = normalCritical(sidak(1e-3, 64 * 3));
  double worstZ = 0, worstRel = 0;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      double meanE = 0;
      for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
          const Ray r = scene.camera().generateRay(float(x) + (float(i) + 0.5f) / 16,
                                                   float(y) + (float(j) + 0.5f) / 16);
          // The scene renders camera-relative; the formulas are in the world.
          const Transform& shift = scene.worldShift();
          const D3 o = {r.o.x - shift.m[0][3], r.o.y - shift.m[1][3], r.o.z - shift.m[2][3]};
          const double t = -o[2] / double(r.d.z);
          meanE += E({o[0] + t * r.d.x, o[1] + t * r.d.y, 0}) / 256;
        }
      const PixelStats p = film.pixel(x, y);
      for (int c = 0; c < 3; ++c) {
        const double expected = 0.6 / M_PI * meanE * (c + 1);
        const double z = (p.mean[c] - expected) / std::sqrt(p.varianceOfMean(c));
        worstZ = std::max(worstZ, std::abs(z));
        worstRel = std::max(worstRel, std::abs(p.mean[c] / expected - 1));
        EXPECT_LT(std::abs(z), zCrit) << what << ": pixel " << x << "," << y << " channel " << c
                                      << ": " << p.mean[c] << " vs " << expected;
      }
    }
  std::printf("%s: worst |z| %.2f (critical %.2f), worst relative error %.4f\n", what, worstZ,
              zCrit, worstRel);
}

const char* kPlaneView = R"(
  <integrator type="bdpt"><integer name="max_depth" value="2"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="60"/>
    <transform name="to_world"><lookat origin="0.3, 0, 0.6" target="0.3, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
      <rfilter type="box"/></film>
  </sensor>)";

// A rectangular light over a diffuse plane seen from between them: Lambert's
// polygon formula. Light tracing (t = 1) carries much of it here.
TEST(Bdpt, PolygonLightMatchesLambertsFormula) {
  auto scene = sceneFromString(polygonLightScene(kPlaneView));
  const std::vector<D3> corners = polygonLightCorners();
  expectPlaneMatches(
      *scene, 4096,
      [&](D3 x) {
        return lambertIrradiance(x, {0, 0, 1}, corners);
      },
      "polygon light");
}

// A point light of intensity (1, 2, 3) at height 1 over the same plane:
// I cos / r^2. Next event estimation and light tracing (t = 1) share it by
// MIS; no camera ray can hit the light.
TEST(Bdpt, PointLightMatchesTheInverseSquareLaw) {
  auto scene = sceneFromString(std::string(R"(<scene version="3.0.0">)") + kPlaneView + R"(
  <shape type="rectangle">
    <transform name="to_world"><scale x="10" y="10"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
  </shape>
  <emitter type="point"><point name="position" x="0.5" y="0.2" z="1"/>
    <rgb name="intensity" value="1, 2, 3"/></emitter>
</scene>)");
  expectPlaneMatches(
      *scene, 1024,
      [](D3 x) {
        const D3 toLight = sub({0.5, 0.2, 1}, x);
        const double r2 = dotd(toLight, toLight);
        return toLight[2] / std::sqrt(r2) / r2;
      },
      "point light");
}

// Point, spot and directional lights over diffuse and glossy surfaces, with
// paths of up to six segments.
TEST(Bdpt, AgreesWithPathUnderPointSpotAndDirectionalLights) {
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/tests/scenes/delta-lights.xml", {});
  expectAgreesWithPath(*scene, 1024, 4096);
}

TEST(Bdpt, RefusesSampleMaps) {
  auto box = mixedScene();
  auto integrator = createIntegrator("bdpt", box->integratorNode());
  auto sampler = createSampler("independent", 0, 4);
  Film film(box->width(), box->height());
  std::vector<uint32_t> counts(size_t(box->width()) * box->height(), 2);
  counts[3] = 5;
  RenderOptions opt;
  opt.samplesPerPixel = &counts;
  EXPECT_THROW(renderFilm(*box, *integrator, *sampler, film, opt), Error);
}

// Metropolis's image mean is the normalisation b its passes were scaled by
// (each mutation splats weights of total luminance 1). b, from the bootstrap
// (here 200000 samples) and then from the render's bootstrap plus its large
// steps, must match path's image mean within their noise (z-tests, alpha =
// 1e-3 each), and every 8x8 block lie within 10% of path's (a chosen bound:
// the chains' start-up and correlation, not a significance level). Depth 8
// for all three: mmlt needs a finite max_depth.
// With a pilot (relative-error importance) b is E[L w], not the image's
// mean, so only the block check applies and no bootstrap is drawn for it.
// The image's mean luminance and the variance of that mean, channels treated
// as independent (an upper bound: they are positively correlated).
std::pair<double, double> meanLuminance(const Film& f) {
  double mean = 0, var = 0;
  const double P = double(f.width()) * f.height();
  const double lr = 0.2126, lg = 0.7152, lb = 0.0722;
  for (int y = 0; y < f.height(); ++y)
    for (int x = 0; x < f.width(); ++x) {
      const PixelStats s = f.pixel(x, y);
      mean += double(luminance(Color(float(s.mean[0]), float(s.mean[1]), float(s.mean[2])))) / P;
      var += (lr * lr * s.varianceOfMean(0) + lg * lg * s.varianceOfMean(1) +
              lb * lb * s.varianceOfMean(2)) /
             (P * P);
    }
  return {mean, var};
}

// Each 8 x 8 block's sum in `m` against `p`'s, within 10%; the worst ratio's
// distance from 1.
double worstBlockRatio(const Film& m, const Film& p) {
  double worst = 0;
  for (int by = 0; by < m.height(); by += 8)
    for (int bx = 0; bx < m.width(); bx += 8) {
      double sm = 0, sp = 0;
      for (int y = by; y < by + 8; ++y)
        for (int x = bx; x < bx + 8; ++x)
          for (int c = 0; c < 3; ++c) {
            sm += m.pixel(x, y).mean[c];
            sp += p.pixel(x, y).mean[c];
          }
      worst = std::max(worst, std::abs(sm / sp - 1));
      EXPECT_NEAR(sm / sp, 1.0, 0.10) << "block " << bx << "," << by;
    }
  return worst;
}

void checkMetropolisAgainstPath(const std::string& name, int spp, int pilot = 0) {
  SceneOverrides ov;
  ov.defines = {{"resx", "32"}, {"resy", "32"}, {"max_depth", "8"}};
  ov.rfilter = "box";
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
  auto integrator = createIntegrator(name, scene->integratorNode());
  auto& mlt = dynamic_cast<MetropolisIntegrator&>(*integrator);
  mlt.pilotSpp = pilot;
  const Film p = renderScene(*scene, "path", 2048, 0, 2);
  const auto [meanP, varP] = meanLuminance(p);
  if (pilot == 0) {
    double seB = 0;
    const double b = mlt.bootstrap(*scene, 3, 200000, &seB);
    const double z = (b - meanP) / std::sqrt(seB * seB + varP);
    std::printf("%s bootstrap b %.5f +- %.5f, path image luminance %.5f +- %.5f, z %.2f\n",
                name.c_str(), b, seB, meanP, std::sqrt(varP), z);
    EXPECT_LT(std::abs(z), normalCritical(1e-3));
  }

  auto sampler = createSampler("independent", 3, 1);
  Film m(32, 32);
  RenderOptions opt;
  opt.spp = spp;
  const RenderStats st = renderFilm(*scene, *integrator, *sampler, m, opt);
  double meanM = 0;
  const double P = 32.0 * 32.0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const PixelStats s = m.pixel(x, y);
      meanM += double(luminance(Color(float(s.mean[0]), float(s.mean[1]), float(s.mean[2])))) / P;
      EXPECT_EQ(s.n, uint32_t(spp));
      EXPECT_EQ(s.nA, uint32_t(spp / 2));
    }
  // Up to float rounding of the splats.
  std::printf("%s image luminance %.5f, its passes' b %.5f, final b %.5f +- %.5f\n", name.c_str(),
              meanM, st.mltPassNormalisation, st.mltNormalisation, st.mltNormalisationError);
  if (pilot == 0) {
    EXPECT_NEAR(meanM, st.mltPassNormalisation, 1e-4 * st.mltPassNormalisation);
    const double zR = (st.mltNormalisation - meanP) /
                      std::sqrt(st.mltNormalisationError * st.mltNormalisationError + varP);
    std::printf("%s final b against path: z %.2f\n", name.c_str(), zR);
    EXPECT_LT(std::abs(zR), normalCritical(1e-3));
  } else {
    std::printf("%s (pilot %d spp) image luminance %.5f, path's %.5f\n", name.c_str(), pilot, meanM,
                meanP);
  }
  std::printf("%s worst 8x8 block against path: %.3f\n", name.c_str(), worstBlockRatio(m, p));
}

TEST(Pssmlt, ImageMeanMatchesPathAndBlocksFollowIt) {
  checkMetropolisAgainstPath("pssmlt", 512);
}

// The relative-error target (the default 16-spp pilot) changes where the
// chains go, not the image.
TEST(Pssmlt, WithAPilotBlocksStillFollowPath) {
  checkMetropolisAgainstPath("pssmlt", 512, 16);
}

TEST(Mmlt, WithAPilotBlocksStillFollowPath) {
  checkMetropolisAgainstPath("mmlt", 2048, 16);
}

TEST(Mmlt, ImageMeanMatchesPathAndBlocksFollowIt) {
  checkMetropolisAgainstPath("mmlt", 2048);
}

// `--sampler` draws Metropolis's bootstrap, where b and the chains' starts
// come from. Over 24 seeds of a 4096-sample bootstrap on the Cornell box,
// every sampler's mean b must agree with the independent sampler's (z-tests,
// alpha = 1e-3 over the three, Sidak). Measured: the spread of b is the same
// for all four (6.5e-4 to 7.9e-4 around 0.152): b's variance here comes from
// the paths' later bounces, which no per-"pixel" pattern stratifies.
TEST(Pssmlt, SamplerDrivesTheBootstrapWithoutBias) {
  SceneOverrides ov;
  ov.defines = {{"resx", "32"}, {"resy", "32"}, {"max_depth", "8"}};
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
  auto integrator = createIntegrator("pssmlt", scene->integratorNode());
  auto& mlt = dynamic_cast<MetropolisIntegrator&>(*integrator);
  mlt.pilotSpp = 0;  // the pilot follows the sampler too, and would change b's meaning
  std::map<std::string, Welford> b;
  for (const std::string& smp : samplerNames())
    for (uint64_t seed = 11; seed < 11 + 24; ++seed)
      b[smp].add(mlt.bootstrap(*scene, seed, 4096, nullptr, 0, smp));
  const Welford& ind = b["independent"];
  const double zCrit = normalCritical(sidak(1e-3, b.size() - 1));
  for (const auto& [smp, w] : b) {
    const double z = (w.mean - ind.mean) / std::sqrt(w.varianceOfMean() + ind.varianceOfMean());
    std::printf("bootstrap with %-11s b %.5f, spread %.2g, z against independent %.2f\n",
                smp.c_str(), w.mean, std::sqrt(w.varianceOfMean() * w.n), z);
    EXPECT_LT(std::abs(z), zCrit) << smp;
    if (smp != "independent") {
      EXPECT_NE(w.mean, ind.mean) << smp << ": the sampler was not used";
    }
  }
}

void checkThreadDeterminism(const std::string& name, const std::string& samplerName) {
  SceneOverrides ov;
  ov.defines = {{"resx", "16"}, {"resy", "16"}, {"max_depth", "6"}};
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
  auto integrator = createIntegrator(name, scene->integratorNode());
  auto sampler = createSampler(samplerName, 5, 1);
  Film a(16, 16), b(16, 16);
  RenderOptions opt;
  opt.spp = 8;
  opt.threads = 1;
  renderFilm(*scene, *integrator, *sampler, a, opt);
  opt.threads = 2;
  renderFilm(*scene, *integrator, *sampler, b, opt);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) EXPECT_TRUE(a.sums(x, y) == b.sums(x, y)) << x << "," << y;
}

TEST(Pssmlt, IsBitwiseTheSameOnOneAndTwoThreads) {
  checkThreadDeterminism("pssmlt", "independent");
  checkThreadDeterminism("pssmlt", "sobol");
}

TEST(Mmlt, IsBitwiseTheSameOnOneAndTwoThreads) {
  checkThreadDeterminism("mmlt", "independent");
}

TEST(Mmlt, RefusesAnUnlimitedMaxDepth) {
  SceneOverrides ov;
  ov.defines = {{"resx", "8"}, {"resy", "8"}, {"max_depth", "-1"}};
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
  auto integrator = createIntegrator("mmlt", scene->integratorNode());
  auto sampler = createSampler("independent", 5, 1);
  Film f(8, 8);
  RenderOptions opt;
  opt.spp = 2;
  try {
    renderFilm(*scene, *integrator, *sampler, f, opt);
    ADD_FAILURE() << "mmlt rendered with max_depth -1";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("finite max_depth"), std::string::npos) << e.what();
  }
  EXPECT_EQ(f.taken(0, 0), 0u);
  // Nor one beyond bdpt's longest subpath.
  ov.defines["max_depth"] = "256";
  auto deep = Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
  auto deepMlt = createIntegrator("mmlt", deep->integratorNode());
  EXPECT_THROW(renderFilm(*deep, *deepMlt, *sampler, f, opt), Error);
  EXPECT_EQ(f.taken(0, 0), 0u);
}

}  // namespace
}  // namespace kiln::test
