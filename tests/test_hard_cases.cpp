// Hard numerical cases, each with its expectation: a tiny light of extreme
// radiance, shading normals against the winding, grazing views, thin sheets,
// and veach-bidir's fireflies at 1-4 spp through every filter.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "reconstruct/filters/filter_io.h"
#include "reconstruct/metrics/metrics.h"
#include "render/core/hash.h"
#include "render/core/math.h"
#include "render/io/image_io.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

std::string camera(const std::string& origin, const std::string& target, int res,
                   const std::string& up = "0,1,0") {
  return R"(<sensor type="perspective"><float name="fov" value="40"/>
<transform name="to_world"><lookat origin=")" +
         origin + R"(" target=")" + target + R"(" up=")" + up + R"("/></transform>
<film type="hdrfilm"><integer name="width" value=")" +
         std::to_string(res) + R"("/><integer name="height" value=")" + std::to_string(res) +
         R"("/><rfilter type="box"/></film></sensor>)";
}

void expectAllFinite(const Film& f) {
  for (int y = 0; y < f.height(); ++y)
    for (int x = 0; x < f.width(); ++x)
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(f.pixel(x, y).mean[c]));
  EXPECT_EQ(f.rejectedSamples(), 0u);
}

// A floor lit by a light of area `area` and radiance `radiance` 1 unit above.
std::string floorUnderLight(double area, double radiance) {
  const double half = 0.5 * std::sqrt(area);  // the rectangle spans [-1, 1]^2
  return "<scene version=\"3.0.0\">" + camera("0,0,3", "0,0,0", 32) +
         R"(<shape type="rectangle"><transform name="to_world"><scale value="2"/></transform>
<bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape>
<shape type="rectangle"><boolean name="flip_normals" value="true"/>
<transform name="to_world"><scale value=")" +
         std::to_string(half) + R"("/><translate value="0,0,1"/></transform>
<emitter type="area"><rgb name="radiance" value=")" +
         std::to_string(radiance) + R"("/></emitter></shape></scene>)";
}

// Ray origins step past a surface by whole floats: the inline steps must be
// libm's nextafter exactly, at zero, signed zeros, subnormals, the largest
// float, infinities, and over random bit patterns of every exponent.
TEST(HardCases, NextFloatStepsAreNextafters) {
  std::vector<float> xs = {0.0f,  -0.0f,   0x1p-149f, -0x1p-149f, FLT_MIN,   -FLT_MIN, 1.0f,
                           -1.0f, FLT_MAX, -FLT_MAX,  INFINITY,   -INFINITY, 1e5f,     -3.5e-20f};
  for (uint64_t i = 0; i < 200000; ++i) {
    const float x = std::bit_cast<float>(uint32_t(hash4(3, i, 0, 0)));
    if (std::isfinite(x)) xs.push_back(x);
  }
  for (float x : xs) {
    ASSERT_EQ(std::bit_cast<uint32_t>(nextFloatUp(x)),
              std::bit_cast<uint32_t>(std::nextafter(x, INFINITY)))
        << x;
    ASSERT_EQ(std::bit_cast<uint32_t>(nextFloatDown(x)),
              std::bit_cast<uint32_t>(std::nextafter(x, -INFINITY)))
        << x;
  }
}

TEST(HardCases, TinyBrightLightMatchesANormalLightOfTheSamePower) {
  // Area 1e-6 at radiance 1e4 against area 1e-2 at radiance 1: the same power.
  auto tiny = sceneFromString(floorUnderLight(1e-6, 1e4));
  auto normal = sceneFromString(floorUnderLight(1e-2, 1.0));
  const Film ft = renderScene(*tiny, "path", 64, 0, 1);
  const Film fn = renderScene(*normal, "path", 64, 0, 1);
  expectAllFinite(ft);
  expectAllFinite(fn);
  // 4x4 blocks, leaving out the 2x2 central blocks where the normal light
  // hides the floor from the camera. The lights differ only by the normal
  // one's finite size (side 0.1 at distance 1: under 0.3% in irradiance), so
  // each block agrees within 1% plus 4 sigma of both estimates.
  int compared = 0;
  for (int by = 0; by < 8; ++by)
    for (int bx = 0; bx < 8; ++bx) {
      if ((bx == 3 || bx == 4) && (by == 3 || by == 4)) continue;
      double mt = 0, mn = 0, vt = 0, vn = 0;
      for (int y = by * 4; y < by * 4 + 4; ++y)
        for (int x = bx * 4; x < bx * 4 + 4; ++x) {
          mt += ft.pixel(x, y).mean[1] / 16;
          mn += fn.pixel(x, y).mean[1] / 16;
          vt += ft.pixel(x, y).varianceOfMean(1) / 256;
          vn += fn.pixel(x, y).varianceOfMean(1) / 256;
        }
      EXPECT_NEAR(mt, mn, 0.01 * mn + 4 * std::sqrt(vt + vn)) << "block " << bx << "," << by;
      // And the point-light formula: albedo/pi * L A / d^4 at the block's
      // centre, to 3% (the block's footprint curvature).
      const double px = (bx * 4 + 2 - 16) / 16.0 * std::tan(20 * kPi / 180) * 3;
      const double py = (by * 4 + 2 - 16) / 16.0 * std::tan(20 * kPi / 180) * 3;
      const double d2 = 1 + px * px + py * py;
      EXPECT_NEAR(mt, 0.5 / kPi * 0.01 / (d2 * d2), 0.03 * mt) << "block " << bx << "," << by;
      ++compared;
    }
  EXPECT_EQ(compared, 60);
}

