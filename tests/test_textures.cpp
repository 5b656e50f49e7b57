// Bitmap textures and bump mapping: a checker image reproduces Mitsuba's
// procedural checkerboard exactly (lookups and a whole render, bitwise);
// bilinear interpolation, wrap modes, sRGB decoding and the luminance
// gradient against their definitions; a bump map's shading normal against
// the closed form on a plane; a flat bump map changes nothing. All
// deterministic: exact or to float rounding, no statistical tolerance.
#include <gtest/gtest.h>

#include <Imath/half.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "render/core/error.h"
#include "render/core/hash.h"
#include "render/io/image_io.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"
#include "render/textures/bitmap.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

std::string tempFile(const std::string& name) {
  return (fs::path(testing::TempDir()) / name).string();
}

// A w x h linear RGB EXR whose texel (x, y) is f(x, y).
std::string writeTexture(const std::string& name, int w, int h,
                         const std::function<Color(int, int)>& f) {
  std::vector<float> data;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Color c = f(x, y);
      data.insert(data.end(), {c.x, c.y, c.z});
    }
  const std::string path = tempFile(name);
  writeImageEXR(data, w, h, {"R", "G", "B"}, path, {});
  return path;
}

const Color kC0(0.8f, 0.3f, 0.1f), kC1(0.05f, 0.4f, 0.7f);

// Mitsuba's checkerboard is color0 where frac(u) > 1/2 and frac(v) > 1/2
// agree: texels (0, 0) and (1, 1) of a 2 x 2 image.
std::string checkerImage() {
  return writeTexture("checker.exr", 2, 2, [](int x, int y) { return x == y ? kC0 : kC1; });
}

float rnd(size_t i, int k) {
  return toUnitFloat(hash4(91, i, uint64_t(k), 0));
}

TEST(BitmapTexture, ACheckerImageIsTheCheckerboardAtEveryLookup) {
  const Transform toUV = Transform::scale(3, 5, 1);
  CheckerboardTexture procedural(kC0, kC1, toUV);
  BitmapTexture image(loadTexels(checkerImage(), false), BitmapTexture::Filter::Nearest,
                      BitmapTexture::Wrap::Repeat, toUV);
  for (size_t i = 0; i < 20000; ++i) {
    const Vec2 uv{4 * rnd(i, 0) - 2, 4 * rnd(i, 1) - 2};
    const Color a = procedural.eval(uv), b = image.eval(uv);
    ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z) << uv.x << " " << uv.y;
  }
  EXPECT_FLOAT_EQ(image.meanValue(), procedural.meanValue());
}

// Read as one number (roughness, opacity) the checkerboard takes the other
// colour, as Mitsuba 3's eval_1 does; a bitmap reads as its luminance.
TEST(CheckerboardTexture, ReadAsANumberItsColoursSwapAsMitsubasEval1) {
  const CheckerboardTexture t(Color(0.1f), Color(0.7f), Transform());
  EXPECT_EQ(t.eval({0.25f, 0.25f}).x, 0.1f);
  EXPECT_EQ(t.evalScalar({0.25f, 0.25f}), luminance(Color(0.7f)));
  EXPECT_EQ(t.eval({0.75f, 0.25f}).x, 0.7f);
  EXPECT_EQ(t.evalScalar({0.75f, 0.25f}), luminance(Color(0.1f)));
  BitmapTexture image(loadTexels(checkerImage(), false), BitmapTexture::Filter::Nearest,
                      BitmapTexture::Wrap::Repeat, Transform());
  EXPECT_EQ(image.evalScalar({0.25f, 0.25f}), luminance(image.eval({0.25f, 0.25f})));
}

// Mitsuba 3's rawconstant: a float fills every channel, a vector is used as
// it is (negative components too); without a finite value it is an error.
TEST(RawConstantTexture, IsItsValueAsGiven) {
  auto textureOf = [](const std::string& body) {
    const SceneDescription d =
        parseSceneString(R"(<scene version="3.0.0"><texture type="rawconstant" id="t">)" + body +
                             "</texture></scene>",
                         "raw.xml", ".", {});
    return createTexture(*d.root->children.at(0));
  };
  const Color v = textureOf(R"(<vector name="value" value="0.5, -2, 0.3"/>)")->eval({0.3f, 0.7f});
  EXPECT_EQ(v.x, 0.5f);
  EXPECT_EQ(v.y, -2.0f);
  EXPECT_EQ(v.z, 0.3f);
  const Color f = textureOf(R"(<float name="value" value="0.25"/>)")->eval({});
  EXPECT_TRUE(f.x == 0.25f && f.y == 0.25f && f.z == 0.25f);
  EXPECT_THROW(textureOf(""), Error);
  EXPECT_THROW(textureOf(R"(<rgb name="value" value="1"/>)"), Error);
  EXPECT_THROW(textureOf(R"(<float name="value" value="inf"/>)"), Error);
}

