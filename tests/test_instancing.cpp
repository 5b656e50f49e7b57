// Mitsuba's shapegroup and instance: an instanced shape renders as the same
// shape placed by the instance's transform would. The two scenes below
// differ only in that; with the same seed their samples see the same
// geometry to within float rounding, so the images agree to within
// rounding, through five bounces, anisotropic roughness (oriented by dp/du), bump mapping
// and a mask.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "render/core/error.h"
#include "render/film/film.h"
#include "render/scene/scene.h"
#include "render/shapes/shape.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

// A sphere, a bump-mapped cube with a checkerboard and a masked rectangle
// (each shape's XML takes its to_world at $T); a floor and a sphere light
// outside them. No light whose choice depends on the scene's bounds (which
// an instance's box widens): both scenes then draw the same samples.
const std::string kShapes[] = {
    R"(<shape type="sphere"><point name="center" x="0.3" y="0.2" z="0.1"/><float name="radius" value="0.35"/>
<bsdf type="roughconductor"><float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.3"/></bsdf>$T</shape>)",
    R"(<shape type="cube">$T<bsdf type="bumpmap"><texture type="checkerboard"><transform name="to_uv"><scale value="4"/></transform></texture>
<float name="scale" value="0.2"/><bsdf type="diffuse"><texture name="reflectance" type="checkerboard">
<rgb name="color0" value="0.8, 0.2, 0.2"/><rgb name="color1" value="0.2, 0.8, 0.2"/></texture></bsdf></bsdf></shape>)",
    R"(<shape type="rectangle">$T<bsdf type="mask"><texture name="opacity" type="checkerboard"><rgb name="color0" value="0"/><rgb name="color1" value="1"/></texture>
<bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.7, 0.2"/></bsdf></bsdf></bsdf></shape>)",
};
const char* kPlacements[] = {
    R"(<translate x="-0.5"/>)",
    R"(<scale x="0.3" y="0.5" z="0.2"/><rotate z="1" angle="30"/><translate x="0.6" y="0.3" z="0.2"/>)",
    R"(<scale value="0.5"/><rotate x="1" angle="-70"/><translate y="-0.6" z="0.5"/>)",
};

std::string sceneWith(const std::string& body, int depth = 2) {
  return R"(<scene version="3.0.0"><default name="depth" value=")" + std::to_string(depth) +
         R"("/><integrator type="path"><integer name="max_depth" value="$depth"/></integrator>
<sensor type="perspective"><float name="fov" value="50"/>
<transform name="to_world"><lookat origin="0.5,-3,2" target="0,0,0.3" up="0,0,1"/></transform>
<film type="hdrfilm"><integer name="width" value="48"/><integer name="height" value="36"/>
<rfilter type="box"/></film></sensor>
<shape type="rectangle"><transform name="to_world"><scale value="4"/></transform></shape>
<shape type="sphere"><point name="center" x="1" y="-1" z="3"/><float name="radius" value="0.3"/>
<emitter type="area"><rgb name="radiance" value="20"/></emitter></shape>
)" + body +
         "</scene>";
}

std::string replaced(std::string s, const std::string& what, const std::string& by) {
  return s.replace(s.find(what), what.size(), by);
}

TEST(Instancing, AnInstanceRendersAsTheShapePlacedByItsTransform) {
  // The groups hold the shapes in their own space; an instance places each,
  // the mesh group's by a transform with a non-uniform scale (an analytic
  // sphere takes only uniform ones, as Mitsuba's); the direct scene composes
  // the instance's transform into each shape's own.
  const std::string meshT =
      R"(<scale x="1.2" y="0.8" z="1"/><rotate z="1" angle="25"/><translate x="0.1" y="0.2"/>)";
  const std::string sphereT =
      R"(<scale value="0.9"/><rotate y="1" angle="40"/><translate z="0.1"/>)";
  std::string direct, grouped;
  for (int i = 0; i < 3; ++i) {
    const std::string& T = i == 0 ? sphereT : meshT;
    direct += replaced(
        kShapes[i], "$T",
        std::string(R"(<transform name="to_world">)") + kPlacements[i] + T + "</transform>");
    if (i == 0 || i == 1)
      grouped +=
          i == 0 ? R"(<shape type="shapegroup" id="s">)" : R"(<shape type="shapegroup" id="m">)";
    grouped +=
        replaced(kShapes[i], "$T",
                 std::string(R"(<transform name="to_world">)") + kPlacements[i] + "</transform>");
    if (i == 0 || i == 2) grouped += "</shape>";
  }
  grouped +=
      R"(<shape type="instance"><ref id="s"/><transform name="to_world">)" + sphereT +
      R"(</transform></shape><shape type="instance"><ref id="m"/><transform name="to_world">)" +
      meshT + "</transform></shape>";
  auto a = sceneFromString(sceneWith(direct, 5));
  auto b = sceneFromString(sceneWith(grouped, 5));
  const Film fa = renderScene(*a, "path", 64, 0, 7), fb = renderScene(*b, "path", 64, 0, 7);
  double sumA = 0, sumB = 0, sumDiff = 0;
  int differing = 0;
  for (int y = 0; y < fa.height(); ++y)
    for (int x = 0; x < fa.width(); ++x)
      for (int c = 0; c < 3; ++c) {
        const double va = fa.pixel(x, y).mean[c], vb = fb.pixel(x, y).mean[c];
        sumA += va;
        sumB += vb;
        sumDiff += std::abs(va - vb);
        differing += std::abs(va - vb) > 1e-3 * (1 + va);
      }
  std::printf("instanced vs placed: means %.6f %.6f, mean |diff| %.3g, %d of %d values differ\n",
              sumA, sumB, sumDiff / sumA, differing, fa.width() * fa.height() * 3);
  EXPECT_GT(sumA, 0);
  // Measured: 3.6e-7 and no value off by 1e-3 (the instance's point and
  // normal are the placed shape's to within float rounding). A grazing ray
  // that rounding sends onto another path may differ; a few are allowed.
  EXPECT_LT(sumDiff / sumA, 1e-5);
  EXPECT_LE(differing, 5);
}

