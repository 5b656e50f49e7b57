// Each light's sampling density, as the solid-angle pdf the integrators use for
// MIS, against the directions it actually produces: chi-squared goodness of fit
// at significance 1e-3 per light shape, 10^6 samples.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "render/core/error.h"
#include "render/core/hash.h"
#include "render/film/film.h"
#include "render/lights/projector.h"
#include "tests/direction_chi2.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

std::string lightScene(const std::string& shape) {
  return R"(<scene version="3.0.0">
  <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/>
    <integer name="height" value="4"/></film></sensor>)" +
         shape + "</scene>";
}

double lightChi2(const Scene& scene, const Vec3& ref, int* dof = nullptr) {
  DirectionChi2 t;
  t.subdiv = 32;
  return t.pValue(
      1000000,
      [&](size_t i, Vec3& d) {
        const uint64_t h = hash4(9, i, 0, 0);
        LightSample ls;
        if (!scene.sampleLight(ref, toUnitFloat(h), toUnitFloat(mix64(h + 1)),
                               {toUnitFloat(mix64(h + 2)), toUnitFloat(mix64(h + 3))}, ls))
          return false;
        d = normalize(ls.p - ref);
        return true;
      },
      [&](const Vec3& d) {
        Ray r;
        r.o = ref;
        r.d = d;
        Hit hit;
        if (!scene.intersect(r, hit)) return 0.0;
        return double(scene.lightPdf(ref, hit));
      },
      dof);
}

const char* kEmitter = R"(<emitter type="area"><rgb name="radiance" value="1"/></emitter>)";

TEST(LightSampling, RectangleByArea) {
  auto scene = sceneFromString(lightScene(std::string(R"(<shape type="rectangle">
    <transform name="to_world"><scale x="2" y="0.5"/><rotate x="1" angle="30"/>
      <translate z="1.5"/></transform>)") +
                                          kEmitter + "</shape>"));
  int dof = 0;
  EXPECT_GT(lightChi2(*scene, Vec3(0.4f, -0.3f, 0), &dof), 1e-3) << "dof " << dof;
}

TEST(LightSampling, TriangleMeshByArea) {
  // A planar fan of triangles of very different sizes, so choosing a triangle
  // by area matters.
  const auto dir = std::filesystem::temp_directory_path() / "kiln_test_fan";
  std::filesystem::create_directories(dir);
  {
    std::ofstream obj(dir / "fan.obj");
    obj << "v 0 0 0\nv 2 0 0\nv 2 0.2 0\nv 1 1 0\nv -1 1.5 0\nv -1.2 -0.4 0\n"
           "f 1 2 3\nf 1 3 4\nf 1 4 5\nf 1 5 6\n";
  }
  auto scene = Scene::fromString(lightScene(std::string(R"(<shape type="obj">
    <string name="filename" value="fan.obj"/>
    <transform name="to_world"><rotate x="1" angle="180"/><translate z="1"/></transform>)") +
                                            kEmitter + "</shape>"),
                                 dir.string());
  EXPECT_GT(lightChi2(*scene, Vec3(0.3f, 0.2f, -0.5f)), 1e-3);
}

TEST(LightSampling, SphereFromOutsideByVisibleCap) {
  auto scene = sceneFromString(lightScene(std::string(R"(<shape type="sphere">
    <point name="center" x="0.5" y="-0.2" z="2"/><float name="radius" value="0.9"/>)") +
                                          kEmitter + "</shape>"));
  EXPECT_GT(lightChi2(*scene, Vec3(0, 0, 0)), 1e-3);
}

TEST(LightSampling, SphereFromInsideByArea) {
  auto scene = sceneFromString(lightScene(std::string(R"(<shape type="sphere">
    <float name="radius" value="2"/><boolean name="flip_normals" value="true"/>)") +
                                          kEmitter + "</shape>"));
  EXPECT_GT(lightChi2(*scene, Vec3(0.7f, -0.5f, 0.9f)), 1e-3);
}

