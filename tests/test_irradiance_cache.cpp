// The irradiance cache: record irradiance against closed forms, gradients
// against finite differences of a closed form, interpolation against
// per-point ground truth, determinism across thread counts, the cache file,
// and consistency (error falls as the budget grows).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "cache/cache_file.h"
#include "cache/debug_aovs.h"
#include "cache/integrator_ic.h"
#include "cache/priming.h"
#include "cache/record_sampling.h"
#include "render/core/error.h"
#include "render/io/image_io.h"
#include "render/samplers/sampler.h"
#include "tests/cli_helpers.h"
#include "tests/damaged_files.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

// The square [-s, s]^2 at height h, as Lambert's formula takes it.
std::vector<D3> square(double s, double h) {
  return {{-s, -s, h}, {s, -s, h}, {s, s, h}, {-s, s, h}};
}

Hit surfaceAt(const Vec3& p, const Vec3& n) {
  Hit h;
  h.t = 1;
  h.p = p;
  h.ng = h.ns = n;
  h.pError = Vec3(0);
  return h;
}

IrradianceRecord record(const Scene& scene, const Vec3& p, const Vec3& n, int rays, uint32_t key,
                        bool includeDirect = true) {
  const Hit hit = surfaceAt(p, n);
  PathIntegrator path;
  CacheSettings s;
  s.hemisphereRays = rays;
  RecordRequest req;
  req.hit = &hit;
  req.n = n;
  req.pixel = key;
  req.seed = 11;
  req.includeDirect = includeDirect;
  req.pixelSize = 0.01f;
  uint64_t count = 0;
  return sampleRecord(scene, path, s, req, count);
}

const char* kSensor = R"(<sensor type="perspective"><film type="hdrfilm">
  <integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>)";

// A uniform environment of radiance L over an unoccluded point: every ray
// sees L, so the cosine-weighted estimate is pi L up to rounding.
TEST(IrradianceRecord, UniformEnvironmentGivesPiL) {
  auto scene = sceneFromString(std::string(R"(<scene version="3.0.0">)") + kSensor +
                               R"(<emitter type="constant"><rgb name="radiance" value="2"/>
                               </emitter></scene>)");
  const IrradianceRecord r = record(*scene, Vec3(0), Vec3(0, 0, 1), 256, 1);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.E[c], 2 * M_PI, 2 * M_PI * 1e-5);
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(length(r.gradT[c]), 1e-4f);
    EXPECT_LT(length(r.gradR[c]), 1e-4f);
  }
  EXPECT_TRUE(std::isinf(r.R));  // nothing hit: no split-sphere distance
}

// The same plane under the environment with a black square above it: E =
// L (pi - E_square), E_square by Lambert's formula. The estimate is random (rays cross the
// square's edges), so 8 records with independent keys are t-tested at
// two-sided significance 1e-3 (t = 5.41 for 7 degrees of freedom).
TEST(IrradianceRecord, OccludedEnvironmentMatchesTheFormFactor) {
  auto scene = sceneFromString(std::string(R"(<scene version="3.0.0">)") + kSensor +
                               R"(<emitter type="constant"><rgb name="radiance" value="2"/>
    </emitter><shape type="rectangle"><transform name="to_world"><scale value="0.6"/>
      <rotate x="1" angle="180"/><translate z="0.5"/></transform>
      <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf></shape></scene>)");
  const double truth = 2 * (M_PI - lambertIrradiance({0.1, -0.2, 0}, {0, 0, 1}, square(0.6, 0.5)));
  Welford e;
  const int n = 8;
  for (int k = 0; k < n; ++k)
    e.add(record(*scene, Vec3(0.1f, -0.2f, 0), Vec3(0, 0, 1), 1024, 100 + k).E[1]);
  const double mean = e.mean, se = std::sqrt(e.varianceOfMean());
  EXPECT_LE(std::abs(mean - truth), 5.41 * se + 1e-6 * truth)
      << "mean " << mean << " truth " << truth << " standard error " << se;
  EXPECT_LT(std::abs(mean - truth) / truth, 0.01);  // stated: within 1% as well
}

