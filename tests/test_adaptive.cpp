// Adaptive sampling: the allocation policy on synthetic error maps (budget
// met exactly, samples follow the error, a missed pixel beside a hit is not
// starved, pooling, minimum, maximum and growth per pass), the
// film's EXR round trip that continuing a render relies on, and the CLI's
// fused and staged runs (bitwise the same, whatever the thread count), with
// bad sample maps as clear errors.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <numeric>

#include "reconstruct/adaptive/adaptive_plan.h"
#include "reconstruct/adaptive/sample_allocation.h"
#include "render/core/error.h"
#include "render/core/hash.h"
#include "render/film/sample_map.h"
#include "render/io/image_io.h"
#include "tests/cli_helpers.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

Plane randomErrorMap(int w, int h, uint64_t seed) {
  Plane e(w, h, 1);
  for (size_t i = 0; i < e.data.size(); ++i)
    e.data[i] = float(std::pow(10.0, -4 + 4 * toUnitFloat(hash4(seed, i, 0, 0))));
  return e;
}

uint64_t sum(const std::vector<uint32_t>& v) {
  return std::accumulate(v.begin(), v.end(), uint64_t(0));
}

TEST(Allocation, MeetsTheBudgetExactly) {
  const int w = 37, h = 23;  // not a multiple of anything
  for (uint64_t seed : {1, 2, 3})
    for (double target : {4.0, 7.5, 16.0, 100.0}) {
      const Plane e = randomErrorMap(w, h, seed);
      std::vector<uint32_t> current(size_t(w) * h, 2);
      current[5] = 9;  // an uneven start
      const auto add = allocateSamples(e, current, target, {});
      EXPECT_EQ(sum(add) + sum(current), uint64_t(std::llround(target * w * h)))
          << "target " << target << " seed " << seed;
    }
  // No error anywhere: the budget is still spent (evenly), never more.
  const std::vector<uint32_t> current(64, 4);
  const auto add = allocateSamples(Plane(8, 8, 1, 0.f), current, 8, {});
  EXPECT_EQ(sum(add), 64u * 4);
  for (uint32_t a : add) EXPECT_EQ(a, 4u);
  // Already at the budget: nothing more.
  EXPECT_EQ(sum(allocateSamples(randomErrorMap(8, 8, 1), current, 4, {})), 0u);
}

TEST(Allocation, SendsMostSamplesToTheBadRegion) {
  const int w = 64, h = 64;
  Plane e(w, h, 1, 1e-4f);
  for (int y = 40; y < 48; ++y)
    for (int x = 8; x < 16; ++x) e.at(x, y, 0) = 1.0f;  // 64 of 4096 pixels
  const std::vector<uint32_t> current(size_t(w) * h, 4);
  const auto add = allocateSamples(e, current, 8, {});
  // The region grown by the blur and dilation radii (2 + 1).
  uint64_t inside = 0;
  for (int y = 37; y < 51; ++y)
    for (int x = 5; x < 19; ++x) inside += add[size_t(y) * w + x];
  // 196 of 4096 pixels (4.8%) take more than half the new samples.
  EXPECT_GT(double(inside) / double(sum(add)), 0.5);
  // The rest still reach the minimum, ceil(sqrt(8)) = 3 (they had 4).
  for (size_t i = 0; i < add.size(); ++i) EXPECT_GE(current[i] + add[i], 3u);
}

