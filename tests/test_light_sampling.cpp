// Each light's sampling density, as the solid-angle pdf the integrators use for
// MIS, against the directions it actually produces: chi-squared goodness of fit
// at significance 1e-3 per light shape, 10^6 samples.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "render/core/hash.h"
#include "tests/direction_chi2.h"
#include "tests/render_helpers.h"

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

}  // namespace
}  // namespace kiln::test