std::string texturedFloor(const std::string& texture) {
  return R"(<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="3"/></integrator>
<sensor type="perspective"><float name="fov" value="60"/>
<transform name="to_world"><lookat origin="0,-1.5,1.2" target="0,0,0" up="0,0,1"/></transform>
<film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="24"/>
<rfilter type="box"/></film></sensor>
<shape type="rectangle"><transform name="to_world"><scale value="2"/></transform>
<bsdf type="diffuse">)" +
         texture + R"(</bsdf></shape>
<shape type="sphere"><point name="center" x="0.5" y="0.3" z="2"/><float name="radius" value="0.3"/>
<emitter type="area"><rgb name="radiance" value="20"/></emitter></shape></scene>)";
}

TEST(BitmapTexture, ACheckerImageRendersTheCheckerboardBitwise) {
  const std::string to = R"(<transform name="to_uv"><scale x="4" y="4"/></transform>)";
  auto procedural = sceneFromString(texturedFloor(
      R"(<texture name="reflectance" type="checkerboard"><rgb name="color0" value="0.8, 0.3, 0.1"/>
<rgb name="color1" value="0.05, 0.4, 0.7"/>)" +
      to + "</texture>"));
  auto image = sceneFromString(texturedFloor(
      R"(<texture name="reflectance" type="bitmap"><string name="filename" value=")" +
      checkerImage() + R"("/><string name="filter_type" value="nearest"/>)" + to + "</texture>"));
  const Film a = renderScene(*procedural, "path", 4, 2, 3),
             b = renderScene(*image, "path", 4, 2, 3);
  double total = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const PixelStats pa = a.pixel(x, y), pb = b.pixel(x, y);
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(pa.mean[size_t(c)], pb.mean[size_t(c)]) << x << " " << y;
      total += pa.mean[0];
    }
  EXPECT_GT(total, 0);  // the floor is lit: the comparison compared something
}

// Only textures read uvs, so a mesh keeps them only where a texture is
// nested under it: in its BSDF, a referenced BSDF, a bump map's height or a
// twosided's inner BSDF.
TEST(BitmapTexture, MeshesKeepUvsOnlyForTextures) {
  const std::string checker = R"(<texture name="reflectance" type="checkerboard"/>)";
  const std::string shapes[] = {
      R"(<bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>)",
      R"(<bsdf type="diffuse">)" + checker + "</bsdf>",
      R"(<bsdf type="bumpmap"><texture type="checkerboard"/><bsdf type="diffuse"/></bsdf>)",
      R"(<ref id="textured"/>)",
      R"(<bsdf type="twosided"><bsdf type="diffuse">)" + checker + "</bsdf></bsdf>",
      ""};
  const bool expected[] = {false, true, true, true, true, false};
  std::string xml =
      R"(<scene version="3.0.0"><sensor type="perspective"/><bsdf type="diffuse" id="textured">)" +
      checker + "</bsdf>";
  for (size_t i = 0; i < std::size(shapes); ++i)
    xml += R"(<shape type="rectangle"><transform name="to_world"><translate x=")" +
           std::to_string(3 * i) + R"("/></transform>)" + shapes[i] + "</shape>";
  auto scene = sceneFromString(xml + "</scene>");
  ASSERT_EQ(scene->shapes().size(), std::size(shapes));
  for (size_t i = 0; i < std::size(shapes); ++i) {
    const auto* mesh = dynamic_cast<const TriangleMesh*>(scene->shapes()[i].get());
    ASSERT_NE(mesh, nullptr);
    EXPECT_EQ(mesh->hasUVs(), expected[i]) << shapes[i];
  }
}