// Ward & Heckbert's gradients against central differences of the closed form
// for a rectangular emitter of radiance 1 above the point (E = pi F). The
// gradients are estimates from one hemisphere of 4096 rays, not derivatives
// of the closed form, so the bound is chosen: within 10% of the gradient's
// magnitude, per direction, for three keys.
TEST(IrradianceRecord, GradientsMatchFiniteDifferences) {
  auto scene = sceneFromString(std::string(R"(<scene version="3.0.0">)") + kSensor +
                               R"(<shape type="rectangle"><transform name="to_world">
      <scale x="0.5" y="0.3"/><rotate x="1" angle="180"/><translate x="0.3" z="0.6"/>
      </transform><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
      </scene>)");
  const std::vector<D3> light = {
      {-0.2, -0.3, 0.6}, {0.8, -0.3, 0.6}, {0.8, 0.3, 0.6}, {-0.2, 0.3, 0.6}};
  const D3 p{0, 0.1, 0}, n{0, 0, 1};
  auto E = [&](D3 q, D3 m) { return lambertIrradiance(q, m, light); };
  const double h = 1e-4;
  const double dEdx = (E({p[0] + h, p[1], p[2]}, n) - E({p[0] - h, p[1], p[2]}, n)) / (2 * h);
  const double dEdy = (E({p[0], p[1] + h, p[2]}, n) - E({p[0], p[1] - h, p[2]}, n)) / (2 * h);
  // Rotation by a small angle a about x (y): n' = n + a (axis x n).
  auto rotated = [&](D3 axis, double a) {
    const D3 t = crossd(axis, n);
    return unit(D3{n[0] + a * t[0], n[1] + a * t[1], n[2] + a * t[2]});
  };
  const double dEdRx = (E(p, rotated({1, 0, 0}, h)) - E(p, rotated({1, 0, 0}, -h))) / (2 * h);
  const double dEdRy = (E(p, rotated({0, 1, 0}, h)) - E(p, rotated({0, 1, 0}, -h))) / (2 * h);
  const double gT = std::hypot(dEdx, dEdy), gR = std::hypot(dEdRx, dEdRy);
  ASSERT_GT(gT, 0.1);
  ASSERT_GT(gR, 0.1);
  for (uint32_t key : {1u, 2u, 3u}) {
    const IrradianceRecord r = record(*scene, Vec3(0, 0.1f, 0), Vec3(0, 0, 1), 4096, key);
    EXPECT_NEAR(r.E[0], E(p, n), 0.01 * E(p, n));
    EXPECT_NEAR(r.gradT[0].x, dEdx, 0.1 * gT) << "key " << key;
    EXPECT_NEAR(r.gradT[0].y, dEdy, 0.1 * gT) << "key " << key;
    EXPECT_NEAR(r.gradR[0].x, dEdRx, 0.1 * gR) << "key " << key;
    EXPECT_NEAR(r.gradR[0].y, dEdRy, 0.1 * gR) << "key " << key;
  }
}

std::unique_ptr<Scene> cornellScene(int size) {
  SceneOverrides ov;
  ov.defines = {{"resx", std::to_string(size)}, {"resy", std::to_string(size)}};
  return Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
}

std::shared_ptr<IrradianceCache> prime(const Scene& scene, const CacheSettings& s, int threads,
                                       uint64_t seed = 3) {
  PathIntegrator path;
  auto cache = std::make_shared<IrradianceCache>(s, scene.bounds().lo, scene.bounds().hi);
  PrimingOptions opt;
  opt.seed = seed;
  opt.threads = threads;
  primeCache(scene, path, *cache, opt);
  cache->freeze();
  return cache;
}

static_assert(sizeof(IrradianceRecord) == 30 * 4, "records compare bytewise");

bool sameRecords(const IrradianceCache& a, const IrradianceCache& b) {
  return a.records().size() == b.records().size() &&
         std::memcmp(a.records().data(), b.records().data(),
                     a.records().size() * sizeof(IrradianceRecord)) == 0;
}

TEST(IrradianceCache, RecordsAreTheSameOnOneAndTwoThreads) {
  auto scene = cornellScene(64);
  const auto one = prime(*scene, CacheSettings{}, 1), two = prime(*scene, CacheSettings{}, 2);
  EXPECT_GT(one->records().size(), 50u);
  EXPECT_TRUE(sameRecords(*one, *two));
}