// A pixel whose first samples all missed what its neighbour saw has no
// observed error at all; the smoothing and dilation must still send it
// samples (issue 22: zero observed variance is not zero error).
TEST(Allocation, AMissedRegionBesideAHitGetsSamples) {
  const int w = 64, h = 64;
  // Errors spread over two decades, as a render's are.
  Plane e(w, h, 1);
  for (size_t i = 0; i < e.data.size(); ++i)
    e.data[i] = float(std::pow(10.0, -4 + 2 * toUnitFloat(hash4(5, i, 0, 0))));
  for (int y = 30; y < 33; ++y)
    for (int x = 30; x < 33; ++x) e.at(x, y, 0) = 0.f;  // missed: no variance
  e.at(29, 29, 0) = 1.f;                                // the neighbour that hit
  const std::vector<uint32_t> current(size_t(w) * h, 8);
  const uint32_t mean = 8;  // the average pixel's new samples
  const auto add = allocateSamples(e, current, 16, {});
  for (int y = 30; y < 33; ++y)
    for (int x = 30; x < 33; ++x) EXPECT_GT(add[size_t(y) * w + x], mean) << x << "," << y;
  // Without the prior the error clamp makes the hit one more noisy pixel,
  // and the missed ones get less than the average.
  AllocationOptions noPrior;
  noPrior.missedPrior = false;
  EXPECT_LT(allocateSamples(e, current, 16, noPrior)[size_t(31) * w + 31], mean);
}

TEST(Allocation, PoolingJudgesAPixelByItsTile) {
  Plane e(8, 8, 1, 1e-4f);
  e.at(1, 1, 0) = 1.f;  // one of the top-left 4x4 tile's 16 pixels
  AllocationOptions opt;
  opt.pool = 4;
  opt.smooth = 0;
  opt.dilate = 0;
  opt.clampQuantile = 1;
  const Plane p = prepareErrorMap(e, opt);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(p.at(x, y, 0), x < 4 && y < 4 ? 1.f : 1e-4f);
}

TEST(Allocation, GrowthPerPassIsCapped) {
  Plane e(16, 16, 1, 1e-4f);
  e.at(5, 5, 0) = 1.f;
  const std::vector<uint32_t> current(256, 8);
  AllocationOptions opt;
  opt.clampQuantile = 1;
  opt.maxGrowth = 3;
  const auto add = allocateSamples(e, current, 16, opt);
  EXPECT_EQ(sum(add), 256u * 8);
  uint32_t most = 0;
  for (uint32_t a : add) most = std::max(most, 8 + a);
  EXPECT_EQ(most, 24u);  // 3x its 8
  opt.maxGrowth = 0;
  EXPECT_GT(8 + allocateSamples(e, current, 16, opt)[5 * 16 + 5], 24u);  // uncapped
  // A cap below the average's growth gives way to it: the budget is met.
  opt.maxGrowth = 1.5;
  EXPECT_EQ(sum(allocateSamples(e, current, 16, opt)), 256u * 8);
}

TEST(Allocation, MinimumGrowsWithTheBudgetAndMaximumHolds) {
  EXPECT_EQ(minimumSpp(16, 0), 4u);
  EXPECT_EQ(minimumSpp(1024, 0), 32u);
  EXPECT_EQ(minimumSpp(1024, 0.25), 256u);
  EXPECT_LT(minimumSpp(64, 0), minimumSpp(4096, 0));
  // One pixel with all the error: every other pixel still gets the minimum,
  // and that pixel no more than maxFactor times the average.
  for (double target : {16.0, 256.0}) {
    Plane e(16, 16, 1, 0.f);
    e.at(3, 3, 0) = 1;
    const std::vector<uint32_t> current(256, 1);
    AllocationOptions opt;
    opt.maxFactor = 4;
    opt.smooth = 0;
    opt.dilate = 0;
    opt.clampQuantile = 1;
    const auto add = allocateSamples(e, current, target, opt);
    uint32_t lo = ~0u, hi = 0;
    for (size_t i = 0; i < add.size(); ++i) {
      lo = std::min(lo, current[i] + add[i]);
      hi = std::max(hi, current[i] + add[i]);
    }
    EXPECT_GE(lo, minimumSpp(target, 0)) << target;
    EXPECT_LE(hi, uint32_t(4 * target)) << target;
    EXPECT_EQ(current[3 * 16 + 3] + add[3 * 16 + 3], uint32_t(4 * target)) << target;
  }
}

