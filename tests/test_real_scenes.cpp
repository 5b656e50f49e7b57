// veach-mis and veach-bidir, loaded unmodified, against Bitterli's Tungsten
// references box-downsampled to our resolution, at the depths the references
// were rendered with (veach-mis: direct light only, max_depth 2; veach-bidir:
// max_depth 6; see ../shared/scenes/README.md).
//
// The references used a tent pixel filter, which blurs every very bright edge
// (the lights and their mirror images on the plates), so reference pixels
// brighter than 5 and their 2-pixel neighbourhood are masked, as for the
// Cornell box. The reference's own noise is estimated from neighbouring
// reference pixels (an overestimate where the image has gradients).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "reconstruct/metrics/metrics.h"
#include "render/io/image_io.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

struct Comparison {
  RGBImage mine, ref, mineVar, refVar;
  std::vector<unsigned char> mask;  // 1 where compared
};

Comparison compareFilm(const std::string& scene, const Film& film);

Comparison compare(const std::string& scene, int w, int h, int depth, int spp,
                   const std::string& integrator = "path") {
  const std::string scenePath = sharedPath("scenes/" + scene + "/scene.xml");
  SceneOverrides ov;
  ov.defines = {{"resx", std::to_string(w)},
                {"resy", std::to_string(h)},
                {"max_depth", std::to_string(depth)}};
  ov.rfilter = "box";
  auto s = Scene::load(scenePath, ov);
  return compareFilm(scene, renderScene(*s, integrator, spp));
}

Comparison compareFilm(const std::string& scene, const Film& film) {
  const std::string refPath = sharedPath("scenes/" + scene + "/TungstenRender.exr");
  const int w = film.width(), h = film.height();
  Comparison c;
  const RGBImage full = rgbOf(readImage(refPath), refPath);
  const int f = full.width / w;
  EXPECT_EQ(full.height / h, f);
  c.ref = boxDownsample(full, f);
  c.mine = c.mineVar = c.refVar = c.ref;
  c.mask = maskBlocksNear(full, f, 2,
                          [&](int, int, int u, int v) { return brightPixel(full, u, v, 5); });
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        const size_t i = (size_t(y) * w + x) * 3 + ch;
        c.mine.rgb[i] = float(film.pixel(x, y).mean[ch]);
        c.mineVar.rgb[i] = float(film.pixel(x, y).varianceOfMean(ch));
        c.refVar.rgb[i] = float(referenceBlockVariance(full, f, x, y, ch));
      }
  return c;
}

// The relMSE that noise alone would give: mean of (var_mine + var_ref) / (r^2 + 0.01).
double noiseRelMSE(const Comparison& c) {
  double s = 0;
  size_t n = 0;
  for (size_t p = 0; p < c.mask.size(); ++p) {
    if (!c.mask[p]) continue;
    for (int ch = 0; ch < 3; ++ch) {
      const double r = c.ref.rgb[p * 3 + ch];
      s += (c.mineVar.rgb[p * 3 + ch] + c.refVar.rgb[p * 3 + ch]) / (r * r + 0.01);
      ++n;
    }
  }
  return s / double(n);
}

bool haveShared() {
  return std::filesystem::exists(sharedPath("scenes/veach-mis/scene.xml"));
}

// Region sums z-tested, with the 1% systematic tolerance the references
// themselves carry (Tungsten re-rendered at depth 2 agreed with the veach-mis
// reference to within +-1% in every block).
void expectRegionMatches(const Comparison& c, const std::vector<unsigned char>& region,
                         const std::string& name) {
  double m = 0, r = 0, v = 0;
  size_t n = 0;
  for (size_t p = 0; p < region.size(); ++p) {
    if (!region[p] || !c.mask[p]) continue;
    for (int ch = 0; ch < 3; ++ch) {
      m += c.mine.rgb[p * 3 + ch];
      r += c.ref.rgb[p * 3 + ch];
      v += c.mineVar.rgb[p * 3 + ch] + c.refVar.rgb[p * 3 + ch];
    }
    ++n;
  }
  ASSERT_GT(n, 20u) << name;
  const double ratio = m / r, sdRatio = std::sqrt(v) / r;
  std::printf("  %-12s %4zu px: mine/ref = %.4f (noise sd %.4f)\n", name.c_str(), n, ratio,
              sdRatio);
  EXPECT_LT(std::abs(ratio - 1), 0.01 + normalCritical(1e-3) * sdRatio) << name;
}

// Each plate and the floor of veach-mis at w x h, found by which shape each
// pixel's centre ray hits.
std::map<std::string, std::vector<unsigned char>> veachMisRegions(int w, int h) {
  SceneOverrides ov;
  ov.defines = {{"resx", std::to_string(w)}, {"resy", std::to_string(h)}};
  auto s = Scene::load(sharedPath("scenes/veach-mis/scene.xml"), ov);
  std::map<std::string, std::vector<unsigned char>> regions;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Hit hit;
      if (!s->intersect(s->camera().generateRay(x + 0.5f, y + 0.5f), hit)) continue;
      auto& r = regions[hit.shape->id];
      r.resize(size_t(w) * h, 0);
      r[size_t(y) * w + x] = 1;
    }
  return regions;
}