// Two lights of different power: the choice by power must be what lightPdf says.
TEST(LightSampling, TwoLightsChosenByPower) {
  auto scene = sceneFromString(lightScene(R"(
  <shape type="rectangle"><transform name="to_world"><translate x="-1.5" z="2"/></transform>
    <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
  <shape type="rectangle"><transform name="to_world"><scale value="0.5"/>
    <translate x="1.5" z="2"/></transform>
    <emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>)"));
  EXPECT_GT(lightChi2(*scene, Vec3(0, 0, 0)), 1e-3);
}

// A textured area light (a fine checkerboard over uv) shines at each point
// it samples with the radiance a ray hitting that point sees: the sampled
// point's uv is the hit's, on rectangles (parallelograms), a mesh with uvs,
// a mesh without, a turned sphere and a disk. Points within rounding of a
// check's edge may differ; a wrong uv differs on about half of them.
TEST(LightSampling, ATexturedLightShinesAtASampledPointAsAHitThereSees) {
  const auto dir = std::filesystem::temp_directory_path() / "kiln_test_textured_light";
  std::filesystem::create_directories(dir);
  {
    std::ofstream obj(dir / "fan.obj");
    obj << "v 0 0 0\nv 2 0 0\nv 2 0.2 0\nv 1 1 0\nv -1 1.5 0\n"
           "vt 0.5 0.5\nvt 1 0.3\nvt 0.9 0.9\nvt 0.2 1\nvt 0 0.1\n"
           "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 1/1 4/4 5/5\n";
    std::ofstream bare(dir / "bare.obj");
    bare << "v 0 0 0\nv 2 0 0\nv 2 0.2 0\nv 1 1 0\nf 1 2 3\nf 1 3 4\n";
  }
  const std::string emitter = R"(<emitter type="area"><texture name="radiance" type="checkerboard">
<transform name="to_uv"><scale value="9"/></transform><rgb name="color0" value="1, 2, 3"/>
<rgb name="color1" value="0.5"/></texture></emitter>)";
  const std::string up =
      R"(<transform name="to_world"><rotate x="1" angle="180"/><rotate z="1" angle="20"/><translate z="1"/></transform>)";
  const std::string shapes[] = {
      R"(<shape type="rectangle"><transform name="to_world"><scale x="2" y="0.5"/><rotate x="1" angle="150"/><translate z="1.5"/></transform>)",
      R"(<shape type="obj"><string name="filename" value="fan.obj"/>)" + up,
      R"(<shape type="obj"><string name="filename" value="bare.obj"/>)" + up,
      R"(<shape type="sphere"><point name="center" x="0.5" y="-0.2" z="2"/><float name="radius" value="0.9"/>
<transform name="to_world"><rotate x="1" y="1" angle="50"/></transform>)",
      R"(<shape type="disk"><transform name="to_world"><scale x="1.5" y="0.7"/><rotate x="1" angle="160"/><translate z="1.2"/></transform>)",
  };
  const Vec3 ref(0.3f, 0.2f, -0.5f);
  for (const std::string& shape : shapes) {
    auto scene = Scene::fromString(lightScene(shape + emitter + "</shape>"), dir.string());
    const Vec3 r = scene->worldShift().point(ref);
    int tried = 0, differ = 0, lit = 0;
    for (size_t i = 0; i < 4000; ++i) {
      const uint64_t h = hash4(21, i, 0, 0);
      LightSample ls;
      if (!scene->sampleLight(r, toUnitFloat(h), toUnitFloat(mix64(h + 1)),
                              {toUnitFloat(mix64(h + 2)), toUnitFloat(mix64(h + 3))}, ls) ||
          isBlack(ls.Le))
        continue;
      Ray ray;
      ray.o = r;
      ray.d = normalize(ls.p - r);
      Hit hit;
      if (!scene->intersect(ray, hit)) continue;
      const Color seen = Scene::emitted(hit, -ray.d);
      ++tried;
      lit += ls.Le.x == 1;
      differ += seen.x != ls.Le.x || seen.z != ls.Le.z;
    }
    EXPECT_GT(tried, 1000) << shape;
    EXPECT_GT(lit, tried / 4) << shape;  // both checks are sampled
    EXPECT_LT(differ, tried / 100) << shape << ": " << differ << " of " << tried;
  }
}