TEST(Allocation, IsAPureFunctionOfItsInputs) {
  const Plane e = randomErrorMap(50, 30, 7);
  const std::vector<uint32_t> current(1500, 3);
  EXPECT_EQ(allocateSamples(e, current, 12, {}), allocateSamples(e, current, 12, {}));
}

TEST(Allocation, RejectsMismatchedSizesAndBadOptions) {
  const std::vector<uint32_t> current(10, 1);
  EXPECT_THROW(allocateSamples(Plane(4, 4, 1), current, 4, {}), Error);
  AllocationOptions bad;
  bad.maxFactor = 0.5;
  EXPECT_THROW(allocateSamples(Plane(5, 2, 1), current, 4, bad), Error);
  EXPECT_THROW(allocateSamples(Plane(5, 2, 1), current, -1, {}), Error);
}

TEST(FilmRoundTrip, ContinuingARenderMatchesOneLongerRender) {
  auto scene = sceneFromString(furnaceScene(0.5, 1.0, 3));
  auto integrator = createIntegrator("path", scene->integratorNode());
  auto sampler = createSampler("independent", 3, 8);
  RenderOptions opt;
  opt.spp = 8;
  Film whole(scene->width(), scene->height());
  renderFilm(*scene, *integrator, *sampler, whole, opt);
  opt.spp = 4;
  Film part(scene->width(), scene->height());
  renderFilm(*scene, *integrator, *sampler, part, opt);
  Film cont = filmFromImage(filmToImage(part, {}), "part");
  renderFilm(*scene, *integrator, *sampler, cont, opt);
  for (int y = 0; y < whole.height(); ++y)
    for (int x = 0; x < whole.width(); ++x) {
      const PixelStats &a = whole.pixel(x, y), &b = cont.pixel(x, y);
      ASSERT_EQ(a.n, b.n);
      ASSERT_EQ(a.nA, b.nA);
      ASSERT_EQ(a.nB, b.nB);
      // The same samples; only the float round trip of the first four differs.
      for (int k = 0; k < kSampleValues; ++k) {
        EXPECT_NEAR(a.mean[k], b.mean[k], 1e-6 * (1 + std::abs(a.mean[k])));
        EXPECT_NEAR(a.meanA[k], b.meanA[k], 1e-6 * (1 + std::abs(a.meanA[k])));
        EXPECT_NEAR(a.varianceOfMean(k), b.varianceOfMean(k), 1e-5 * (1e-6 + a.varianceOfMean(k)));
      }
    }
}

TEST(FilmRoundTrip, RejectsACorruptFilm) {
  Film f(2, 2);
  Image img = filmToImage(f, {});
  img.data[size_t(img.channel("spp"))] = 2.5f;
  EXPECT_THROW(filmFromImage(img, "x.exr"), Error);
  img = filmToImage(f, {});
  img.data[size_t(img.channel("spp"))] = 3;  // halves no longer add up
  EXPECT_THROW(filmFromImage(img, "x.exr"), Error);
  img = filmToImage(f, {});
  img.channels[size_t(img.channel("sppHalfA"))] = "other";
  try {
    filmFromImage(img, "x.exr");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sppHalfA"), std::string::npos) << e.what();
  }
}

TEST(PassSchedule, DoublesUpToTheBudget) {
  EXPECT_EQ(initialSpp(16), 8);
  EXPECT_EQ(passTargets(16), std::vector<double>({16}));
  EXPECT_EQ(initialSpp(64), 32);
  EXPECT_EQ(passTargets(100), std::vector<double>({100}));
  EXPECT_EQ(initialSpp(4), 2);
  EXPECT_EQ(initialSpp(1), 1);
  EXPECT_TRUE(passTargets(1).empty());
  EXPECT_TRUE(passTargets(2).empty());
}