// An anisotropic BSDF's shading frame has its x axis along dp/du, as
// Mitsuba's: on a rectangle turned 30 degrees about its normal, placed
// directly or through an instance, and on a sphere (dp/du along +phi). An
// isotropic BSDF keeps the frame of its normal alone.
TEST(Instancing, AnAnisotropicFrameFollowsDpDu) {
  const std::string aniso =
      R"(<bsdf type="roughconductor"><float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.4"/></bsdf>)";
  const std::string turn =
      R"(<transform name="to_world"><rotate z="1" angle="30"/><translate z="0.5"/></transform>)";
  const std::string rect = R"(<shape type="rectangle">)" + aniso;
  const struct {
    std::string body;
    Vec3 origin, s;
  } cases[] = {
      {rect + turn + "</shape>", {0.1f, 0.2f, 3}, {0.8660254f, 0.5f, 0}},
      {R"(<shape type="shapegroup" id="g">)" + rect + R"(</shape></shape>
<shape type="instance"><ref id="g"/>)" +
           turn + "</shape>",
       {0.1f, 0.2f, 3},
       {0.8660254f, 0.5f, 0}},
      {R"(<shape type="sphere"><float name="radius" value="0.5"/><point name="center" x="0" y="0" z="1"/>)" +
           aniso + "</shape>",
       {3, 0, 1.2f},
       {0, 1, 0}},
      {R"(<shape type="shapegroup" id="g"><shape type="sphere"><float name="radius" value="0.5"/>)" +
           aniso +
           R"(</shape></shape><shape type="instance"><ref id="g"/><transform name="to_world"><translate z="1"/></transform></shape>)",
       {3, 0, 1.2f},
       {0, 1, 0}},
  };
  for (const auto& c : cases) {
    auto scene = sceneFromString(sceneWith(c.body));
    Hit hit;
    const Vec3 d = c.origin.x == 3 ? Vec3(-1, 0, 0) : Vec3(0, 0, -1);
    // The scene is held shifted so that the camera sits at the origin.
    ASSERT_TRUE(scene->intersect(Ray{scene->worldShift().point(c.origin), d}, hit)) << c.body;
    ASSERT_TRUE(hit.shape->anisotropic) << c.body;
    const Frame f = shadingFrame(hit);
    EXPECT_GT(dot(f.s, c.s), 0.9999f) << c.body;
    EXPECT_NEAR(dot(f.s, f.n), 0, 1e-6f);
    EXPECT_NEAR(length(f.t), 1, 1e-6f);
  }
  auto scene = sceneFromString(sceneWith(""));
  Hit hit;
  ASSERT_TRUE(scene->intersect(Ray{scene->worldShift().point({0.1f, 0.2f, 3}), {0, 0, -1}}, hit));
  EXPECT_FALSE(hit.shape->anisotropic);
  const Frame f = shadingFrame(hit), g(hit.ns);
  EXPECT_EQ(f.s.x, g.s.x);
  EXPECT_EQ(f.s.y, g.s.y);
}

TEST(Instancing, WhatItCannotMeanIsAnError) {
  auto expectError = [](const std::string& body, const std::string& part) {
    try {
      sceneFromString(sceneWith(body));
      ADD_FAILURE() << "no error for " << body;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expectError(
      R"(<shape type="shapegroup" id="g"><shape type="sphere"><emitter type="area"/></shape></shape>)",
      "an instanced shape cannot emit");
  expectError(R"(<shape type="instance"/>)", "exactly one <ref> to a shapegroup");
  expectError(R"(<shape type="shapegroup" id="g"><shape type="sphere"/></shape>
<shape type="shapegroup" id="h"><shape type="instance"><ref id="g"/></shape></shape>)",
              "belongs at the top level");
  expectError(R"(<shape type="shapegroup" id="g"><bsdf type="diffuse"/></shape>)",
              "a shapegroup holds only shapes");
  // The ellipsoid an instance may make is not a sphere's own to_world's.
  expectError(
      R"(<shape type="sphere"><transform name="to_world"><scale x="1" y="2" z="1"/></transform></shape>)",
      "a sphere's to_world must scale uniformly");
}

}  // namespace
}  // namespace kiln::test
