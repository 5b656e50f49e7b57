// The emission AOV and the filters' bypass of it: the AOV holds the lights
// and their mirror images and nothing else, every integrator writes the same
// expectation, the identity filter gives back the colour, no filter takes
// a sub-pixel light's energy, and a light's partly covered edge is smoothed
// along the edge alone, less as the samples grow.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cache/integrator_ic.h"
#include "cache/priming.h"
#include "reconstruct/adaptive/error_estimate.h"
#include "reconstruct/filters/emission_edges.h"
#include "reconstruct/filters/filter.h"
#include "reconstruct/filters/filter_io.h"
#include "render/core/error.h"
#include "render/film/film.h"
#include "render/io/image_io.h"
#include "render/scene/scene.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

std::unique_ptr<Scene> emissionScene(int res) {
  SceneOverrides ov;
  ov.defines = {{"res", std::to_string(res)}};
  return Scene::load(std::string(KILN_SOURCE_DIR) + "/tests/scenes/emission.xml", ov);
}

double sum3(const PixelStats& p, int first) {
  return p.mean[size_t(first)] + p.mean[size_t(first + 1)] + p.mean[size_t(first + 2)];
}

// Deterministic: the light's interior pixels are emission alone, the wall
// seen directly is none of it, the mirror sphere shows the light's image in
// it and the rough sphere's highlight is not in it; emission never exceeds
// the colour, and colour = emission + rest.
TEST(Emission, IsTheLightsAndTheirMirrorImagesOnly) {
  auto scene = emissionScene(32);
  const Film film = renderScene(*scene, "path", 64, 0, 3);
  int lightOnly = 0, mirrorImage = 0;
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x) {
      const PixelStats p = film.pixel(x, y);
      const double L = sum3(p, 0), E = sum3(p, kEmissionValue), R = sum3(p, kRestValue);
      EXPECT_LE(E, L * (1 + 1e-6) + 1e-9) << x << "," << y;
      EXPECT_NEAR(L, E + R, 1e-6 * (1 + L)) << x << "," << y;
      if (y >= 28) {
        EXPECT_EQ(E, 0.0) << "the bottom rows see the wall alone: " << x << "," << y;
      }
      if (L > 50 && p.varianceOfMean(0) == 0) {
        EXPECT_EQ(E, L) << "a pixel inside the light: " << x << "," << y;
        ++lightOnly;
      }
      // The mirror sphere's pixels (x 16..22, y 11..19 at 32^2) that hold
      // emission show the light through one delta bounce.
      if (x >= 16 && x <= 22 && y >= 11 && y <= 19 && E > 0.5) ++mirrorImage;
    }
  EXPECT_GT(lightOnly, 3);
  EXPECT_GT(mirrorImage, 0);
  // The rough sphere (alpha 0.3: shading, not an image): no emission.
  for (int y = 13; y <= 18; ++y)
    for (int x = 6; x <= 10; ++x) {
      EXPECT_EQ(sum3(film.pixel(x, y), kEmissionValue), 0.0) << x << "," << y;
    }
}

// The albedo feature of a light seen from its front is its emitted colour
// scaled to a largest channel of 1, not its (black) BSDF's; seen from the
// back, where it emits nothing, its BSDF's. Deterministic: every sample of
// the pixels checked lands on the one light.
TEST(Emission, EmittersTakeTheirColourIntoTheAlbedo) {
  auto scene = sceneFromString(R"(<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="3"/></integrator>
  <sensor type="perspective"><float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="8"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale x="0.7" y="0.7"/><translate x="-0.75"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="8, 4, 2"/></emitter>
  </shape>
  <shape type="rectangle">
    <transform name="to_world">
      <scale x="0.7" y="0.7"/><rotate y="1" angle="180"/><translate x="0.75"/>
    </transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="8, 4, 2"/></emitter>
  </shape>
</scene>)");
  for (const char* integrator : {"path", "bdpt"}) {
    const Film film = renderScene(*scene, integrator, 16, 0, 5);
    const PixelStats front = film.pixel(4, 4), back = film.pixel(11, 4);
    EXPECT_GT(front.mean[0], 1.0) << integrator << ": pixel (4, 4) sees the front light";
    EXPECT_EQ(back.mean[0], 0.0) << integrator << ": the back of a light is dark";
    const double expected[3] = {1.0, 0.5, 0.25};
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(front.mean[size_t(3 + c)], expected[c], 1e-9) << integrator << " channel " << c;
      EXPECT_EQ(back.mean[size_t(3 + c)], 0.0) << integrator << " channel " << c;
    }
  }
}

