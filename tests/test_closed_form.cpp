// The hard-case corpus: scenes whose answer is known in closed form, swept
// over the ranges where floating point gives way (issue 24), each z-tested
// for every integrator that can render it and every sampler.
//
// Significance: each case compares the image mean with its answer at 4
// standard errors of the mean (two-sided level 6.3e-5 per case) plus a
// relative 1e-5 for float rounding, which matters only where the samples are
// nearly all alike and the standard error nearly zero.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "render/core/error.h"
#include "render/film/film.h"
#include "render/integrators/mlt.h"
#include "render/integrators/renderer.h"
#include "render/samplers/sampler.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

struct Estimate {
  double mean = 0, sigma = 0;
};

// The mean of every pixel's green channel and its standard error.
Estimate imageMean(const Film& f) {
  Estimate e;
  double var = 0;
  const double n = double(f.width()) * f.height();
  for (int y = 0; y < f.height(); ++y)
    for (int x = 0; x < f.width(); ++x) {
      e.mean += f.pixel(x, y).mean[1] / n;
      var += f.pixel(x, y).varianceOfMean(1) / (n * n);
    }
  e.sigma = std::sqrt(var);
  return e;
}

void expectAnswer(const Film& f, double answer, const std::string& what) {
  ASSERT_EQ(f.rejectedSamples(), 0u) << what;
  const Estimate e = imageMean(f);
  std::printf("%-48s %.6g (answer %.6g, sigma %.2g)\n", what.c_str(), e.mean, answer, e.sigma);
  EXPECT_NEAR(e.mean, answer, 4 * e.sigma + 1e-5 * answer) << what;
}

// A diffuse floor (albedo 0.5) seen straight down through a `fov`-degree
// view, with `light` (shapes or emitters, XML) above it.
std::string floorUnder(const std::string& light, const std::string& fov = "2") {
  return R"(<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="3"/></integrator>
<sensor type="perspective"><float name="fov" value=")" +
         fov + R"("/>
<transform name="to_world"><lookat origin="0,0,0.5" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
<rfilter type="box"/></film></sensor>
<shape type="rectangle"><transform name="to_world"><scale value="1000"/></transform>
<bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape>)" +
         light + "</scene>";
}

// That floor under a black sphere light of radius r centred d = 10 above
// it. Over the floor under it the irradiance is pi L sin^2(theta_max)
// cos(beta) exactly, so the floor's radiance is 0.5 L (r/d)^2 to within
// cos(beta) > 1 - 4e-7; L is chosen to make it 1.
std::string sphereOverFloor(double ratio) {
  const double d = 10, r = d * ratio, L = 1 / (0.5 * ratio * ratio);
  return floorUnder(R"(<shape type="sphere"><point name="center" x="0" y="0" z=")" + num(d) +
                    R"("/><float name="radius" value=")" + num(r) + R"("/>
<bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
<emitter type="area"><rgb name="radiance" value=")" +
                    num(L) + R"("/></emitter></shape>)");
}

TEST(ClosedForm, SphereLightsOfAnySizeLightTheFloorExactly) {
  for (double ratio : {1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 1e-2, 0.1, 0.5, 0.9}) {
    auto scene = sceneFromString(sphereOverFloor(ratio));
    for (const char* integrator : {"path", "nee", "bdpt"})
      expectAnswer(renderScene(*scene, integrator, 256, 0, 3), 1.0,
                   std::string(integrator) + ", r/d = " + num(ratio));
    for (const char* sampler : {"stratified", "lhs", "sobol"})
      expectAnswer(renderScene(*scene, "path", 16, 0, 3, sampler), 1.0,
                   std::string("path with ") + sampler + ", r/d = " + num(ratio));
  }
}

// The same floor under a disk light of radius R facing it from h = 10 above:
// on the axis the irradiance is pi L R^2 / (h^2 + R^2) exactly; over the
// 2-degree view it changes by at most 3e-6 relative (at the view's corners,
// from the off-axis formula), inside the 1e-5 the comparison allows. The
// floor's radiance is 0.5 L R^2 / (h^2 + R^2); L is chosen to make it 1.
TEST(ClosedForm, DiskLightsLightTheFloorExactly) {
  for (double ratio : {1e-3, 1e-2, 0.3, 2.0}) {
    const double h = 10, R = h * ratio, L = (h * h + R * R) / (0.5 * R * R);
    auto scene = sceneFromString(
        floorUnder(R"(<shape type="disk"><transform name="to_world"><scale value=")" + num(R) +
                   R"("/><rotate x="1" angle="180"/><translate z=")" + num(h) + R"("/></transform>
<emitter type="area"><rgb name="radiance" value=")" +
                   num(L) + R"("/></emitter></shape>)"));
    // Uniform area sampling of a large disk is noisy: more samples there.
    const int spp = ratio < 0.1 ? 16 : 1024;
    for (const char* integrator : {"path", "nee", "bdpt"})
      expectAnswer(renderScene(*scene, integrator, spp, 0, 3), 1.0,
                   std::string(integrator) + ", disk R/h = " + num(ratio));
    expectAnswer(renderScene(*scene, "path", spp, 0, 3, "sobol"), 1.0,
                 "path with sobol, disk R/h = " + num(ratio));
  }
}