TEST(BitmapTexture, BilinearWrapModesAndGradient) {
  // A 4 x 2 grey ramp along x: texel x holds 0.1 + 0.2 x (luminance alike).
  auto texels = loadTexels(
      writeTexture("ramp.exr", 4, 2, [](int x, int) { return Color(0.1f + 0.2f * x); }), false);
  using W = BitmapTexture::Wrap;
  BitmapTexture repeat(texels, BitmapTexture::Filter::Bilinear, W::Repeat, Transform());
  BitmapTexture mirror(texels, BitmapTexture::Filter::Bilinear, W::Mirror, Transform());
  BitmapTexture clamp(texels, BitmapTexture::Filter::Bilinear, W::Clamp, Transform());
  // Texel centres are at (x + 1/2) / 4; halfway between two, the average.
  for (int x = 0; x < 4; ++x)
    EXPECT_NEAR(clamp.eval({(x + 0.5f) / 4, 0.3f}).x, 0.1f + 0.2f * x, 1e-6f);
  EXPECT_NEAR(clamp.eval({0.25f, 0.7f}).y, 0.2f, 1e-6f);
  // Inside the ramp the gradient is 0.2 per texel = 0.8 per unit u, none in v.
  for (float u : {0.2f, 0.4f, 0.55f, 0.8f}) {
    const Vec2 g = clamp.gradient({u, 0.5f});
    EXPECT_NEAR(g.x, 0.8f, 1e-5f);
    EXPECT_NEAR(g.y, 0.0f, 1e-6f);
  }
  // Beyond [0, 1]: repeat shifts by one, mirror reflects, clamp holds the edge.
  for (float u : {0.1f, 0.3f, 0.6f, 0.95f}) {
    EXPECT_NEAR(repeat.eval({u + 1, 0.5f}).x, repeat.eval({u, 0.5f}).x, 1e-6f);
    EXPECT_NEAR(repeat.eval({u - 3, 0.5f}).x, repeat.eval({u, 0.5f}).x, 1e-5f);
    EXPECT_NEAR(mirror.eval({2 - u, 0.5f}).x, mirror.eval({u, 0.5f}).x, 1e-5f);
    EXPECT_NEAR(clamp.eval({1 + u, 0.5f}).x, 0.7f, 1e-6f);
    EXPECT_NEAR(clamp.eval({-u, 0.5f}).x, 0.1f, 1e-6f);
  }
  // Repeat interpolates across the seam between the last texel and the first.
  EXPECT_NEAR(repeat.eval({1.0f, 0.5f}).x, 0.5f * (0.7f + 0.1f), 1e-6f);
}

TEST(BitmapTexture, EightBitImagesAreDecodedFromSRGBUnlessRaw) {
  const std::string png = tempFile("grey.png");
  // writeRGBPNG sRGB-encodes linear 0.5 to 8 bits: 188.
  writeRGBPNG(std::vector<float>(3 * 4, 0.5f), 2, 2, png);
  const auto decoded = loadTexels(png, false), raw = loadTexels(png, true);
  const float v = 188 / 255.0f;
  EXPECT_NEAR(raw->at(0).x, v, 1e-6f);
  EXPECT_NEAR(decoded->at(0).x, std::pow((v + 0.055f) / 1.055f, 2.4f), 1e-6f);
  EXPECT_NEAR(decoded->at(0).x, 0.5f, 0.005f);
  // Decoded once: a second texture of the same file shares the texels.
  EXPECT_EQ(loadTexels(png, false).get(), decoded.get());
}