// Every unbiased integrator's emission (and the irradiance cache's) has the
// same expectation as path tracing's: the image sums agree within their standard errors (two-sided,
// family-wise level 1e-3 over the integrators). Metropolis's samples are
// correlated, so its film variance bounds nothing; it is held to the
// deterministic checks: emission within the colour, all of it inside the
// light, none where the wall is seen alone.
TEST(Emission, EveryIntegratorWritesTheSameExpectation) {
  auto scene = emissionScene(16);
  auto sumAndVar = [](const Film& f) {
    double m = 0, v = 0;
    for (int y = 0; y < f.height(); ++y)
      for (int x = 0; x < f.width(); ++x) {
        const PixelStats p = f.pixel(x, y);
        for (int c = 0; c < 3; ++c) {
          m += p.mean[size_t(kEmissionValue + c)];
          v += p.varianceOfMean(kEmissionValue + c);
        }
      }
    return std::pair<double, double>{m, v};
  };
  const Film path = renderScene(*scene, "path", 1024, 0, 11);
  const auto [mPath, vPath] = sumAndVar(path);
  ASSERT_GT(mPath, 0);
  // The irradiance cache biases only what it interpolates, at diffuse hits;
  // the emission it leaves to path tracing's estimators.
  auto ic = createCacheIntegrator(scene->integratorNode());
  auto cache =
      std::make_shared<IrradianceCache>(CacheSettings{}, scene->bounds().lo, scene->bounds().hi);
  PrimingOptions prime;
  prime.seed = 3;
  primeCache(*scene, ic->path(), *cache, prime);
  cache->freeze();
  ic->setCache(cache);
  const std::vector<std::string> unbiased = {"nee", "bsdf", "bdpt", "emit-reflect", "naive", "ic"};
  const double z = normalCritical(sidak(1e-3, unbiased.size()));
  for (const std::string& name : unbiased) {
    const Film f = name == "ic" ? renderWith(*scene, *ic, "independent", 1024, 12, 0)
                                : renderScene(*scene, name, 1024, 0, 12);
    const auto [m, v] = sumAndVar(f);
    const double d = (m - mPath) / std::sqrt(v + vPath);
    std::printf("emission sum %s %.4f against path %.4f: z %.2f\n", name.c_str(), m, mPath, d);
    EXPECT_LT(std::abs(d), z) << name;
  }
  for (const char* name : {"pssmlt", "mmlt"}) {
    const Film f = renderScene(*scene, name, 64, 0, 13);
    for (int y = 0; y < f.height(); ++y)
      for (int x = 0; x < f.width(); ++x) {
        const PixelStats p = f.pixel(x, y), q = path.pixel(x, y);
        const double L = sum3(p, 0), E = sum3(p, kEmissionValue);
        EXPECT_LE(E, L * (1 + 1e-6) + 1e-9) << name << " " << x << "," << y;
        if (sum3(q, 0) > 50 && q.varianceOfMean(0) == 0) {
          EXPECT_EQ(E, L) << name << ": inside the light " << x << "," << y;
        }
        if (y >= 14) {
          EXPECT_EQ(E, 0.0) << name << ": the wall alone " << x << "," << y;
        }
      }
  }
}

// With the identity filter (no clamp, the light's edge kept as sampled) the
// emission added back to the filtered rest is the colour, up to float
// rounding.
TEST(Emission, IdentityFilterGivesBackTheColour) {
  auto scene = emissionScene(32);
  const Image img = filmToImage(renderScene(*scene, "path", 16, 0, 5), {});
  const FilterResult r = runFilter(img, "box", {"fireflies=0", "emission_edges=0"}, "input");
  const RGBImage in = rgbOf(img, "input"), out = rgbOf(r.color);
  for (size_t i = 0; i < in.rgb.size(); ++i)
    EXPECT_NEAR(out.rgb[i], in.rgb[i], 1e-5f * (1 + in.rgb[i])) << i;
}

// commit() prepares the inputs in place. Committing again after a parameter
// change must neither split the emission off twice (it was lost: the output
// lacked the lights) nor clamp the clamped colour again: with the colour
// kept from before the clamp (nfor) the output and its error are bitwise a
// single commit's; without it (box) the filter asks for the inputs again.
TEST(Emission, CommittingAgainKeepsTheLightsAndClampsOnce) {
  auto scene = emissionScene(32);
  const Image img = filmToImage(renderScene(*scene, "path", 16, 0, 5), {});
  auto run = [&](const std::string& name, bool twice, double fireflies) {
    auto f = createFilter(name);
    setFilterInputs(*f, img, "input");
    f->setParameter("fireflies", fireflies);
    f->commit();
    if (twice) f->setParameter("fireflies", fireflies);
    f->execute();
    return std::make_pair(f->output(), f->errorEstimate());
  };
  const auto once = run("nfor", false, 3), again = run("nfor", true, 3);
  EXPECT_TRUE(once.first.data == again.first.data);
  EXPECT_TRUE(once.second.data == again.second.data);
  const auto box = run("box", false, 0), boxAgain = run("box", true, 0);
  EXPECT_TRUE(box.first.data == boxAgain.first.data);
  try {
    run("box", true, 3);
    ADD_FAILURE() << "box re-committed after its clamp without its inputs";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("set the inputs again"), std::string::npos) << e.what();
  }
}