// The same with elliptical disks: to_world maps the unit disk's axes to
// (A, 0, 0) and (S, B, 0), an ellipse whose semi-axes are the singular
// values s1, s2 of that 2 x 2 map (a shear only turns it). On the axis the
// irradiance is L times the integral over phi of R^2 / (2 (h^2 + R^2)), R(phi)
// = s1 s2 / sqrt((s2 cos phi)^2 + (s1 sin phi)^2) the ellipse's radius; the
// trapezoid rule on this smooth periodic integrand is exact to rounding.
// Over the 2-degree view the irradiance moves by about 1e-6 relative. bsdf
// finds the light only by hitting it, nee only by sampling its area.
TEST(ClosedForm, EllipticalDiskLightsLightTheFloorExactly) {
  struct Case {
    double A, B, S;
  };
  for (const Case& c : {Case{1, 3, 0}, Case{0.2, 5, 0}, Case{2, 2, 1.5}, Case{0.01, 0.03, 0}}) {
    const double h = 10, pi = 3.14159265358979323846;
    // M^T M for M = [[A, S], [0, B]]: its eigenvalues are s1^2 and s2^2.
    const double p = c.A * c.A, q = c.A * c.S, r = c.S * c.S + c.B * c.B;
    const double mid = 0.5 * (p + r), dev = std::sqrt(0.25 * (p - r) * (p - r) + q * q);
    const double s1 = std::sqrt(mid + dev), s2 = std::sqrt(mid - dev);
    double integral = 0;
    const int n = 1 << 16;
    for (int i = 0; i < n; ++i) {
      const double phi = 2 * pi * (i + 0.5) / n;
      const double R2 =
          s1 * s1 * s2 * s2 / (std::pow(s2 * std::cos(phi), 2) + std::pow(s1 * std::sin(phi), 2));
      integral += R2 / (2 * (h * h + R2)) * (2 * pi / n);
    }
    // Floor radiance 0.5 E / pi = 1.
    const double L = 1 / (0.5 * integral / pi);
    const std::string matrix =
        num(c.A) + " " + num(c.S) + " 0 0 0 " + num(c.B) + " 0 0 0 0 1 0 0 0 0 1";
    auto scene = sceneFromString(
        floorUnder(R"(<shape type="disk"><transform name="to_world"><matrix value=")" + matrix +
                   R"("/><rotate x="1" angle="180"/><translate z=")" + num(h) + R"("/></transform>
<emitter type="area"><rgb name="radiance" value=")" +
                   num(L) + R"("/></emitter></shape>)"));
    const std::string what =
        "ellipse " + num(c.A) + " x " + num(c.B) + (c.S != 0 ? " sheared " + num(c.S) : "");
    const int spp = c.A < 0.1 ? 16 : 1024;
    for (const char* integrator : {"path", "nee", "bdpt"})
      expectAnswer(renderScene(*scene, integrator, spp, 0, 3), 1.0,
                   std::string(integrator) + ", " + what);
    if (c.A >= 0.1)  // a light the size of a pixel's footprint is rarely hit
      expectAnswer(renderScene(*scene, "bsdf", 4 * spp, 0, 3), 1.0, "bsdf, " + what);
  }
}

// The floor under delta lights, 10 above the point it sees. A point light of
// intensity I gives radiance 0.5 I cos(theta) / (pi r^2); over the 2-degree
// view that changes by 1.2e-6 relative from its centre. A spot aimed straight
// down is the point light there; tilted so the view sits at angle a between
// beam_width b and cutoff c, it is scaled by (c - a) / (c - b), and over a
// 0.2-degree view the falloff's curvature moves that by under 1e-6. A
// directional light of irradiance E arriving at angle a from the vertical
// gives 0.5 E cos(a) / pi everywhere. Each is chosen to make the floor 1.
TEST(ClosedForm, PointSpotAndDirectionalLightsLightTheFloorExactly) {
  const double h = 10, I = 2 * kPi * h * h;
  struct Case {
    std::string name, light, fov;
  };
  const std::string at = R"(<lookat origin="0,0,10" target=")";
  const std::vector<Case> cases = {
      {"point",
       R"(<emitter type="point"><point name="position" x="0" y="0" z="10"/>
<rgb name="intensity" value=")" +
           num(I) + R"("/></emitter>)",
       "2"},
      {"spot, on its axis",
       R"(<emitter type="spot"><transform name="to_world">)" + at + R"(0,0,0" up="0,1,0"/>
</transform><rgb name="intensity" value=")" +
           num(I) + R"("/></emitter>)",
       "2"},
      // Tilted by 15 degrees with beam 10 and cutoff 20: falloff 1/2.
      {"spot, in its falloff",
       R"(<emitter type="spot"><transform name="to_world">)" + at +
           num(h * std::tan(15 * kPi / 180)) +
           R"(,0,0" up="0,1,0"/></transform><float name="cutoff_angle" value="20"/>
<float name="beam_width" value="10"/><rgb name="intensity" value=")" +
           num(2 * I) + R"("/></emitter>)",
       "0.2"},
      {"directional, from above",
       R"(<emitter type="directional"><vector name="direction" x="0" y="0" z="-1"/>
<rgb name="irradiance" value=")" +
           num(2 * kPi) + R"("/></emitter>)",
       "2"},
      {"directional, 60 degrees off",
       R"(<emitter type="directional"><vector name="direction" x=")" + num(std::sqrt(3.0)) +
           R"(" y="0" z="-1"/><rgb name="irradiance" value=")" + num(4 * kPi) + R"("/></emitter>)",
       "2"},
  };
  for (const Case& c : cases) {
    auto scene = sceneFromString(floorUnder(c.light, c.fov));
    for (const char* integrator : {"path", "nee", "direct", "bdpt"})
      expectAnswer(renderScene(*scene, integrator, 256, 0, 3), 1.0,
                   std::string(integrator) + ", " + c.name);
    for (const char* sampler : {"stratified", "sobol"})
      expectAnswer(renderScene(*scene, "path", 16, 0, 3, sampler), 1.0,
                   std::string("path with ") + sampler + ", " + c.name);
  }
}