// Every channel of b that a also has is bitwise equal.
void expectSameChannels(const std::string& a, const std::string& b, size_t atLeast) {
  const Image x = readImage(a), y = readImage(b);
  ASSERT_EQ(x.width, y.width);
  ASSERT_EQ(x.height, y.height);
  size_t compared = 0;
  for (size_t c = 0; c < y.channels.size(); ++c) {
    const int i = x.channel(y.channels[c]);
    if (i < 0) continue;
    ++compared;
    for (int py = 0; py < x.height; ++py)
      for (int px = 0; px < x.width; ++px)
        ASSERT_EQ(x.at(px, py, i), y.at(px, py, int(c)))
            << y.channels[c] << " at (" << px << ", " << py << ") of " << a << " and " << b;
  }
  EXPECT_GE(compared, atLeast);
}

TEST_F(Cli, AdaptiveFusedEqualsStagedBitwiseOnAnyThreadCount) {
  const std::string scene = cornell + " -D resx=32 -D resy=32 -q";
  // Fused, budget 32: a uniform 16-spp pass, then one adaptive pass to 32.
  // Staged with --adaptive-error halves; fused runs each thread count.
  for (const std::string est : {"filtered", "halves"}) {
    const std::string f1 = out("fused1-" + est + ".exr"), f2 = out("fused2-" + est + ".exr");
    const std::string flags = " --adaptive-error " + est;
    ASSERT_EQ(
        kiln("render " + scene + " --adaptive --budget 32 --threads 1" + flags + " -o " + f1).code,
        0);
    ASSERT_EQ(
        kiln("render " + scene + " --adaptive --budget 32 --threads 2" + flags + " -o " + f2).code,
        0);
    expectSameChannels(f1, f2, 45);  // the film's 44 channels and error

    const std::string p0 = out("p0.exr"), map = out("map.exr"), p1 = out("p1.exr");
    ASSERT_EQ(kiln("render " + scene + " --spp 16 -o " + p0).code, 0);
    const CliResult a = kiln("adapt " + p0 + " --budget 32" + flags + " -o " + map);
    ASSERT_EQ(a.code, 0) << a.output;
    const CliResult r =
        kiln("render " + scene + " --sample-map " + map + " --accumulate " + p0 + " -o " + p1);
    ASSERT_EQ(r.code, 0) << r.output;
    expectSameChannels(f1, p1, 44);  // all but the fused run's error AOV
    const Image img = readImage(p1);
    EXPECT_EQ(img.metadata.at("kiln:spp"), "32");
    EXPECT_GE(readImage(f1).channel("error"), 0);
  }
}

TEST_F(Cli, AdaptiveRenderSpendsTheBudgetAndStopsOnTargetError) {
  const std::string o = out("a.exr");
  const CliResult r =
      kiln("render " + cornell +
           " -D resx=32 -D resy=32 -q --adaptive --budget 8 --filter nlmeans -o " + o);
  ASSERT_EQ(r.code, 0) << r.output;
  const Image img = readImage(o);
  double total = 0;
  const int spp = img.channel("spp");
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) total += img.at(x, y, spp);
  EXPECT_EQ(total, 8.0 * 32 * 32);
  EXPECT_GE(img.channel("error.R"), 0);
  EXPECT_EQ(img.metadata.at("kiln:filter"), "nlmeans");
  // A target already met after the first pass stops there.
  const CliResult t = kiln("render " + cornell +
                           " -D resx=32 -D resy=32 -q --adaptive --budget 64 --target-error 1e9 "
                           "--adaptive-error variance -o " +
                           o);
  ASSERT_EQ(t.code, 0) << t.output;
  EXPECT_NE(t.output.find("(target met)"), std::string::npos) << t.output;
  EXPECT_EQ(readImage(o).metadata.at("kiln:spp"), "32");
}