// relMSE against the reference within noise plus the 2.6e-4 Tungsten measured
// between two of its own depth-2 renders and the reference (the references'
// systematic floor), and each plate within 1% + noise.
void expectVeachMisMatches(const std::string& integrator, int spp) {
  const int w = 128, h = 72;
  const Comparison c = compare("veach-mis", w, h, 2, spp, integrator);
  const double rel = relMSE(c.mine, c.ref, c.mask), noise = noiseRelMSE(c);
  std::printf("veach-mis 128x72 depth 2, %s %d spp: relMSE %.3g, noise alone %.3g\n",
              integrator.c_str(), spp, rel, noise);
  EXPECT_LT(rel, 2 * noise + 2.6e-4);
  auto regions = veachMisRegions(w, h);
  for (const char* plate : {"Smooth", "Glossy", "Rough", "SuperRough"}) {
    ASSERT_TRUE(regions.count(plate)) << plate;
    expectRegionMatches(c, regions[plate], plate);
  }
}

// bdpt is unbiased with several lights (Tungsten's converges 4.8% dark here):
// it matches the reference as path does. Its pixels of one pass share light
// subpaths, so the per-pixel noise sums slightly understate a region's noise;
// the 1% allowance covers that.
TEST(VeachMis, BdptMatchesTheReferenceAtDepth2) {
  ASSERT_TRUE(haveShared()) << sharedMissing(sharedPath("scenes/veach-mis/scene.xml"));
  expectVeachMisMatches("bdpt", 256);
}

TEST(VeachMis, MatchesTheReferenceAtDepth2) {
  ASSERT_TRUE(haveShared()) << sharedMissing(sharedPath("scenes/veach-mis/scene.xml"));
  expectVeachMisMatches("path", 1024);
}

TEST(VeachBidir, MatchesTheReferenceAtDepth6) {
  ASSERT_TRUE(haveShared()) << sharedMissing(sharedPath("scenes/veach-mis/scene.xml"));
  const int w = 128, h = 128;
  Comparison c = compare("veach-bidir", w, h, 6, 512);
  // The reference holds specular fireflies inside the glass egg (and ours at
  // 512 spp has its own): drop the worst 0.1% of pixels from the relMSE.
  std::vector<std::pair<double, size_t>> err;
  for (size_t p = 0; p < c.mask.size(); ++p) {
    double e = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const double r = c.ref.rgb[p * 3 + ch], d = c.mine.rgb[p * 3 + ch] - r;
      e += d * d / (r * r + 0.01);
    }
    err.push_back({e, p});
  }
  std::sort(err.rbegin(), err.rend());
  for (size_t i = 0; i < err.size() / 1000 + 1; ++i) c.mask[err[i].second] = 0;
  const double rel = relMSE(c.mine, c.ref, c.mask), noise = noiseRelMSE(c);
  std::printf("veach-bidir 128x128 depth 6, 512 spp: robust relMSE %.3g, noise alone %.3g\n", rel,
              noise);
  EXPECT_LT(rel, 2 * noise + 2.6e-4);
  // Median ratio of 16x16-pixel blocks, the measure the README gives (1.001
  // for Tungsten at depth 6).
  std::vector<double> ratios;
  for (int by = 0; by < h; by += 16)
    for (int bx = 0; bx < w; bx += 16) {
      std::vector<unsigned char> block(c.mask.size(), 0);
      double m = 0, r = 0;
      for (int y = by; y < by + 16; ++y)
        for (int x = bx; x < bx + 16; ++x)
          for (int ch = 0; ch < 3; ++ch) {
            m += c.mine.rgb[(size_t(y) * w + x) * 3 + ch];
            r += c.ref.rgb[(size_t(y) * w + x) * 3 + ch];
          }
      ratios.push_back(m / r);
    }
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  const double median = ratios[ratios.size() / 2];
  std::printf("veach-bidir median 16x16 block ratio mine/ref: %.4f\n", median);
  EXPECT_NEAR(median, 1.0, 0.01);
}

// More bounces only add light: with the same seed, every sample of a depth-65
// render repeats the depth-limited one's first vertices (same random numbers,
// roulette starts at depth 5) and adds non-negative terms, so no pixel may be
// darker, and the image must be brighter overall.
void expectDeeperIsBrighter(const std::string& scene, int w, int h, int shallow) {
  SceneOverrides ov;
  ov.defines = {{"resx", std::to_string(w)}, {"resy", std::to_string(h)}, {"max_depth", "65"}};
  auto deep = Scene::load(sharedPath("scenes/" + scene + "/scene.xml"), ov);
  ov.defines["max_depth"] = std::to_string(shallow);
  auto flat = Scene::load(sharedPath("scenes/" + scene + "/scene.xml"), ov);
  const Film a = renderScene(*deep, "path", 16), b = renderScene(*flat, "path", 16);
  double sa = 0, sb = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        const double va = a.pixel(x, y).mean[ch], vb = b.pixel(x, y).mean[ch];
        EXPECT_GE(va, vb * (1 - 1e-5) - 1e-7) << scene << " pixel " << x << "," << y;
        sa += va;
        sb += vb;
      }
  std::printf("%s: depth 65 / depth %d brightness = %.4f\n", scene.c_str(), shallow, sa / sb);
  EXPECT_GT(sa, sb * 1.01);
}