// A spot light's projected texture, as Mitsuba projects it: the spot
// 10 above the floor aims straight down by a lookat with up +y, so its
// local x is world -x and its local y world +y, and the floor point the
// camera sees, offset (X, Y) from the spot's foot, looks the texture up at
// uv = 0.5 + 0.5 (-X, Y) / (10 tan(cutoff)). A checkerboard (color0 where
// u > 1/2 and v > 1/2 agree, color1 elsewhere) placed so that the point sits
// at uv (1/4, 1/4), (3/4, 1/4) and (1/4, 3/4) picks color0, color1, color1:
// a wrong axis or sign picks the other colour. The point is 14.4 degrees off
// the axis, inside the 15-degree beam; the floor's radiance is
// 0.5 I cos / (pi d^2) times the colour, I chosen to make it 1.
TEST(ClosedForm, ASpotLightProjectsItsTextureAsMitsubaDoes) {
  const double h = 10, t = std::tan(20 * 3.14159265358979323846 / 180);
  struct Case {
    double u, v, colour;
  };
  for (const Case& c : {Case{0.25, 0.25, 0.4}, Case{0.75, 0.25, 0.9}, Case{0.25, 0.75, 0.9}}) {
    // The spot's foot sits at (-X, -Y) so that the seen point is (X, Y) from it.
    const double X = -(c.u - 0.5) * 2 * h * t, Y = (c.v - 0.5) * 2 * h * t;
    const double d2 = X * X + Y * Y + h * h, cosT = h / std::sqrt(d2);
    const double I = 3.14159265358979323846 * d2 / (0.5 * cosT * c.colour);
    const std::string foot = num(-X) + "," + num(-Y);
    auto scene = sceneFromString(
        floorUnder(R"(<emitter type="spot"><transform name="to_world"><lookat origin=")" + foot +
                   R"(,10" target=")" + foot + R"(,0" up="0,1,0"/></transform>
<float name="cutoff_angle" value="20"/><rgb name="intensity" value=")" +
                   num(I) + R"("/><texture type="checkerboard" name="texture">
<rgb name="color0" value="0.4"/><rgb name="color1" value="0.9"/></texture></emitter>)"));
    const std::string what = "uv " + num(c.u) + ", " + num(c.v);
    for (const char* integrator : {"path", "nee", "direct", "bdpt"})
      expectAnswer(renderScene(*scene, integrator, 64, 0, 3), 1.0,
                   std::string(integrator) + ", spot texture at " + what);
  }
}

// A projector 10 above the floor aimed straight down (fov 60, a square
// image): its intensity pi s E(uv) / cos^3 lays pi s E(uv) / d^2 on the
// floor at every point of the image, however far off the axis, so the
// floor's radiance is s E / 200. Seen 22 degrees off the axis, a constant
// image with s E = 200 makes it 1. With a checkerboard the seen point,
// offset (X, Y) from the foot, looks the image up at the camera's mapping,
// uv = (1/2 + X / (2 d tan), 1/2 - Y / (2 d tan)) (the lookat with up +y
// makes local x world -x): placed at uv (1/4, 1/4), (3/4, 1/4) and (1/4, 3/4)
// it picks color0, color1, color1; a wrong axis or sign picks the other.
TEST(ClosedForm, AProjectorLaysItsImageOnTheFloorAsMitsubaDoes) {
  const double h = 10, t = std::tan(30 * kPi / 180);
  struct Case {
    double u, v, colour;
    bool textured;
  };
  for (const Case& c : {Case{0.85, 0.5, 1.0, false}, Case{0.25, 0.25, 0.4, true},
                        Case{0.75, 0.25, 0.9, true}, Case{0.25, 0.75, 0.9, true}}) {
    const double X = (c.u - 0.5) * 2 * h * t, Y = -(c.v - 0.5) * 2 * h * t;
    const std::string foot = num(-X) + "," + num(-Y);
    const std::string image =
        c.textured
            ? R"(<texture type="checkerboard" name="irradiance"><rgb name="color0" value="0.4"/>
<rgb name="color1" value="0.9"/></texture>)"
            : R"(<rgb name="irradiance" value="2"/>)";
    auto scene = sceneFromString(
        floorUnder(R"(<emitter type="projector"><transform name="to_world"><lookat origin=")" +
                   foot + R"(,10" target=")" + foot + R"(,0" up="0,1,0"/></transform>
<float name="fov" value="60"/><float name="scale" value=")" +
                   num(200 / (c.textured ? c.colour : 2.0)) + R"("/>)" + image + "</emitter>"));
    const std::string what = "projector, uv " + num(c.u) + ", " + num(c.v);
    for (const char* integrator : {"path", "nee", "direct", "bdpt"})
      expectAnswer(renderScene(*scene, integrator, 64, 0, 3), 1.0,
                   std::string(integrator) + ", " + what);
  }
  // What a projector cannot mean.
  for (const std::string& bad :
       {std::string(R"(<transform name="to_world"><scale value="2"/></transform>)"),
        std::string(R"(<float name="fov" value="40"/><string name="focal_length" value="35mm"/>)"),
        std::string(R"(<float name="scale" value="-1"/>)")}) {
    EXPECT_THROW(sceneFromString(floorUnder(R"(<emitter type="projector">)" + bad + "</emitter>")),
                 Error)
        << bad;
  }
}