// A light of radiance 3000 far smaller than a pixel, hit by about 1 sample in
// 16: every filter keeps its energy (the 6 x 6 pixels around it hold within
// 2% of the input's luminance).
TEST(Emission, SubPixelLightKeepsItsEnergyThroughEveryFilter) {
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/tests/scenes/sub-pixel-light.xml");
  const Image img = filmToImage(renderScene(*scene, "path", 16, 0, 7), {});
  const RGBImage in = rgbOf(img, "input");
  auto energy = [](const RGBImage& im) {
    double e = 0;
    for (int y = 13; y <= 18; ++y)
      for (int x = 13; x <= 18; ++x)
        e += 0.2126 * im.at(x, y, 0) + 0.7152 * im.at(x, y, 1) + 0.0722 * im.at(x, y, 2);
    return e;
  };
  const double inputEnergy = energy(in);
  ASSERT_GT(inputEnergy, 10) << "the light was not hit";
  for (const std::string& name : filterNames()) {
    const RGBImage out = rgbOf(runFilter(img, name, {}, "input").color);
    std::printf("sub-pixel light energy through %s: %.4f of the input's\n", name.c_str(),
                energy(out) / inputEnergy);
    EXPECT_NEAR(energy(out) / inputEnergy, 1.0, 0.02) << name;
  }
}

// Beside the sub-pixel light, the estimate adaptive sampling reads is
// smoothed relative to each pixel's colour: the dim wall two pixels from
// the light no longer takes the light's absolute variance as its own (its
// relative error was overstated by orders of magnitude), while sampling
// still weighs the light it may hold unseen there. The output is the same.
TEST(Emission, TheRelativeEstimateBesideALightIsNotTheLightsError) {
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/tests/scenes/sub-pixel-light.xml");
  const Image img = filmToImage(renderScene(*scene, "path", 16, 0, 7), {});
  const FilterResult absolute = runFilter(img, "nfor", {}, "input");
  const FilterResult relative = runFilter(img, "nfor", {}, "input", {}, true);
  EXPECT_TRUE(absolute.color.data == relative.color.data);
  Plane emission;
  ASSERT_TRUE(planeFromImage(img, {"emission.R", "emission.G", "emission.B"}, emission));
  int lx = 0, ly = 0;
  for (int y = 0; y < emission.height; ++y)
    for (int x = 0; x < emission.width; ++x)
      if (emission.at(x, y, 1) > emission.at(lx, ly, 1)) lx = x, ly = y;
  ASSERT_GT(emission.at(lx, ly, 1), 10) << "the light was not hit";
  const int x = lx + 2 < emission.width ? lx + 2 : lx - 2, y = ly;
  ASSERT_EQ(emission.at(x, y, 1), 0) << "the light's pixel is not alone";
  const float c = relative.color.at(x, y, 1), scale = c * c + 0.01f;
  const float absRel = absolute.error.at(x, y, 1) / scale;
  const float relRel = relative.error.at(x, y, 1) / scale;
  std::printf(
      "two pixels from the light: relative error estimate %.3g smoothed absolutely, "
      "%.3g relatively\n",
      absRel, relRel);
  EXPECT_GT(absRel, 100.0f);
  EXPECT_LT(relRel, 1.0f);
  const PixelErrorEstimate est = estimatePixelError(img, "filtered", "nfor", {}, "input");
  ASSERT_FALSE(est.unseen.empty());
  EXPECT_GT(samplingWeight(est).at(x, y, 0), 100.0f);
  EXPECT_LT(est.error.at(x, y, 0), 1.0f);
}

// Emission planes for the edge tests: a light of radiance `kLe` covering
// rows [0, 4) of a 48 x 10 image (every sample hit it: no variance), the
// rest dark.
constexpr float kLe = 17;
struct EdgeInput {
  Plane emission{48, 10, 3}, variance{48, 10, 3};
  EdgeInput() {
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 48; ++x) set(x, y, kLe, 0);
  }
  void set(int x, int y, float e, float v) {
    for (int c = 0; c < 3; ++c) {
      emission.at(x, y, c) = e;
      variance.at(x, y, c) = v;
    }
  }
  // A pixel that `hits` of n samples found on the light: the mean and the
  // variance of the mean of those n values.
  void sampled(int x, int y, int hits, int n) {
    const double p = double(hits) / n;
    set(x, y, float(kLe * p), float(double(kLe) * kLe * p * (1 - p) / (n - 1)));
  }
};