TEST(HardCases, ShadingNormalsAgainstTheWindingDefineTheFront) {
  // The same quad wound both ways, its vertex normals always up, under a light:
  // the authored normals decide which side is the front, so both images agree.
  const fs::path dir = fs::path(testing::TempDir()) / "kiln_winding";
  fs::create_directories(dir);
  std::ofstream(dir / "up.obj") << "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nvn 0 0 1\n"
                                   "f 1//1 2//1 3//1\nf 1//1 3//1 4//1\n";
  std::ofstream(dir / "down.obj") << "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nvn 0 0 1\n"
                                     "f 1//1 3//1 2//1\nf 1//1 4//1 3//1\n";
  auto scene = [&](const std::string& obj) {
    return Scene::fromString("<scene version=\"3.0.0\">" + camera("0,-2,2", "0,0,0", 32) +
                                 R"(<shape type="obj"><string name="filename" value=")" + obj +
                                 R"("/>
<bsdf type="diffuse"/></shape>
<shape type="rectangle"><boolean name="flip_normals" value="true"/>
<transform name="to_world"><scale value="0.3"/><translate value="0,0,1"/></transform>
<emitter type="area"><rgb name="radiance" value="5"/></emitter></shape></scene>)",
                             dir.string());
  };
  const Film up = renderScene(*scene("up.obj"), "path", 16, 0, 2);
  const Film down = renderScene(*scene("down.obj"), "path", 16, 0, 2);
  expectAllFinite(down);
  double sum = 0;
  for (int y = 0; y < up.height(); ++y)
    for (int x = 0; x < up.width(); ++x) {
      sum += up.pixel(x, y).mean[0];
      EXPECT_NEAR(down.pixel(x, y).mean[0], up.pixel(x, y).mean[0],
                  1e-4 * (1 + up.pixel(x, y).mean[0]))
          << x << "," << y;
    }
  EXPECT_GT(sum, 1.0);  // and it is lit at all
}

TEST(HardCases, GrazingViewOfAPlaneUnderAUniformSky) {
  // Camera 1 cm above a plane of albedo 0.5 (1000 units wide), looking along
  // it, under a uniform sky of radiance 1: every plane pixel is exactly 0.5 in
  // expectation, every sky pixel 1, however grazing the view. Rows next to
  // the horizon are mixed and left out. Per-pixel z-tests at family-wise
  // significance 1e-3 (Sidak), with a floor on the standard error of 1e-4.
  auto s =
      sceneFromString("<scene version=\"3.0.0\">" + camera("0,0,0.01", "0,100,0", 32, "0,0,1") +
                      R"(<shape type="rectangle"><transform name="to_world">
<scale value="1000"/></transform><bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
</shape><emitter type="constant"><rgb name="radiance" value="1"/></emitter></scene>)");
  const Film f = renderScene(*s, "path", 64, 0, 3);
  expectAllFinite(f);
  const double z = normalCritical(sidak(1e-3, 32 * 28));
  int tested = 0;
  for (int y = 0; y < 32; ++y) {
    if (y >= 14 && y <= 17) continue;
    const double expected = y > 17 ? 0.5 : 1.0;
    for (int x = 0; x < 32; ++x) {
      const PixelStats& p = f.pixel(x, y);
      const double se = std::max(1e-4, std::sqrt(p.varianceOfMean(1)));
      EXPECT_LT(std::abs(p.mean[1] - expected), z * se)
          << "pixel " << x << "," << y << ": " << p.mean[1] << " expected " << expected;
      ++tested;
    }
  }
  EXPECT_EQ(tested, 32 * 28);
}