// The floor under a directional light (0.5 E / pi = 1 unmasked) seen
// through a black masked sheet halfway between it and the camera: the
// camera ray passes the sheet with probability 1 - opacity and the light's
// with the same, so the image is (1 - opacity)^2 for every integrator.
// Sheets with opacity 0 and 1 must be exact.
TEST(ClosedForm, AMaskedSheetPassesLightByItsOpacity) {
  // The sheet as a rectangle, and as an elliptical disk (Embree user
  // geometry, whose callbacks must run the mask's filter too).
  const std::string sheets[] = {
      R"(<shape type="rectangle"><transform name="to_world"><scale value="1000"/><translate z="0.25"/></transform>)",
      R"(<shape type="disk"><transform name="to_world"><scale x="1000" y="2000"/><translate z="0.25"/></transform>)"};
  for (const std::string& sheet : sheets)
    for (double opacity : {0.0, 0.3, 0.8, 1.0}) {
      auto scene = sceneFromString(floorUnder(
          sheet + R"(
<bsdf type="mask"><float name="opacity" value=")" +
          num(opacity) +
          R"("/><bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf></bsdf></shape>
<emitter type="directional"><vector name="direction" x="0" y="0" z="-1"/>
<rgb name="irradiance" value=")" +
          num(2 * kPi) + R"("/></emitter>)"));
      const double answer = (1 - opacity) * (1 - opacity);
      const std::string what =
          std::string(sheet.find("disk") != std::string::npos ? "elliptical disk" : "rectangle") +
          ", opacity " + num(opacity);
      for (const char* integrator : {"path", "nee", "direct", "bdpt"})
        expectAnswer(renderScene(*scene, integrator, 64, 0, 3), answer,
                     std::string(integrator) + ", " + what);
      expectAnswer(renderScene(*scene, "path", 64, 0, 3, "sobol"), answer,
                   "path with sobol, " + what);
    }
}

// A point light of intensity 4 pi at the centre of a closed diffuse sphere
// (albedo 0.5, radius 2, no emission): every wall point gets I / R^2 directly
// and pi L from the rest of the wall, so every pixel sees
// L = 0.5 I / (pi R^2 0.5) = 1, through paths of every length.
TEST(ClosedForm, APointLightInsideASphereSeesTheGeometricSeries) {
  std::string xml = insideSphereScene(0.5, 0, 8);
  xml.insert(xml.rfind("</scene>"),
             R"(<emitter type="point"><point name="position" x="0.1" y="0.2" z="-0.3"/>
<rgb name="intensity" value=")" +
                 num(4 * kPi) + R"("/></emitter>)");
  auto scene = sceneFromString(xml);
  for (const char* integrator : {"path", "nee", "bdpt"})
    expectAnswer(renderScene(*scene, integrator, 256, 0, 3), 1.0,
                 std::string(integrator) + ", point light in a sphere");
  expectAnswer(renderScene(*scene, "path", 256, 0, 3, "sobol"), 1.0,
               "path with sobol, point light in a sphere");
}

// Estimators that find light only by hitting emitters refuse delta lights
// instead of rendering black.
TEST(ClosedForm, IntegratorsThatCannotSeeDeltaLightsSaySo) {
  auto scene = sceneFromString(
      floorUnder(R"(<emitter type="point"><point name="position" x="0" y="0" z="10"/></emitter>)"));
  for (const char* integrator : {"naive", "emit-reflect", "bsdf"}) {
    try {
      renderScene(*scene, integrator, 1);
      ADD_FAILURE() << integrator << " rendered a scene lit by a point light";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("no ray hits a point, spot or directional light"),
                std::string::npos)
          << e.what();
    }
  }
}

// A camera inside a closed diffuse sphere (albedo 0.5) that emits Le inward,
// at `offset` from the origin and `scale` (render_helpers.h): every pixel sees
// Le / (1 - 0.5) = 2 Le.
std::string insideSphere(double offset, double scale, double Le) {
  return emittingSphereAt(offset, scale, Le, 8);
}

// The film resolves 2^-33 absolutely (film.h); a mean is off by at most that.
constexpr double kFilmResolution = 0x1p-33;