// Interpolated indirect irradiance at the first hits through a grid of points
// (off the pixel centres, which here land exactly on the room's edges, where
// half of a hemisphere's rays leave through the seam) against ground truth
// records of 8192 rays at each point; records of 1024 rays, so that their
// noise does not hide the interpolation error. Bound
// (chosen from Ward's split-sphere model, where the weight's error term
// bounds the relative change within a record's reach): the mean relative
// error of luminance is at most 0.2 / kappa, for kappa 1 and 2; and the
// larger kappa must give the smaller error.
TEST(IrradianceCache, InterpolationMatchesGroundTruthWithinKappasBound) {
  auto scene = cornellScene(64);
  PathIntegrator path;
  double previous = INFINITY;
  for (float kappa : {1.0f, 2.0f}) {
    CacheSettings s;
    s.kappa = kappa;
    s.hemisphereRays = 1024;
    const auto cache = prime(*scene, s, 0);
    double sum = 0;
    int n = 0;
    for (int y = 4; y < 64; y += 8)
      for (int x = 4; x < 64; x += 8) {
        IndependentSampler sampler(5, 1);
        sampler.startSample(uint32_t(y * 64 + x), 0);
        const auto f = firstNonDeltaHit(*scene, scene->camera().generateRay(x + 0.37f, y + 0.61f),
                                        sampler, path.maxDepth);
        if (!f || !f->diffuse) continue;
        const CacheLookup lk = cache->lookup(f->hit.p, f->n);
        if (!lk.ok) continue;
        CacheSettings truthSettings;
        truthSettings.hemisphereRays = 8192;
        RecordRequest req;
        req.hit = &f->hit;
        req.n = f->n;
        req.pixel = uint32_t(900000 + y * 64 + x);
        req.seed = 77;
        uint64_t rays = 0;
        const double truth = luminance(sampleRecord(*scene, path, truthSettings, req, rays).E);
        if (truth <= 0) continue;
        sum += std::abs(luminance(lk.E) - truth) / truth;
        ++n;
      }
    ASSERT_GT(n, 30);
    const double err = sum / n;
    std::printf("kappa %.1f: %zu records, mean relative error %.4f over %d points\n", double(kappa),
                cache->records().size(), err, n);
    EXPECT_LE(err, 0.2 / kappa);
    EXPECT_LT(err, previous);
    previous = err;
  }
}

TEST(IrradianceCache, ScheduleTightensAsTheBudgetGrows) {
  const CacheSettings base;
  CacheSettings prev = scheduleFor(1, base);
  for (int spp : {2, 4, 16, 64, 1024}) {
    const CacheSettings s = scheduleFor(spp, base);
    EXPECT_GT(s.kappa, prev.kappa);
    EXPECT_LT(s.maxRadiusPixels, prev.maxRadiusPixels);
    EXPECT_GE(s.hemisphereRays, prev.hemisphereRays);
    // The largest reach, in pixels, shrinks as spp^(-1/2).
    EXPECT_NEAR(s.maxRadiusPixels / s.kappa, base.maxRadiusPixels / base.kappa * 2 / std::sqrt(spp),
                1e-3);
    prev = s;
  }
  EXPECT_TRUE(scheduleFor(kScheduleBase, base) == base);
}

Film renderIc(const Scene& scene, const CacheSettings& s, int spp, int threads) {
  auto ic = createCacheIntegrator(scene.integratorNode());
  ic->setCache(prime(scene, s, threads));
  return renderWith(scene, *ic, "independent", spp, 3, threads);
}

TEST(IrradianceCache, ImageIsTheSameOnOneAndTwoThreads) {
  auto scene = cornellScene(32);
  const Film a = renderIc(*scene, CacheSettings{}, 4, 1),
             b = renderIc(*scene, CacheSettings{}, 4, 2);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) ASSERT_EQ(a.pixel(x, y).mean, b.pixel(x, y).mean) << x << "," << y;
}

// A 16 x 16 film whose every pixel should be 1: each within 3% plus the
// fallback's z allowance, the mean within 1% (why: at the first test below).
void expectEveryPixelOne(const Film& film, const char* what) {
  const double zCrit = normalCritical(sidak(1e-3, 256));
  double sum = 0, worst = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const double v = film.pixel(x, y).mean[1];
      sum += v;
      worst = std::max(worst, std::abs(v - 1));
      const double allowance = zCrit * std::sqrt(film.pixel(x, y).varianceOfMean(1));
      EXPECT_LE(std::abs(v - 1), 0.03 + allowance) << what << ": " << x << "," << y;
    }
  std::printf("%s: mean %.5f, worst pixel off by %.4f\n", what, sum / 256, worst);
  EXPECT_NEAR(sum / 256, 1.0, 0.01) << what;
}