// A projector's light subpaths: the directions sampleLe draws fit
// pdfEmitDir (chi-squared at 1e-3), the density it reports is that pdf, and
// the mean of luminance(Le) / pdf over them is its power, the integral of
// its intensity (z-test at 1e-3; a checkerboard of whole checks has the
// mean of its colours).
TEST(LightSampling, AProjectorsLightPathsFollowItsIntensity) {
  const Frame axes(normalize(Vec3(1, 1, 0)), normalize(Vec3(-1, 1, 0.5f)),
                   normalize(cross(normalize(Vec3(1, 1, 0)), normalize(Vec3(-1, 1, 0.5f)))));
  const Frame ortho(axes.s, normalize(cross(axes.n, axes.s)), axes.n);
  ProjectorLight light(
      Vec3(0.3f, -0.2f, 1), ortho, 0.8f, 0.45f,
      std::make_shared<CheckerboardTexture>(Color(0.4f), Color(2.0f), Transform::scale(2, 2, 1)),
      1.5f);
  light.pmf = 1;  // the only light
  DirectionChi2 t;
  t.subdiv = 64;  // finer: the image rectangle cuts some bins in slivers
  int dof = 0;
  const double p = t.pValue(
      1000000,
      [&](size_t i, Vec3& d) {
        const uint64_t h = hash4(31, i, 0, 0);
        EmissionSample es;
        if (!light.sampleLe(0, {}, {toUnitFloat(h), toUnitFloat(mix64(h + 1))}, es)) return false;
        d = es.dir;
        return true;
      },
      [&](const Vec3& d) { return light.pdfEmitDir(d); }, &dof);
  EXPECT_GT(p, 1e-3) << "dof " << dof;
  Welford power;
  for (size_t i = 0; i < 200000; ++i) {
    const uint64_t h = hash4(32, i, 0, 0);
    EmissionSample es;
    ASSERT_TRUE(light.sampleLe(0, {}, {toUnitFloat(h), toUnitFloat(mix64(h + 1))}, es));
    ASSERT_NEAR(es.pdfDir, light.pdfEmitDir(es.dir), 1e-5 * es.pdfDir);
    power.add(luminance(es.Le) / es.pdfDir);
  }
  EXPECT_LT(std::abs(power.mean - light.power()) / std::sqrt(power.varianceOfMean()),
            normalCritical(1e-3))
      << power.mean << " vs " << light.power();
}

// A texture that is one colour everywhere is that colour: the only light in
// the scene, it renders the image of the rgb light bitwise.
TEST(LightSampling, AUniformRadianceTextureIsItsColour) {
  auto scene = [](const std::string& radiance) {
    return sceneFromString(
        R"(<scene version="3.0.0"><sensor type="perspective"><float name="fov" value="60"/>
<transform name="to_world"><lookat origin="0,-3,1" target="0,0,0.5" up="0,0,1"/></transform>
<film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="16"/></film></sensor>
<shape type="rectangle"><transform name="to_world"><scale value="3"/></transform></shape>
<shape type="rectangle"><transform name="to_world"><scale value="0.5"/><rotate x="1" angle="160"/><translate z="1.5"/></transform>
<emitter type="area">)" +
        radiance + "</emitter></shape></scene>");
  };
  auto plain = scene(R"(<rgb name="radiance" value="4, 2, 1"/>)");
  auto textured = scene(
      R"(<texture name="radiance" type="checkerboard"><rgb name="color0" value="4, 2, 1"/><rgb name="color1" value="4, 2, 1"/></texture>)");
  for (const char* integrator : {"path", "bdpt"}) {
    const Film a = renderScene(*plain, integrator, 8, 1, 3),
               b = renderScene(*textured, integrator, 8, 1, 3);
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x)
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(a.pixel(x, y).mean[c], b.pixel(x, y).mean[c])
              << integrator << " " << x << " " << y;
  }
  EXPECT_THROW(
      scene(R"(<rgb name="radiance" value="1"/><texture name="radiance" type="checkerboard"/>)"),
      Error);
  EXPECT_THROW(
      scene(
          R"(<texture name="radiance" type="checkerboard"><rgb name="color0" value="-1"/></texture>)"),
      Error);
  EXPECT_THROW(scene(R"(<texture name="reflectance" type="checkerboard"/>)"), Error);
}

}  // namespace
}  // namespace kiln::test