TEST(ClosedForm, AnyRadianceFromTinyToHugeRendersExactly) {
  for (double Le : {1e-6, 1e-3, 1.0, 1e3, 1e6, 1e9, 5e11}) {
    auto scene = sceneFromString(insideSphere(0, 1, Le));
    for (const char* integrator : {"bsdf", "nee", "path", "bdpt"}) {
      const Film f = renderScene(*scene, integrator, 64, 0, 5);
      const Estimate e = imageMean(f);
      const std::string what = std::string(integrator) + ", Le = " + num(Le);
      std::printf("%-48s %.6g (answer %.6g, sigma %.2g)\n", what.c_str(), e.mean, 2 * Le, e.sigma);
      ASSERT_EQ(f.rejectedSamples(), 0u) << what;
      EXPECT_NEAR(e.mean, 2 * Le, 4 * e.sigma + 1e-5 * 2 * Le + kFilmResolution) << what;
    }
  }
}

// Every integrator that renders the emitting sphere with a finite variance
// (naive's and emit-reflect's are infinite here, test_furnace.cpp), and path
// with every sampler.
TEST(ClosedForm, FarFromTheOriginAndAtAnyScaleNoLightLeaks) {
  struct Run {
    const char *integrator, *sampler;
  };
  const Run runs[] = {{"bsdf", "independent"}, {"nee", "independent"}, {"path", "independent"},
                      {"bdpt", "independent"}, {"path", "stratified"}, {"path", "lhs"},
                      {"path", "sobol"}};
  auto what = [](const Run& r, const std::string& where) {
    return std::string(r.integrator) + " (" + r.sampler + "), " + where;
  };
  for (double offset : {0.0, 1e2, 1e4, 1e5, 1e6})
    for (const Run& r : runs)
      expectAnswer(renderScene(*sceneFromString(insideSphere(offset, 1, 0.5)), r.integrator, 64, 0,
                               9, r.sampler),
                   1.0, what(r, "offset " + num(offset)));
  for (double scale : {1e-5, 1e-4, 1e-2, 1e2, 1e4, 1e5})
    for (const Run& r : runs)
      expectAnswer(renderScene(*sceneFromString(insideSphere(0, scale, 0.5)), r.integrator, 64, 0,
                               9, r.sampler),
                   1.0, what(r, "scale " + num(scale)));
}

// Long paths at small and large scales, with enough samples to see 0.1%:
// the roulette of bdpt's light subpaths once judged a throughput that scales
// with the light's area density and cut them short at small scales (0.998
// at scale 1e-4, 8 standard errors dark).
TEST(ClosedForm, BdptIsExactAtAnyScaleToLongPaths) {
  for (double scale : {1e-4, 1.0, 1e4})
    expectAnswer(renderScene(*sceneFromString(insideSphere(0, scale, 0.5)), "bdpt", 1024, 0, 6),
                 1.0, "bdpt 1024 spp, scale " + num(scale));
}

// The emitting sphere again with `inner` (shapes, XML) inside it, and the
// integrator's max_depth.
std::string insideSphereWith(const std::string& inner, double albedo, int maxDepth) {
  return R"(<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value=")" +
         std::to_string(maxDepth) + R"("/></integrator>
<sensor type="perspective"><float name="fov" value="100"/>
<transform name="to_world"><lookat origin="0.3,-0.2,0.1" target="1,1,1"/></transform>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
<rfilter type="box"/></film></sensor>
<shape type="sphere"><float name="radius" value="2"/><boolean name="flip_normals" value="true"/>
<bsdf type="diffuse"><rgb name="reflectance" value=")" +
         num(albedo) + R"("/></bsdf>
<emitter type="area"><rgb name="radiance" value="0.5"/></emitter></shape>)" +
         inner + "</scene>";
}

// A dielectric of IOR 1 reflects nothing and bends nothing: a glass sphere
// of it in the emitting sphere leaves every pixel at 1.
TEST(ClosedForm, ADielectricOfIndexOneIsInvisible) {
  const std::string glass =
      R"(<shape type="sphere"><point name="center" x="0.6" y="0.5" z="0.6"/><float name="radius" value="0.4"/>
<bsdf type="dielectric"><float name="int_ior" value="1"/><float name="ext_ior" value="1"/></bsdf></shape>)";
  auto scene = sceneFromString(insideSphereWith(glass, 0.5, -1));
  for (const char* integrator : {"path", "bdpt"})
    expectAnswer(renderScene(*scene, integrator, 64, 0, 2), 1.0,
                 std::string(integrator) + ", IOR 1 glass sphere");
}

// Albedo 0.99 to depth 10000: the answer 0.5 (1 - 0.99^10000) / 0.01 is 50
// to 1e-42; paths are 100 bounces long on average and some thousands. At
// 1024 spp the standard error is about 0.2, so a roulette of infinite
// variance (survival capped at 0.95: 41.8 +- 1.6) fails; at 64 spp it did not.
TEST(ClosedForm, DepthTenThousand) {
  auto scene = sceneFromString(insideSphereWith("", 0.99, 10000));
  expectAnswer(renderScene(*scene, "path", 1024, 0, 4), 50.0, "path, albedo 0.99, max_depth 10000");
}