// A camera inside a closed emitting sphere (albedo 0.5, emission 0.5) sees
// L = 1 everywhere: 0.5 emitted, 0.25 direct light (from inside, every light
// sample carries exactly a e) and 0.25 from the cache (rho/pi times the
// indirect irradiance pi 0.5). The cache's records are noisy and shared by
// many pixels, so a per-pixel z-test does not cover them: each pixel must lie
// within 3% of 1 (chosen; with 4096 rays per record the measured deviation of
// pixels that never fall back is about 1%) plus the z-test's allowance for
// the samples that fell back to path tracing (Sidak over 256 pixels,
// family-wise 1e-3), and the image mean within 1%.
TEST(IrradianceCache, InsideAnEmittingSphereSeesTheGeometricSeries) {
  auto scene = sceneFromString(insideSphereScene(0.5, 0.5, 16));
  CacheSettings s;
  s.hemisphereRays = 4096;
  expectEveryPixelOne(renderIc(*scene, s, 16, 0), "inside the sphere");
}

// The emitting sphere far from the origin and at small and large scales
// (render_helpers.h: every pixel 1), through the cache's records, their
// radii and the fallback. Tolerances as above.
TEST(IrradianceCache, FarFromTheOriginAndAtAnyScaleSeesTheSeries) {
  CacheSettings s;
  s.hemisphereRays = 4096;
  for (const auto& [offset, scale] :
       std::vector<std::pair<double, double>>{{1e5, 1}, {0, 1e-4}, {0, 1e4}}) {
    auto scene = sceneFromString(emittingSphereAt(offset, scale, 0.5, 16));
    const std::string what =
        "offset " + std::to_string(offset) + ", scale " + std::to_string(scale);
    expectEveryPixelOne(renderIc(*scene, s, 16, 0), what.c_str());
  }
}

// The same sphere lit only by a point light of intensity 4 pi at its centre:
// the wall's direct irradiance is I / R^2 everywhere and its indirect one
// pi L, so L = rho I / (pi R^2 (1 - rho)) = 1 for rho 0.5, R 2. Direct light
// reaches the cached hits by light sampling of the point, and the records'
// hemisphere rays find it the same way. Tolerances as above.
TEST(IrradianceCache, APointLightInsideASphereSeesTheGeometricSeries) {
  std::string xml = insideSphereScene(0.5, 0, 16);
  xml.insert(xml.rfind("</scene>"),
             R"(<emitter type="point"><point name="position" x="0.1" y="0.2" z="-0.3"/>
<rgb name="intensity" value=")" +
                 std::to_string(4 * M_PI) + R"("/></emitter>)");
  auto scene = sceneFromString(xml);
  CacheSettings s;
  s.hemisphereRays = 4096;
  expectEveryPixelOne(renderIc(*scene, s, 16, 0), "point light inside the sphere");
}

class CacheFile : public Cli {};