TEST(HardCases, ThinSheetLetsNoLightThrough) {
  // Two sheets 1e-4 apart, the upper facing a light, the lower facing down
  // into an empty void seen by the camera: any light on the lower sheet came
  // through the gap or the surfaces, so every pixel must be exactly 0.
  const std::string sheets = R"(
<shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>
<bsdf type="diffuse"/></shape>
<shape type="rectangle"><boolean name="flip_normals" value="true"/>
<transform name="to_world"><scale value="10"/><translate value="0,0,-0.0001"/></transform>
<bsdf type="diffuse"/></shape>
<shape type="rectangle"><boolean name="flip_normals" value="true"/>
<transform name="to_world"><scale value="0.5"/><translate value="0,0,1"/></transform>
<emitter type="area"><rgb name="radiance" value="100"/></emitter></shape></scene>)";
  auto below =
      sceneFromString("<scene version=\"3.0.0\">" + camera("0,0,-3", "0,0,0", 32) + sheets);
  auto above =
      sceneFromString("<scene version=\"3.0.0\">" + camera("0,-0.5,0.8", "0,0,0", 32) + sheets);
  const Film fb = renderScene(*below, "path", 64, 0, 4);
  double maxBelow = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      for (int c = 0; c < 3; ++c) maxBelow = std::max(maxBelow, fb.pixel(x, y).mean[c]);
  EXPECT_EQ(maxBelow, 0.0);
  const Film fa = renderScene(*above, "path", 4, 0, 4);
  EXPECT_GT(fa.pixel(16, 16).mean[0], 0.1);  // the upper sheet is lit
}

TEST(HardCases, BidirFirefliesThroughEveryFilterStayFiniteAndDoNotSpread) {
  // veach-bidir at 128x128, depth 6, 1-4 spp. Check: every output is finite,
  // and no filter makes more "hot" pixels than its input had, a hot pixel
  // being brighter than 4x the 3x3-blurred reference plus 0.1 (luminance): a
  // firefly smeared into a blotch turns one hot pixel into many.
  ASSERT_TRUE(fs::exists(sharedPath("scenes/veach-bidir/scene.xml")))
      << sharedMissing(sharedPath("scenes/veach-bidir/scene.xml"));
  SceneOverrides ov;
  ov.defines = {{"resx", "128"}, {"resy", "128"}, {"max_depth", "6"}};
  ov.rfilter = "box";
  auto scene = Scene::load(sharedPath("scenes/veach-bidir/scene.xml"), ov);
  const std::string refPath = sharedPath("scenes/veach-bidir/TungstenRender.exr");
  const RGBImage full = rgbOf(readImage(refPath), refPath);
  const RGBImage ref = boxDownsample(full, 8);
  auto lum = [](const RGBImage& im, int x, int y) {
    return 0.2126 * im.at(x, y, 0) + 0.7152 * im.at(x, y, 1) + 0.0722 * im.at(x, y, 2);
  };
  std::vector<double> bound(128 * 128);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      double s = 0;
      int n = 0;
      for (int v = std::max(0, y - 1); v <= std::min(127, y + 1); ++v)
        for (int u = std::max(0, x - 1); u <= std::min(127, x + 1); ++u, ++n) s += lum(ref, u, v);
      bound[size_t(y) * 128 + x] = 4 * s / n + 0.1;
    }
  auto hot = [&](const RGBImage& im) {
    int h = 0;
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) h += lum(im, x, y) > bound[size_t(y) * 128 + x];
    return h;
  };
  for (int spp : {1, 2, 4}) {
    const Image img = filmToImage(renderScene(*scene, "path", spp, 0, 11), {});
    const int hotIn = hot(rgbOf(img, "input"));
    for (const std::string& f : filterNames()) {
      const FilterResult r = runFilter(img, f, {}, "input");
      for (float v : r.color.data) ASSERT_TRUE(std::isfinite(v)) << f << " at " << spp << " spp";
      const int hotOut = hot(rgbOf(r.color));
      std::printf("veach-bidir %d spp: %-9s hot pixels %d -> %d\n", spp, f.c_str(), hotIn, hotOut);
      EXPECT_LE(hotOut, hotIn) << f << " at " << spp << " spp";
    }
  }
}

}  // namespace
}  // namespace kiln::test