// A perfect mirror (Mitsuba's conductor material "none": F = 1 at every
// angle) in the furnace reflects radiance 1 from everywhere, so it is
// invisible at any roughness whose microfacets lose no energy: smooth, and
// rough down to alpha 1e-4, where the distribution is a spike that a float
// half-vector must still resolve (single-scattering loss there is of order
// alpha^2, far below the 1e-5 the comparison allows). Beckmann and GGX, for
// every integrator that renders glossy surfaces. At alpha 1 the loss is large
// and known: the next test.
TEST(ClosedForm, PerfectMirrorsOfTinyRoughnessAreInvisible) {
  struct Case {
    std::string bsdf, what;
  };
  std::vector<Case> cases = {
      {R"(<bsdf type="conductor"><string name="material" value="none"/></bsdf>)", "smooth mirror"}};
  for (const char* dist : {"beckmann", "ggx"})
    for (const char* alpha : {"1e-4", "1e-3"})
      cases.push_back(
          {std::string(
               R"(<bsdf type="roughconductor"><string name="material" value="none"/><string name="distribution" value=")") +
               dist + R"("/><float name="alpha" value=")" + alpha + R"("/></bsdf>)",
           std::string(dist) + " alpha " + alpha});
  for (const Case& c : cases) {
    const std::string mirror =
        R"(<shape type="sphere"><point name="center" x="0.6" y="0.5" z="0.6"/><float name="radius" value="0.4"/>)" +
        c.bsdf + "</shape>";
    auto scene = sceneFromString(insideSphereWith(mirror, 0.5, -1));
    for (const char* integrator : {"path", "bdpt"})
      expectAnswer(renderScene(*scene, integrator, 256, 0, 3), 1.0,
                   std::string(integrator) + ", " + c.what);
  }
}

// A perfect mirror (F = 1) of roughness alpha 1 under a sky of radiance 1
// reflects its directional albedo: with Kiln's (and Mitsuba's) separable
// G = G1(wi) G1(wo),
//   E(mu_o) = G1(mu_o) / (4 mu_o) * integral over the hemisphere of D(h) G1(wi).
// GGX at alpha 1 has D = 1/pi everywhere and G1(v) = 2 cos(v) / (1 + cos(v)),
// so E = 2 (1 - ln 2) / (1 + mu_o) in closed form (the height-correlated G
// would give 1 - mu_o ln(1 + 1 / mu_o) instead, 10% apart at 60 degrees).
// Beckmann's has no closed form; the test integrates its D and exact Smith
// G1 (Walter et al. 2007, eq. 27 with erf, no rational fit) by the midpoint
// rule, written here apart from the renderer's code, and the same rule gives
// GGX's closed form to 1e-6 of itself. A rectangle seen through a 1-degree
// view at 0 and 60 degrees off its normal: mu_o varies over the image by up
// to 8e-5 and 8e-3, mostly linearly, and the image's mean of E(mu_o) differs
// from E at the centre by 1.3e-5 and 1.7e-5 of itself for GGX, 3.4e-5 and
// 6e-7 for Beckmann (E fitted by a quadratic in mu_o through quadrature
// values, averaged over 32 x 32 rays of the view), under a hundredth of the
// 4 standard errors.
// Every integrator that renders glossy surfaces, and every sampler with path.
double roughnessOneAlbedo(bool ggx, double muO) {
  auto lambda = [&](double mu) {  // Smith's Lambda at alpha 1
    const double t2 = (1 - mu * mu) / (mu * mu);
    if (ggx) return (std::sqrt(1 + t2) - 1) / 2;
    const double a = 1 / std::sqrt(t2);
    return (std::erf(a) - 1) / 2 + std::exp(-a * a) / (2 * a * std::sqrt(M_PI));
  };
  auto D = [&](double cosH) {
    const double c2 = cosH * cosH, t2 = (1 - c2) / c2;
    return ggx ? 1 / (M_PI * c2 * c2 * (1 + t2) * (1 + t2)) : std::exp(-t2) / (M_PI * c2 * c2);
  };
  const double sinO = std::sqrt(1 - muO * muO);
  // wi = (sin cos phi, sin sin phi, mu), d omega = d mu d phi; symmetric in phi.
  const int n = 1500;
  double integral = 0;
  for (int i = 0; i < n; ++i) {
    const double mu = (i + 0.5) / n, sinI = std::sqrt(1 - mu * mu), g1 = 1 / (1 + lambda(mu));
    for (int j = 0; j < n; ++j) {
      const double phi = M_PI * (j + 0.5) / n;
      const double hx = sinI * std::cos(phi) + sinO, hy = sinI * std::sin(phi), hz = mu + muO;
      integral += D(hz / std::sqrt(hx * hx + hy * hy + hz * hz)) * g1;
    }
  }
  integral *= 2 * M_PI / (double(n) * n);
  return integral / (1 + lambda(muO)) / (4 * muO);
}