TEST_F(CacheFile, SaveLoadRoundTripIsBitwise) {
  auto scene = cornellScene(32);
  const auto cache = prime(*scene, CacheSettings{}, 0);
  CacheFileInfo info{
      123456789, 32, 32, -1, 4, 3, "scene.xml=00000000000000aa;floor.obj=00000000000000bb;"};
  const std::string a = out("a.kic"), b = out("b.kic");
  writeCacheFile(*cache, info, a);
  const LoadedCache loaded = readCacheFile(a);
  EXPECT_TRUE(sameRecords(*cache, *loaded.cache));
  EXPECT_TRUE(loaded.cache->settings() == cache->settings());
  EXPECT_EQ(loaded.info.sceneIdentity, info.sceneIdentity);
  EXPECT_EQ(loaded.info.sources, info.sources);
  writeCacheFile(*loaded.cache, loaded.info, b);
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const std::string ba((std::istreambuf_iterator<char>(fa)), {}),
      bb((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_EQ(ba, bb);
  // Lookups through the loaded octree give the same values.
  const CacheLookup l1 = cache->lookup(cache->records()[5].p, cache->records()[5].n);
  const CacheLookup l2 = loaded.cache->lookup(cache->records()[5].p, cache->records()[5].n);
  EXPECT_EQ(l1.weightSum, l2.weightSum);
  EXPECT_EQ(l1.E, l2.E);
}

TEST_F(CacheFile, TruncatedForeignDamagedAndStaleFilesAreRefused) {
  auto scene = cornellScene(32);
  const auto cache = prime(*scene, CacheSettings{}, 0);
  const std::string good = out("good.kic");
  writeCacheFile(*cache, {1, 32, 32, -1, 4, 3, ""}, good);
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const test::FileReader read = [](const std::string& p) { readCacheFile(p); };
  const std::string dir = std::filesystem::path(good).parent_path().string();
  test::expectDamageRefused(read, dir, "damaged", "kic", bytes, "not a kiln");
  test::expectRefused(read, dir, "short.kic", bytes.substr(0, bytes.size() - 1), "damaged");
  test::expectRefused(read, dir, "checkpoint.kic",
                      "KILNCKPT and then some bytes that are not a cache", "not a kiln");

  const CacheFileInfo built{1, 32, 32, -1, 4, 3, ""};
  EXPECT_THROW(checkCacheMatches(built, {2, 32, 32, -1, 4, 3, ""}, good), Error);
  EXPECT_THROW(checkCacheMatches(built, {1, 64, 32, -1, 4, 3, ""}, good), Error);
  EXPECT_THROW(checkCacheMatches(built, {1, 32, 32, 5, 4, 3, ""}, good), Error);
  EXPECT_NO_THROW(
      checkCacheMatches(built, {1, 32, 32, -1, 64, 9, ""}, good));  // spp, seed may differ
}

TEST_F(CacheFile, BuildThenRenderReusesItAndAStaleOneIsAnError) {
  const std::string kic = out("c.kic"), exr = out("c.exr");
  CliResult r = kiln("cache build " + cornell + " -D resx=32 -D resy=32 --spp 4 -o " + kic);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("records"), std::string::npos) << r.output;
  r = kiln("render " + cornell + " -D resx=32 -D resy=32 --spp 4 --cache " + kic + " -q -o " + exr);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("loaded from"), std::string::npos) << r.output;
  const Image img = readImage(exr);
  for (const std::string& c : kCacheAovNames) EXPECT_GE(img.channel(c), 0) << c;
  EXPECT_EQ(img.metadata.at("kiln:integrator"), "ic");
  expectFailure("render " + cornell + " -D resx=48 -D resy=32 --spp 4 --cache " + kic,
                {kic, "rebuild it"});
  expectFailure("render " + cornell + " -D resx=32 -D resy=32 -D max_depth=3 --cache " + kic,
                {kic, "max_depth"});
  expectFailure("render " + cornell + " --cache " + write("bad.kic", "nonsense"),
                {"bad.kic", "not a kiln irradiance cache"});
}

// Consistency: on the shared Cornell box (box pixel filter, 64x64, against
// Tungsten's reference) relMSE falls with every step of the budget, and by
// more than half from 1 to 16 spp. Measured figures are printed.
TEST(IrradianceCache, ErrorFallsAsTheBudgetGrows) {
  const std::string scenePath = sharedPath("scenes/cornell-box/scene.xml");
  const std::string refPath = sharedPath("scenes/cornell-box/TungstenRender.exr");
  ASSERT_TRUE(fs::exists(scenePath)) << sharedMissing(scenePath);
  SceneOverrides ov;
  ov.defines = {{"resx", "64"}, {"resy", "64"}};
  ov.rfilter = "box";
  auto scene = Scene::load(scenePath, ov);
  const RGBImage ref = boxDownsample(rgbOf(readImage(refPath), refPath), 16);
  auto ic = createCacheIntegrator(scene->integratorNode());
  std::vector<double> errs;
  for (int spp : {1, 4, 16}) {
    ic->setCache(prime(*scene, scheduleFor(spp, CacheSettings{}), 0, 3));
    const Film film = renderWith(*scene, *ic, "independent", spp, 3);
    errs.push_back(relMSE(filmMean(film), ref));
    std::printf("ic %d spp: relMSE %.4g, %zu records\n", spp, errs.back(),
                ic->cache()->records().size());
  }
  EXPECT_LT(errs[1], errs[0]);
  EXPECT_LT(errs[2], errs[1]);
  EXPECT_LT(errs[2], 0.5 * errs[0]);
}

}  // namespace
}  // namespace kiln::test