// kiln adapt's error map holds the estimate and, for `filtered` on a film
// with an emission AOV, `unseen` beside it: largest beside the sub-pixel
// light, whose samples saw emission, and not part of the estimate there.
TEST_F(Cli, AdaptErrorMapHoldsTheEstimateAndUnseen) {
  const std::string scene = std::string(KILN_SOURCE_DIR) + "/tests/scenes/sub-pixel-light.xml";
  const std::string p0 = out("p0.exr"), map = out("map.exr"), err = out("err.exr");
  ASSERT_EQ(kiln("render " + scene + " -q --spp 16 --seed 7 -o " + p0).code, 0);
  const CliResult r = kiln("adapt " + p0 + " --budget 32 -o " + map + " --error-map " + err);
  ASSERT_EQ(r.code, 0) << r.output;
  const Image e = readImage(err);
  const int error = e.channel("error"), unseen = e.channel("unseen");
  ASSERT_GE(error, 0);
  ASSERT_GE(unseen, 0);
  float most = 0, errorThere = 0;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x)
      if (e.at(x, y, unseen) > most) {
        most = e.at(x, y, unseen);
        errorThere = e.at(x, y, error);
      }
  EXPECT_GT(most, 10 * errorThere);
  const CliResult v = kiln("adapt " + p0 + " --budget 32 -o " + map + " --error-map " + err +
                           " --adaptive-error variance");
  ASSERT_EQ(v.code, 0) << v.output;
  EXPECT_LT(readImage(err).channel("unseen"), 0);
}

TEST_F(Cli, BadSampleMapsAreClearErrors) {
  const std::string scene = cornell + " -D resx=16 -D resy=16 -q";
  const std::string p0 = out("p0.exr"), map = out("map.exr");
  ASSERT_EQ(kiln("render " + scene + " --spp 4 -o " + p0).code, 0);
  ASSERT_EQ(kiln("adapt " + p0 + " --budget 8 --adaptive-error variance -o " + map).code, 0);
  // The right map, applied to another film.
  expectFailure("render " + scene + " --sample-map " + map, {"map.exr", "planned for a film"});
  // Wrong size.
  const std::string p8 = out("p8.exr"), map8 = out("map8.exr");
  ASSERT_EQ(kiln("render " + cornell + " -D resx=8 -D resy=8 -q --spp 4 -o " + p8).code, 0);
  ASSERT_EQ(kiln("adapt " + p8 + " --budget 8 --adaptive-error variance -o " + map8).code, 0);
  expectFailure("render " + scene + " --sample-map " + map8 + " --accumulate " + p0,
                {"map8.exr", "is 8x8", "16x16"});
  // Not a sample map at all, and a corrupt one.
  expectFailure("render " + scene + " --sample-map " + p0 + " --accumulate " + p0,
                {"p0.exr", "not a sample map"});
  SampleMap m = readSampleMap(map);
  writeSampleMap(m, out("ok.exr"));
  std::vector<float> bad(256, 1.5f);
  RenderMetadata md;
  md.numbers["sampleMapVersion"] = 1;
  md.numbers["budget"] = 8;
  md.strings["filmSamples"] = "1024";
  md.strings["estimator"] = "variance";
  writeImageEXR(bad, 16, 16, {"samples"}, out("frac.exr"), md);
  expectFailure("render " + scene + " --sample-map " + out("frac.exr") + " --accumulate " + p0,
                {"frac.exr", "not a whole number"});
  md.numbers["sampleMapVersion"] = 7;
  writeImageEXR(std::vector<float>(256, 1.f), 16, 16, {"samples"}, out("v7.exr"), md);
  expectFailure("render " + scene + " --sample-map " + out("v7.exr") + " --accumulate " + p0,
                {"v7.exr", "version 7"});
  fs::resize_file(out("ok.exr"), 100);
  expectFailure("render " + scene + " --sample-map " + out("ok.exr") + " --accumulate " + p0,
                {"ok.exr"});
  // Continuing with another seed, or mixing fused and staged.
  expectFailure("render " + scene + " --accumulate " + p0 + " --seed 5", {"p0.exr", "seed"});
  expectFailure("render " + scene + " --adaptive --accumulate " + p0, {"--adaptive"});
  expectFailure("render " + scene + " --budget 8", {"--adaptive"});
  expectFailure("render " + scene + " --adaptive --adaptive-error nope", {"nope", "halves"});
}

}  // namespace
}  // namespace kiln::test