TEST(RealScenes, Depth65IsNeverDarker) {
  ASSERT_TRUE(haveShared()) << sharedMissing(sharedPath("scenes/veach-mis/scene.xml"));
  expectDeeperIsBrighter("veach-mis", 64, 36, 2);
  expectDeeperIsBrighter("veach-bidir", 48, 48, 6);
}

// The scene bdpt is for: light reaches the lamps' surroundings through a
// lamp shade and a glossy reflector, which camera paths rarely find. At equal
// wall time (an 8 s limit each, 2 threads) bdpt must beat path by at least 4x
// in relMSE against the reference (a chosen margin; measured here: 0.0039 vs
// path's 0.21 at equal time, 54x).
TEST(VeachBidir, BdptBeatsPathAtEqualTime) {
  ASSERT_TRUE(haveShared()) << sharedMissing(sharedPath("scenes/veach-mis/scene.xml"));
  SceneOverrides ov;
  ov.defines = {{"resx", "128"}, {"resy", "128"}, {"max_depth", "6"}};
  ov.rfilter = "box";
  auto s = Scene::load(sharedPath("scenes/veach-bidir/scene.xml"), ov);
  double rel[2], secs[2];
  int spp[2];
  const char* names[2] = {"path", "bdpt"};
  for (int i = 0; i < 2; ++i) {
    auto integrator = createIntegrator(names[i], s->integratorNode());
    auto sampler = createSampler("independent", 0, 1 << 20);
    Film film(s->width(), s->height());
    RenderOptions opt;
    opt.spp = 1 << 20;
    opt.timeLimit = 8;
    const RenderStats st = renderFilm(*s, *integrator, *sampler, film, opt);
    const Comparison c = compareFilm("veach-bidir", film);
    rel[i] = relMSE(c.mine, c.ref, c.mask);
    spp[i] = st.completedSpp;
    secs[i] = st.seconds;
    std::printf("veach-bidir 128x128 depth 6, %s: %d spp in %.1f s, relMSE %.4g\n", names[i],
                spp[i], st.seconds, rel[i]);
  }
  // Path stops at a wave boundary, often well before the limit: its relMSE
  // at bdpt's time is its own times (its seconds / bdpt's), as relMSE of an
  // unbiased estimator falls as 1 / time.
  const double pathAtEqualTime = rel[0] * secs[0] / secs[1];
  std::printf("path at bdpt's %.1f s: %.4g, %.1fx bdpt's\n", secs[1], pathAtEqualTime,
              pathAtEqualTime / rel[1]);
  EXPECT_LT(rel[1], pathAtEqualTime / 4);
}

// Wig42's staircase (774 OBJ files, ten JPEG textures, roughplastic,
// bumpmap) loads unmodified: every shape but the 20 whose triangles are all
// degenerate, one area light, a warning naming the left-out ones; a small
// render is finite everywhere and lit, and the wood floor's albedo (the
// JPEG decoded and mapped) differs from pixel to pixel, where an untextured
// BSDF's albedo would be one constant.
TEST(Staircase, LoadsUnmodifiedAndRenders) {
  const std::string path = sharedPath("scenes/staircase/scene.xml");
  ASSERT_TRUE(std::filesystem::exists(path)) << sharedMissing(path);
  SceneOverrides ov;
  ov.defines = {{"resx", "36"}, {"resy", "64"}};
  auto s = Scene::load(path, ov);
  EXPECT_EQ(s->shapes().size(), 774u - 20u + 1u);
  EXPECT_EQ(s->lightCount(), 1u);
  bool warned = false;
  for (const std::string& w : s->warnings())
    warned |=
        w.find("left out 20 shape(s) whose triangles are all degenerate") != std::string::npos;
  EXPECT_TRUE(warned);
  const Film film = renderScene(*s, "path", 8);
  double sum = 0, lo = INFINITY, hi = 0;
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x)
      for (int c = 0; c < 3; ++c) {
        const double v = film.pixel(x, y).mean[size_t(c)];
        ASSERT_TRUE(std::isfinite(v) && v >= 0) << x << " " << y;
        sum += v;
      }
  EXPECT_GT(sum, 0);
  // The floor fills the bottom rows; albedo.R is sample value 3.
  for (int x = 4; x < 32; ++x) {
    const double v = film.pixel(x, 60).mean[3];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GT(hi, lo * 1.1);
}

}  // namespace
}  // namespace kiln::test