// Mitsuba's `format` changes only how texels are stored: an 8-bit image
// looks up the same values as floats; half precision rounds each value to
// the nearest half; bytes clamp a float image to [0, 1] and round it to
// 1/255. Each format is decoded once, apart from the others.
TEST(BitmapTexture, TheFormatIsTheTexelsStorage) {
  const std::string png = tempFile("format.png");
  std::vector<float> linear(3 * 4);
  for (size_t i = 0; i < linear.size(); ++i) linear[i] = 0.05f + 0.08f * float(i);
  writeRGBPNG(linear, 2, 2, png);
  const auto bytes = loadTexels(png, false), floats = loadTexels(png, false, TexelFormat::Variant);
  EXPECT_FALSE(bytes->bytes.empty());
  EXPECT_TRUE(floats->bytes.empty());
  for (size_t i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(bytes->at(i)[k], floats->at(i)[k]);
  const std::string exr = writeTexture("format.exr", 3, 1, [](int x, int) {
    return Color(x == 0 ? 0.1f : x == 1 ? 1.7f : -0.2f, 0.3337f, 1e-3f);
  });
  const auto full = loadTexels(exr, false), halves = loadTexels(exr, false, TexelFormat::Float16),
             eight = loadTexels(exr, false, TexelFormat::UInt8);
  EXPECT_NE(full.get(), halves.get());
  for (size_t i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      const float v = full->at(i)[k];
      EXPECT_EQ(halves->at(i)[k], float(half(v)));
      EXPECT_NEAR(eight->at(i)[k], std::clamp(v, 0.0f, 1.0f), 0.5f / 255 + 1e-7f);
    }
  EXPECT_NE(halves->at(0).y, full->at(0).y);  // 0.3337 is no half
  EXPECT_EQ(eight->at(1).x, 1.0f);
  EXPECT_EQ(eight->at(2).x, 0.0f);
  const std::string huge = writeTexture("huge.exr", 1, 1, [](int, int) { return Color(1e5f); });
  EXPECT_THROW(loadTexels(huge, false, TexelFormat::Float16), Error);
  EXPECT_THROW(sceneFromString(texturedFloor(
                   R"(<texture name="reflectance" type="bitmap"><string name="filename" value=")" +
                   png + R"("/><string name="format" value="int8"/></texture>)")),
               Error);
}

TEST(BitmapTexture, AMissingOrUnreadableFileIsAClearError) {
  const std::string xml = texturedFloor(
      R"(<texture name="reflectance" type="bitmap"><string name="filename" value="/nonexistent/wood.jpg"/></texture>)");
  try {
    sceneFromString(xml);
    FAIL() << "a missing image loaded";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/nonexistent/wood.jpg"), std::string::npos) << m;
    EXPECT_NE(m.find("not found"), std::string::npos) << m;
  }
  const std::string junk = tempFile("junk.png");
  { std::ofstream(junk) << "not an image"; }
  try {
    sceneFromString(texturedFloor(
        R"(<texture name="reflectance" type="bitmap"><string name="filename" value=")" + junk +
        R"("/></texture>)"));
    FAIL() << "a damaged image loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(junk), std::string::npos) << e.what();
  }
}

std::string bumpedPlane(const std::string& texture, double scale) {
  return R"(<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="40"/>
<transform name="to_world"><lookat origin="0,0,3" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/>
<rfilter type="box"/></film></sensor>
<shape type="rectangle"><bsdf type="bumpmap"><float name="scale" value=")" +
         std::to_string(scale) + R"("/>)" + texture +
         R"(<bsdf type="diffuse"/></bsdf></shape>
<shape type="sphere"><point name="center" x="0" y="0" z="4"/><float name="radius" value="0.5"/>
<emitter type="area"><rgb name="radiance" value="10"/></emitter></shape></scene>)";
}

// The rectangle spans [-1, 1]^2 at z = 0 with uv = ((x + 1) / 2, (y + 1) / 2):
// dp/du = (2, 0, 0), dp/dv = (0, 2, 0), n = (0, 0, 1). A height whose
// gradient is (g, 0) gives the bumped normal cross((2, 0, g), (0, 2, 0)) ~
// (-g, 0, 2).
TEST(BumpMap, ARampTiltsThePlanesNormalAsItsGradientSays) {
  const std::string ramp =
      writeTexture("bump.exr", 4, 2, [](int x, int) { return Color(0.1f + 0.2f * x); });
  for (double scale : {0.5, 2.0, -1.0}) {
    auto scene = sceneFromString(bumpedPlane(
        R"(<texture type="bitmap"><string name="filename" value=")" + ramp + R"("/></texture>)",
        scale));
    const float g = float(0.8 * scale);
    const Vec3 expected = normalize(Vec3(-g, 0, 2));
    // Rays straight down onto x in the ramp's interior (camera-relative
    // world: the rectangle sits 3 below the camera).
    for (float x : {-0.5f, -0.1f, 0.3f, 0.6f}) {
      Ray ray;
      ray.o = Vec3(x, 0.2f, 0);
      ray.d = Vec3(0, 0, -1);
      ray.tmax = 10;
      Hit hit;
      ASSERT_TRUE(scene->intersect(ray, hit));
      EXPECT_NEAR(hit.ns.x, expected.x, 1e-5f) << scale << " " << x;
      EXPECT_NEAR(hit.ns.y, expected.y, 1e-5f);
      EXPECT_NEAR(hit.ns.z, expected.z, 1e-5f);
      EXPECT_EQ(hit.ng.z, 1.0f);
    }
  }
}