// The row along the light's edge, 1 sample of 16 on the light at every
// eighth pixel and none elsewhere: the true share is a constant 1/128 (what
// the hits average to), which a filter keeping the samples' counts misses by
// their binomial noise. Smoothed along the row its squared error falls by
// more than half (each run of 7 pixels averages the counts), the row keeps
// its energy up to float rounding (the moves are exchanges), the error reported
// for it falls with it, and every pixel off the edge (the light, the dark
// rows, a lone hit below) is bitwise as it was.
TEST(EmissionEdges, ARowAlongALightsEdgeTakesItsMeanAndKeepsItsEnergy) {
  EdgeInput in;
  for (int x = 0; x < 48; ++x) in.sampled(x, 4, x % 8 == 0 ? 1 : 0, 16);
  in.sampled(20, 8, 1, 16);  // a lone hit, beside no covered pixel
  const SmoothedEmission smoothed = smoothEmissionEdges(in.emission, in.variance, 3);
  const Plane& out = smoothed.emission;
  const double truth = kLe / 128.0;
  double before = 0, after = 0, eIn = 0, eOut = 0, estimated = 0;
  for (int x = 0; x < 48; ++x) {
    const double a = in.emission.at(x, 4, 1), b = out.at(x, 4, 1);
    before += (a - truth) * (a - truth);
    after += (b - truth) * (b - truth);
    eIn += a;
    eOut += b;
    estimated += smoothed.variance.at(x, 4, 1);
  }
  std::printf("edge row: squared error %.4g -> %.4g (estimated %.4g), energy kept %.4f\n", before,
              after, estimated, eOut / eIn);
  EXPECT_LT(after, 0.5 * before);
  EXPECT_NEAR(eOut / eIn, 1.0, 1e-6);
  // The reported error follows the smoothing down (the input's variance
  // overstates it by the factor the smoothing gained) to within a factor 3.
  EXPECT_GT(estimated, after / 3);
  EXPECT_LT(estimated, after * 3);
  for (int y = 0; y < 10; ++y) {
    if (y == 4) continue;
    for (int x = 0; x < 48; ++x)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(out.at(x, y, c), in.emission.at(x, y, c)) << x << "," << y;
      }
  }
}

// A light smaller than a pixel hit once, a light one pixel large (each of
// its neighbours has it on a different side, so no run forms) and a pixel
// between two lights (covered on two sides) are kept as sampled.
TEST(EmissionEdges, LoneHitsSmallLightsAndCornersAreKept) {
  Plane e(24, 24, 3), v(24, 24, 3);
  auto put = [&](int x, int y, float value, float var) {
    for (int c = 0; c < 3; ++c) e.at(x, y, c) = value, v.at(x, y, c) = var;
  };
  put(3, 3, kLe / 16, kLe * kLe / 256.0f);  // one hit of 16
  put(12, 12, kLe, 0);                      // a light of one pixel
  put(11, 12, kLe / 16, kLe * kLe / 256.0f);
  put(13, 12, kLe / 8, kLe * kLe / 128.0f);
  for (int x = 0; x < 24; ++x) put(x, 18, kLe, 0), put(x, 20, kLe, 0);  // a gap between lights
  for (int x = 0; x < 24; x += 3) put(x, 19, kLe / 16, kLe * kLe / 256.0f);
  const SmoothedEmission out = smoothEmissionEdges(e, v, 3);
  EXPECT_TRUE(out.emission.data == e.data);
  EXPECT_TRUE(out.variance.data == v.data);
}

// Consistency: along an edge whose true share changes from pixel to pixel
// (a curved light's rim), the values are the truth and their variance of
// the mean falls as 1/n. The change made shrinks at every doubling of n
// and is under 1% of the row's values at 4096 samples: the smoothing tends
// to the identity as the samples grow.
TEST(EmissionEdges, TheChangeVanishesAsTheSamplesGrow) {
  double last = INFINITY;
  for (int n = 16; n <= 4096; n *= 2) {
    EdgeInput in;
    for (int x = 0; x < 48; ++x) {
      const double p = 0.05 + 0.4 * (x % 5 == 0) + 0.2 * ((x / 7) % 2);
      in.set(x, 4, float(kLe * p), float(double(kLe) * kLe * p * (1 - p) / n));
    }
    const Plane out = smoothEmissionEdges(in.emission, in.variance, 3).emission;
    double change = 0, total = 0;
    for (int x = 0; x < 48; ++x) {
      change += std::abs(out.at(x, 4, 1) - in.emission.at(x, 4, 1));
      total += in.emission.at(x, 4, 1);
    }
    std::printf("%5d samples: change %.4g of the row\n", n, change / total);
    EXPECT_LT(change / total, last) << n;
    last = change / total;
  }
  EXPECT_LT(last, 0.01);
}

}  // namespace
}  // namespace kiln::test