TEST(ClosedForm, MirrorsOfRoughnessOneReflectTheirDirectionalAlbedo) {
  for (double degrees : {0.0, 60.0}) {
    const double theta = degrees * M_PI / 180, mu = std::cos(theta);
    const double ggx = 2 * (1 - std::log(2.0)) / (1 + mu);
    ASSERT_NEAR(roughnessOneAlbedo(true, mu), ggx, 1e-6 * ggx) << "the quadrature at " << degrees;
    for (const char* dist : {"ggx", "beckmann"}) {
      const std::string xml =
          R"(<scene version="3.0.0"><integrator type="path"/>
<sensor type="perspective"><float name="fov" value="1"/>
<transform name="to_world"><lookat origin="0,)" +
          num(-std::sin(theta)) + "," + num(mu) + R"(" target="0,0,0" up="1,0,0"/></transform>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
<rfilter type="box"/></film></sensor>
<shape type="rectangle"><transform name="to_world"><scale value="1000"/></transform>
<bsdf type="roughconductor"><string name="material" value="none"/>
<string name="distribution" value=")" +
          dist + R"("/><float name="alpha" value="1"/></bsdf></shape>
<emitter type="constant"><rgb name="radiance" value="1"/></emitter></scene>)";
      auto scene = sceneFromString(xml);
      const double answer = std::string(dist) == "ggx" ? ggx : roughnessOneAlbedo(false, mu);
      const std::string what = std::string(dist) + " alpha 1 at " + num(degrees) + " degrees";
      for (const char* integrator : {"path", "bdpt"})
        expectAnswer(renderScene(*scene, integrator, 2048, 0, 5), answer,
                     std::string(integrator) + ", " + what);
      for (const char* sampler : {"stratified", "lhs", "sobol"})
        expectAnswer(renderScene(*scene, "path", 512, 0, 5, sampler), answer,
                     std::string("path with ") + sampler + ", " + what);
    }
  }
}

// Zero-area triangles (a repeated vertex, three collinear vertices, a
// sliver 1e-30 wide, one vertex thrice) in an emitting closed mesh: in the
// furnace a surface that emits 0.5 with albedo 0.5 is invisible (L = 0.5 +
// 0.5 * 1), so the answer stays 1 exactly as long as light sampling never
// picks a degenerate triangle (its pdf would be infinite) and the real ones
// are sampled by their true areas.
TEST(ClosedForm, DegenerateTrianglesInAnEmitterChangeNothing) {
  const std::filesystem::path dir =
      std::filesystem::path(testing::TempDir()) / "kiln_degenerate_emitter";
  std::filesystem::create_directories(dir);
  // A tetrahedron wound outward (its emission and its one-sided diffuse
  // face out; its inside is never seen), then the degenerate triangles.
  std::ofstream(dir / "mesh.obj")
      << "v 0.2 0.2 0.2\nv 1.0 0.3 0.3\nv 0.4 1.0 0.4\nv 0.4 0.4 1.0\n"
         "v 0.5 0.5 0.5\nv 0.7 0.7 0.7\nv 0.9 0.9 0.9\nv 0.3 0.3 0.8\nv 0.3 0.3 0.8\n"
         "v 0.1 0.1 0.1\nv 0.9 0.1 0.1\nv 0.5 0.1 0.10000000000000000000000000000001\n"
         "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf 5 6 7\nf 8 9 1\nf 10 11 12\nf 3 3 3\n";
  const std::string inner = R"(<shape type="obj"><string name="filename" value="mesh.obj"/>
<bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
<emitter type="area"><rgb name="radiance" value="0.5"/></emitter></shape>)";
  auto scene = Scene::fromString(insideSphereWith(inner, 0.5, -1), dir.string());
  for (const char* integrator : {"path", "bdpt"})
    expectAnswer(renderScene(*scene, integrator, 256, 0, 7), 1.0,
                 std::string(integrator) + ", emitter with degenerate triangles");
}

// The Metropolis integrators on the emitting sphere at depth 12 (every
// pixel Le (1 - 0.5^12) / (1 - 0.5)), far from the origin, at small and
// large scales and radiances. Their samples are correlated, so the test is
// not on the pixels' variance estimates: a Metropolis image's mean is the
// normalisation b its passes were scaled by (without the pilot's importance),
// estimated from independent bootstrap and large-step samples with its own
// standard error, and that b is
// z-tested (4 standard errors, as the corpus) against the answer; the image
// mean must equal b up to the splats' float rounding.
TEST(ClosedForm, MetropolisNormalisesToTheAnswerEverywhere) {
  struct Case {
    double offset, scale, Le;
  };
  const Case cases[] = {{0, 1, 0.5}, {1e5, 1, 0.5}, {0, 1e-4, 0.5}, {0, 1e4, 0.5}, {0, 1, 5e8}};
  const std::string depth =
      R"(<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="12"/></integrator>)";
  for (const char* name : {"pssmlt", "mmlt"})
    for (const Case& c : cases) {
      std::string xml = insideSphere(c.offset, c.scale, c.Le);
      xml.replace(0, std::string(R"(<scene version="3.0.0">)").size(), depth);
      auto scene = sceneFromString(xml);
      auto integrator = createIntegrator(name, scene->integratorNode());
      // Without the pilot's importance, whose b is the mean of L w instead.
      dynamic_cast<MetropolisIntegrator&>(*integrator).pilotSpp = 0;
      auto sampler = createSampler("independent", 5, 1);
      Film f(scene->width(), scene->height());
      RenderOptions opt;
      opt.spp = 256;
      const RenderStats st = renderFilm(*scene, *integrator, *sampler, f, opt);
      const double answer = 2 * c.Le * (1 - std::pow(0.5, 12));
      const std::string what = std::string(name) + ", offset " + num(c.offset) + ", scale " +
                               num(c.scale) + ", Le " + num(c.Le);
      std::printf("%-48s b %.6g +- %.2g (answer %.6g), image %.6g\n", what.c_str(),
                  st.mltNormalisation, st.mltNormalisationError, answer, imageMean(f).mean);
      ASSERT_EQ(f.rejectedSamples(), 0u) << what;
      EXPECT_NEAR(st.mltNormalisation, answer,
                  4 * st.mltNormalisationError + 1e-5 * answer + kFilmResolution)
          << what;
      EXPECT_NEAR(imageMean(f).mean, st.mltPassNormalisation, 1e-4 * st.mltPassNormalisation)
          << what;
    }
}