// Estevez et al.'s shadowing term on a ramp (bumpedPlane's, scale 2: the
// normal tilted to n_p = (-1.6, 0, 2) / |.|, tan^2 of the tilt 0.64, so
// alpha^2 = 0.08) under a directional light 70 degrees from the plane's
// normal, on the side the normal leans to: each pixel over the ramp's
// interior is (rho / pi) E (n_p . l) G, G = 2 / (1 + sqrt(1 + alpha^2
// tan^2(70 degrees))) = 0.882 with use_shadowing_function (Mitsuba's default)
// and 1 without; for path, nee and direct (deterministic: to 1e-5) and bdpt,
// whose light tracing makes it random (4 standard errors plus 1e-5).
TEST(BumpMap, TheShadowingTermSoftensTheTerminatorAsMitsubasDoes) {
  const std::string ramp =
      writeTexture("bump.exr", 4, 2, [](int x, int) { return Color(0.1f + 0.2f * x); });
  const double theta = 70 * kPi / 180;
  const Vec3 toLight(-float(std::sin(theta)), 0, float(std::cos(theta)));
  const Vec3 np = normalize(Vec3(-1.6f, 0, 2));
  const double tan2 = std::tan(theta) * std::tan(theta);
  for (bool shadowing : {true, false}) {
    const double G = shadowing ? 2 / (1 + std::sqrt(1 + 0.08 * tan2)) : 1.0;
    const double expected = 0.5 / kPi * 2.0 * dot(np, toLight) * G;
    std::string xml =
        bumpedPlane(R"(<boolean name="use_shadowing_function" value=")" +
                        std::string(shadowing ? "true" : "false") +
                        R"("/><texture type="bitmap"><string name="filename" value=")" + ramp +
                        R"("/></texture>)",
                    2.0);
    const size_t from = xml.find(R"(<shape type="sphere")"), to = xml.find("</scene>");
    xml.replace(from, to - from,
                R"(<emitter type="directional"><vector name="direction" x=")" +
                    std::to_string(-toLight.x) + R"(" y="0" z=")" + std::to_string(-toLight.z) +
                    R"("/><rgb name="irradiance" value="2"/></emitter>)");
    auto scene = sceneFromString(xml);
    for (const char* integrator : {"path", "nee", "direct", "bdpt"}) {
      const Film f = renderScene(*scene, integrator, 64, 0, 5);
      int compared = 0;
      for (int y = 4; y < 12; ++y)
        for (int x = 5; x < 11; ++x) {
          const PixelStats p = f.pixel(x, y);
          EXPECT_NEAR(p.mean[0], expected, 4 * std::sqrt(p.varianceOfMean(0)) + 1e-5 * expected)
              << integrator << " shadowing " << shadowing << " pixel " << x << "," << y;
          ++compared;
        }
      std::printf("%s, shadowing %d: pixel (8, 8) %.6f, expected %.6f (G %.4f)\n", integrator,
                  int(shadowing), f.pixel(8, 8).mean[0], expected, G);
      EXPECT_EQ(compared, 48);
    }
  }
}

TEST(BumpMap, AFlatHeightChangesNothing) {
  auto flat = sceneFromString(bumpedPlane(R"(<texture type="checkerboard"/>)", 3));
  auto plain = sceneFromString(R"(<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="40"/>
<transform name="to_world"><lookat origin="0,0,3" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/>
<rfilter type="box"/></film></sensor>
<shape type="rectangle"><bsdf type="diffuse"/></shape>
<shape type="sphere"><point name="center" x="0" y="0" z="4"/><float name="radius" value="0.5"/>
<emitter type="area"><rgb name="radiance" value="10"/></emitter></shape></scene>)");
  const Film a = renderScene(*flat, "path", 4, 2, 1), b = renderScene(*plain, "path", 4, 2, 1);
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      ASSERT_EQ(a.pixel(x, y).mean[0], b.pixel(x, y).mean[0]) << x << " " << y;
}