// A closed icosphere (radius 2, 320 flat faces) around the camera, emitting
// 0.5 on its front and diffuse (albedo 0.5, one-sided) there: written with
// its faces wound `inward` or not, each face's own normal given as `vn`
// pointing in or out (or none), and flip_normals. The front is where the
// authored normals point, else where the winding says, flip_normals turning
// either: seen from inside, a front facing inward gives every pixel
// 0.5 / (1 - 0.5) = 1; one facing outward is black from inside (the
// emitter and Mitsuba's diffuse are one-sided).
std::string icosphereObj(bool inwardWinding, int normals /* 0 none, 1 out, -1 in */) {
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<int, 3>> f;
  const double t = (1 + std::sqrt(5.0)) / 2;
  for (const auto& p : std::vector<std::array<double, 3>>{{-1, t, 0},
                                                          {1, t, 0},
                                                          {-1, -t, 0},
                                                          {1, -t, 0},
                                                          {0, -1, t},
                                                          {0, 1, t},
                                                          {0, -1, -t},
                                                          {0, 1, -t},
                                                          {t, 0, -1},
                                                          {t, 0, 1},
                                                          {-t, 0, -1},
                                                          {-t, 0, 1}})
    v.push_back(p);
  f = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
       {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
       {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int level = 0; level < 2; ++level) {
    std::vector<std::array<int, 3>> next;
    auto mid = [&](int a, int b) {
      v.push_back({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2});
      return int(v.size()) - 1;
    };
    for (const auto& tri : f) {
      const int a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.insert(next.end(), {{tri[0], a, c}, {tri[1], b, a}, {tri[2], c, b}, {a, b, c}});
    }
    f = next;
  }
  std::string obj;
  for (auto& p : v) {  // onto the sphere of radius 2
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / 2;
    for (double& x : p) x /= l;
    obj += "v " + num(p[0]) + " " + num(p[1]) + " " + num(p[2]) + "\n";
  }
  for (size_t k = 0; k < f.size(); ++k) {
    const auto &a = v[size_t(f[k][0])], &b = v[size_t(f[k][1])], &c = v[size_t(f[k][2])];
    // The face's own normal, outward (the icosahedron's faces are wound outward).
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                 e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                   e1[0] * e2[1] - e1[1] * e2[0]};
    const double nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) * (normals < 0 ? -1 : 1);
    if (normals != 0)
      obj += "vn " + num(n[0] / nl) + " " + num(n[1] / nl) + " " + num(n[2] / nl) + "\n";
    int i0 = f[k][0] + 1, i1 = f[k][1] + 1, i2 = f[k][2] + 1;
    if (inwardWinding) std::swap(i1, i2);
    const std::string vn = normals != 0 ? "//" + std::to_string(k + 1) : "";
    obj += "f " + std::to_string(i0) + vn + " " + std::to_string(i1) + vn + " " +
           std::to_string(i2) + vn + "\n";
  }
  return obj;
}

TEST(ClosedForm, AMeshEmitsAndReflectsOnTheSideItsNormalsDefine) {
  struct Case {
    bool inwardWinding;
    int normals;
    bool flip;
    double answer;
    std::string what;
  };
  const Case cases[] = {{false, 0, true, 1, "outward winding, flip_normals"},
                        {true, 0, false, 1, "inward winding"},
                        {false, 0, false, 0, "outward winding (front outside)"},
                        {false, -1, false, 1, "outward winding, normals inward"},
                        {true, 1, true, 1, "inward winding, normals outward, flip_normals"},
                        {true, 1, false, 0, "inward winding, normals outward (front outside)"}};
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "kiln_icosphere";
  std::filesystem::create_directories(dir);
  for (const Case& c : cases) {
    const std::string obj = (dir / "sphere.obj").string();
    std::ofstream(obj) << icosphereObj(c.inwardWinding, c.normals);
    std::string xml = insideSphere(0, 1, 0.5);
    const size_t from = xml.find("<shape"), to = xml.find("</shape>") + 8;
    xml.replace(from, to - from,
                R"(<shape type="obj"><string name="filename" value=")" + obj +
                    R"("/><boolean name="flip_normals" value=")" + (c.flip ? "true" : "false") +
                    R"("/><bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
<emitter type="area"><rgb name="radiance" value="0.5"/></emitter></shape>)");
    auto scene = sceneFromString(xml);
    for (const char* integrator : {"bsdf", "nee", "path", "bdpt"})
      expectAnswer(renderScene(*scene, integrator, 64, 0, 3), c.answer,
                   std::string(integrator) + ", " + c.what);
  }
}

}  // namespace
}  // namespace kiln::test