// A normal map's rgb is (n + 1) / 2 along (s, t, n) = (dp/du, n x s, n):
// on the rectangle (0.75, 0.5, 0.9) is the normal (0.5, 0, 0.8) normalised,
// whichever the ray; (0.5, 0.5, 1), the unperturbed normal, changes nothing.
TEST(NormalMap, TheTexturesNormalInTheShadingFrame) {
  auto mapped = [](const std::string& rgb) {
    return R"(<texture name="normalmap" type="checkerboard"><rgb name="color0" value=")" + rgb +
           R"("/><rgb name="color1" value=")" + rgb + R"("/></texture>)";
  };
  auto planeWith = [&](const std::string& rgb) {
    std::string xml = bumpedPlane(mapped(rgb), 1);
    const std::string from = R"(<bsdf type="bumpmap"><float name="scale" value="1.000000"/>)";
    xml.replace(xml.find(from), from.size(), R"(<bsdf type="normalmap">)");
    return sceneFromString(xml);
  };
  auto tilted = planeWith("0.75, 0.5, 0.9");
  const Vec3 expected = normalize(Vec3(0.5f, 0, 0.8f));
  for (float x : {-0.5f, 0.0f, 0.7f}) {
    Ray ray;
    ray.o = Vec3(x, -0.3f, 0);
    ray.d = Vec3(0, 0, -1);
    ray.tmax = 10;
    Hit hit;
    ASSERT_TRUE(tilted->intersect(ray, hit));
    EXPECT_NEAR(hit.ns.x, expected.x, 1e-5f);
    EXPECT_NEAR(hit.ns.y, expected.y, 1e-5f);
    EXPECT_NEAR(hit.ns.z, expected.z, 1e-5f);
  }
  auto flat = planeWith("0.5, 0.5, 1");
  auto plain = sceneFromString(bumpedPlane(R"(<texture type="checkerboard"/>)", 0));
  const Film a = renderScene(*flat, "path", 4, 2, 1), b = renderScene(*plain, "path", 4, 2, 1);
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      ASSERT_EQ(a.pixel(x, y).mean[0], b.pixel(x, y).mean[0]) << x << " " << y;
}

// Every specular tint may be a texture: a checkerboard tint scales each
// lobe by the colour of the square the uv falls in (the same sample at
// (1/4, 1/4), color0, and (3/4, 1/4), color1, differs by exactly their
// ratio).
TEST(TexturedTints, EverySpecularTintFollowsItsTexture) {
  const Color c0(0.9f, 0.5f, 0.25f), c1(0.3f, 0.6f, 0.8f);
  auto tint = [](const std::string& name) {
    return R"(<texture name=")" + name +
           R"(" type="checkerboard"><rgb name="color0" value="0.9, 0.5, 0.25"/>
<rgb name="color1" value="0.3, 0.6, 0.8"/></texture>)";
  };
  struct Case {
    std::string bsdf;
    float uLobe;
  };
  const std::vector<Case> cases = {
      {R"(<bsdf type="conductor">)" + tint("specular_reflectance") + "</bsdf>", 0.5f},
      {R"(<bsdf type="roughconductor"><float name="alpha" value="0.3"/>)" +
           tint("specular_reflectance") + "</bsdf>",
       0.5f},
      {R"(<bsdf type="dielectric">)" + tint("specular_reflectance") + "</bsdf>", 0.0f},
      {R"(<bsdf type="dielectric">)" + tint("specular_transmittance") + "</bsdf>", 0.99f},
      {R"(<bsdf type="thindielectric">)" + tint("specular_transmittance") + "</bsdf>", 0.99f},
      {R"(<bsdf type="roughdielectric"><float name="alpha" value="0.2"/>)" +
           tint("specular_reflectance") + "</bsdf>",
       0.0f},
      {R"(<bsdf type="roughdielectric"><float name="alpha" value="0.2"/>)" +
           tint("specular_transmittance") + "</bsdf>",
       0.99f},
      {R"(<bsdf type="plastic">)" + tint("specular_reflectance") + "</bsdf>", 0.0f}};
  for (const Case& c : cases) {
    auto scene = sceneFromString(R"(<scene version="3.0.0"><sensor type="perspective"/>
<shape type="rectangle">)" + c.bsdf +
                                 "</shape></scene>");
    const BSDF& b = *scene->shapes().at(0)->bsdf;
    const Vec3 wo = normalize(Vec3(0.3f, 0.1f, 0.9f));
    BSDFSample s0, s1;
    ASSERT_TRUE(b.sample(wo, c.uLobe, {0.3f, 0.6f}, s0, {0.25f, 0.25f})) << c.bsdf;
    ASSERT_TRUE(b.sample(wo, c.uLobe, {0.3f, 0.6f}, s1, {0.75f, 0.25f})) << c.bsdf;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(s1.weight[k] / s0.weight[k], c1[k] / c0[k], 1e-5f) << c.bsdf << " channel " << k;
  }
}

// Roughness and a conductor's complex index may be textures too (Mitsuba's
// alpha, eta and k): at a uv in either checkerboard square the textured BSDF
// is exactly the BSDF with that square's constant (eval, pdf and a sample's
// weight and direction). A checkerboard read as a number (the roughnesses)
// has its colours the other way round, as Mitsuba's eval_1.
TEST(TexturedTints, RoughnessAndConductorIndicesFollowTheirTextures) {
  auto checker = [](const std::string& name, const std::string& v0, const std::string& v1) {
    return R"(<texture name=")" + name + R"(" type="checkerboard"><rgb name="color0" value=")" +
           v0 + R"("/><rgb name="color1" value=")" + v1 + R"("/></texture>)";
  };
  auto bsdfOf = [](const std::string& xml) {
    auto scene = sceneFromString(R"(<scene version="3.0.0"><sensor type="perspective"/>
<shape type="rectangle">)" + xml +
                                 "</shape></scene>");
    return scene->shapes().at(0)->bsdf;
  };
  struct Case {
    std::string textured, square0, square1;
  };
  const std::string ggx = R"(<string name="distribution" value="ggx"/>)";
  const std::vector<Case> cases = {
      {R"(<bsdf type="roughconductor">)" + ggx + checker("alpha", "0.6", "0.05") + "</bsdf>",
       R"(<bsdf type="roughconductor">)" + ggx + R"(<float name="alpha" value="0.05"/></bsdf>)",
       R"(<bsdf type="roughconductor">)" + ggx + R"(<float name="alpha" value="0.6"/></bsdf>)"},
      {R"(<bsdf type="roughdielectric">)" + checker("alpha", "0.4", "0.1") + "</bsdf>",
       R"(<bsdf type="roughdielectric"><float name="alpha" value="0.1"/></bsdf>)",
       R"(<bsdf type="roughdielectric"><float name="alpha" value="0.4"/></bsdf>)"},
      {R"(<bsdf type="roughconductor"><float name="alpha" value="0.3"/>)" +
           checker("eta", "0.2, 0.9, 1.1", "1.5, 0.4, 0.3") + checker("k", "3, 2.5, 2", "1, 4, 5") +
           "</bsdf>",
       R"(<bsdf type="roughconductor"><float name="alpha" value="0.3"/><rgb name="eta" value="0.2, 0.9, 1.1"/><rgb name="k" value="3, 2.5, 2"/></bsdf>)",
       R"(<bsdf type="roughconductor"><float name="alpha" value="0.3"/><rgb name="eta" value="1.5, 0.4, 0.3"/><rgb name="k" value="1, 4, 5"/></bsdf>)"},
      {R"(<bsdf type="conductor">)" + checker("eta", "0.2, 0.9, 1.1", "1.5, 0.4, 0.3") +
           checker("k", "3, 2.5, 2", "1, 4, 5") + "</bsdf>",
       R"(<bsdf type="conductor"><rgb name="eta" value="0.2, 0.9, 1.1"/><rgb name="k" value="3, 2.5, 2"/></bsdf>)",
       R"(<bsdf type="conductor"><rgb name="eta" value="1.5, 0.4, 0.3"/><rgb name="k" value="1, 4, 5"/></bsdf>)"},
      {R"(<bsdf type="roughconductor">)" + checker("alpha_u", "0.3", "0.05") +
           checker("alpha_v", "0.05", "0.3") + "</bsdf>",
       R"(<bsdf type="roughconductor"><float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.3"/></bsdf>)",
       R"(<bsdf type="roughconductor"><float name="alpha_u" value="0.3"/><float name="alpha_v" value="0.05"/></bsdf>)"},
      {R"(<bsdf type="roughdielectric">)" + ggx + R"(<float name="alpha_u" value="0.2"/>)" +
           checker("alpha_v", "0.5", "0.05") + "</bsdf>",
       R"(<bsdf type="roughdielectric">)" + ggx +
           R"(<float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.05"/></bsdf>)",
       R"(<bsdf type="roughdielectric">)" + ggx +
           R"(<float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.5"/></bsdf>)"}};
  const Vec3 wo = normalize(Vec3(0.3f, 0.1f, 0.9f)), wi = normalize(Vec3(-0.4f, 0.2f, 0.8f));
  for (const Case& c : cases) {
    auto t = bsdfOf(c.textured);
    const std::shared_ptr<BSDF> plain[2] = {bsdfOf(c.square0), bsdfOf(c.square1)};
    const Vec2 uv[2] = {{0.25f, 0.25f}, {0.75f, 0.25f}};
    for (int q = 0; q < 2; ++q) {
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(t->eval(wo, wi, uv[q])[k], plain[q]->eval(wo, wi)[k]) << c.textured << q;
      EXPECT_EQ(t->pdf(wo, wi, uv[q]), plain[q]->pdf(wo, wi)) << c.textured << q;
      BSDFSample st, sp;
      ASSERT_EQ(t->sample(wo, 0.3f, {0.3f, 0.6f}, st, uv[q]),
                plain[q]->sample(wo, 0.3f, {0.3f, 0.6f}, sp));
      EXPECT_EQ(st.wi.x, sp.wi.x) << c.textured << q;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(st.weight[k], sp.weight[k]) << c.textured << q;
    }
    EXPECT_EQ(t->isNearSpecular(), plain[0]->isNearSpecular() && plain[1]->isNearSpecular());
  }
  EXPECT_THROW(bsdfOf(R"(<bsdf type="roughconductor">)" + checker("alpha", "0.1", "5") + "</bsdf>"),
               Error);
  EXPECT_THROW(bsdfOf(R"(<bsdf type="roughplastic">)" + checker("alpha", "0.1", "0.2") + "</bsdf>"),
               Error);
  // Anisotropy as Mitsuba reads it: alpha_u and alpha_v together, not with
  // alpha; roughplastic isotropic only; the BSDF says it needs dp/du.
  EXPECT_TRUE(bsdfOf(cases[4].square0)->isAnisotropic());
  EXPECT_TRUE(bsdfOf(cases[4].textured)->isAnisotropic());
  EXPECT_FALSE(bsdfOf(cases[0].textured)->isAnisotropic());
  EXPECT_FALSE(
      bsdfOf(
          R"(<bsdf type="twosided"><bsdf type="roughconductor"><float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.2"/></bsdf></bsdf>)")
          ->isAnisotropic());
  EXPECT_TRUE(bsdfOf(R"(<bsdf type="twosided">)" + cases[5].square1 + "</bsdf>")->isAnisotropic());
  const std::string bad[] = {
      R"(<bsdf type="roughconductor"><float name="alpha_u" value="0.2"/></bsdf>)",
      R"(<bsdf type="roughconductor">)" + checker("alpha_v", "0.1", "0.2") + "</bsdf>",
      R"(<bsdf type="roughconductor"><float name="alpha" value="0.2"/><float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.1"/></bsdf>)",
      R"(<bsdf type="roughdielectric">)" + checker("alpha", "0.1", "0.2") +
          R"(<float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.1"/></bsdf>)",
      R"(<bsdf type="roughconductor"><float name="alpha_u" value="0.2"/>)" +
          checker("alpha_v", "0.1", "4.5") + "</bsdf>",
      R"(<bsdf type="roughplastic"><float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.1"/></bsdf>)",
      R"(<bsdf type="roughplastic"><float name="alpha_u" value="0.2"/></bsdf>)"};
  for (const std::string& xml : bad) EXPECT_THROW(bsdfOf(xml), Error) << xml;
  EXPECT_FALSE(
      bsdfOf(
          R"(<bsdf type="roughplastic"><float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.2"/></bsdf>)")
          ->isAnisotropic());
}

}  // namespace
}  // namespace kiln::test
