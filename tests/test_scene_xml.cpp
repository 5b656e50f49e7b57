// The Mitsuba 3 XML subset: parameters, references, transforms, and the errors
// that name the file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "render/bsdfs/bsdf.h"
#include "render/core/error.h"
#include "render/lights/area.h"
#include "render/scene/scene_sources.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

const std::string kSensor = R"(<sensor type="perspective"><film type="hdrfilm">
  <integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>)";

// Expects loading to throw a kiln::Error whose message contains every part.
void expectError(const std::string& xml, std::initializer_list<std::string> parts,
                 const SceneOverrides& ov = {}) {
  try {
    auto s = Scene::fromString(xml, ".", ov);
    ADD_FAILURE() << "no error for:\n" << xml;
  } catch (const Error& e) {
    for (const std::string& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "message \"" << e.what() << "\" lacks \"" << p << "\"";
  }
}

TEST(SceneXml, DefaultsAndOverrides) {
  const std::string xml = R"(<scene version="3.0.0">
  <default name="w" value="16"/><default name="h" value="8"/>
  <sensor type="perspective"><film type="hdrfilm">
    <integer name="width" value="$w"/><integer name="height" value="$h"/></film></sensor>
</scene>)";
  auto a = Scene::fromString(xml, ".");
  EXPECT_EQ(a->width(), 16);
  EXPECT_EQ(a->height(), 8);
  SceneOverrides ov;
  ov.defines = {{"w", "5"}};
  auto b = Scene::fromString(xml, ".", ov);
  EXPECT_EQ(b->width(), 5);
  ov.defines = {{"typo", "5"}};
  expectError(xml, {"-D typo=5", "not used"}, ov);
}

TEST(SceneXml, MissingParameterNamesTheFix) {
  expectError(R"(<scene version="3.0.0">
<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="$res"/></film></sensor>
</scene>)",
              {"<string>:2:", "$res", "-D res="});
}

// A named conductor that Mitsuba does not have is refused with the names it
// has; a material and eta/k together are refused, as Mitsuba refuses them.
TEST(SceneXml, ConductorPresetsAreCheckedByName) {
  auto withBsdf = [](const std::string& bsdf) {
    return "<scene version=\"3.0.0\">" + kSensor + "<shape type=\"sphere\">" + bsdf +
           "</shape></scene>";
  };
  expectError(withBsdf(R"(<bsdf type="conductor"><string name="material" value="Gold"/></bsdf>)"),
              {"unknown conductor material \"Gold\"", "Au", "Ag", "Cu_palik", "W"});
  expectError(withBsdf(R"(<bsdf type="roughconductor"><string name="material" value="Au"/>
<rgb name="eta" value="1"/></bsdf>)"),
              {"material=\"Au\"", "not both"});
  EXPECT_NO_THROW(Scene::fromString(
      withBsdf(R"(<bsdf type="roughconductor"><string name="material" value="Cu_palik"/></bsdf>)"),
      "."));
}

TEST(SceneXml, TransformsComposeInOrder) {
  const std::string xml = R"(<scene version="3.0.0">
  <shape type="rectangle" id="r">
    <transform name="to_world"><translate x="1"/><scale value="2"/><rotate z="1" angle="90"/></transform>
  </shape>
</scene>)";
  SceneDescription d = parseSceneString(xml, "t.xml", ".", {});
  const Transform t = d.root->children[0]->getTransform("to_world");
  // (1,0,0) -> translate (2,0,0) -> scale (4,0,0) -> rotate 90 about z (0,4,0).
  const Vec3 p = t.point(Vec3(1, 0, 0));
  EXPECT_NEAR(p.x, 0, 1e-6);
  EXPECT_NEAR(p.y, 4, 1e-6);
  EXPECT_NEAR(p.z, 0, 1e-6);
  const Vec3 back = Transform(t).point(Vec3(0));
  EXPECT_NEAR(back.y, 2, 1e-6);
}

// Without a fov, Mitsuba's perspective camera takes focal_length (50mm by
// default) in 35 mm film units: the diagonal fov of a 36 x 24 mm frame, laid
// on the image's own diagonal. So a square image sees 2 atan(tan(23.4 deg) /
// sqrt 2) = 34.0 degrees across, a 3:2 one 39.6 (Mitsuba 3's own test scenes
// are framed so: their references match only with this).
TEST(SceneXml, WithoutAFovTheCameraIsMitsubasFiftyMillimetreLens) {
  auto halfAngleAcross = [](int w, int h, const std::string& lens) {
    const std::string xml = "<scene version=\"3.0.0\"><sensor type=\"perspective\">" + lens +
                            "<film type=\"hdrfilm\"><integer name=\"width\" value=\"" +
                            std::to_string(w) + "\"/><integer name=\"height\" value=\"" +
                            std::to_string(h) + "\"/></film></sensor></scene>";
    auto scene = Scene::fromString(xml, ".");
    const Ray left = scene->camera().generateRay(0.0f, 0.5f * float(h));
    const Ray centre = scene->camera().generateRay(0.5f * float(w), 0.5f * float(h));
    return std::acos(dot(normalize(left.d), normalize(centre.d))) * 180 / kPi;
  };
  const double diagonal = std::atan(std::sqrt(36.0 * 36 + 24 * 24) / 100);  // half, 50mm
  EXPECT_NEAR(halfAngleAcross(48, 48, ""),
              std::atan(std::tan(diagonal) / std::sqrt(2.0)) * 180 / kPi, 1e-3);
  EXPECT_NEAR(halfAngleAcross(48, 48, ""), 17.0, 0.05);
  EXPECT_NEAR(halfAngleAcross(60, 40, ""),
              std::atan(std::tan(diagonal) * 1.5 / std::sqrt(1.5 * 1.5 + 1)) * 180 / kPi, 1e-3);
  EXPECT_NEAR(halfAngleAcross(48, 48, R"(<string name="focal_length" value="35mm"/>)"),
              std::atan(std::sqrt(36.0 * 36 + 24 * 24) / 70 / std::sqrt(2.0)) * 180 / kPi, 1e-3);
  EXPECT_NEAR(halfAngleAcross(48, 48, R"(<float name="fov" value="40"/>)"), 20.0, 1e-3);
  expectError(R"(<scene version="3.0.0"><sensor type="perspective"><float name="fov" value="40"/>
<string name="focal_length" value="35mm"/></sensor></scene>)",
              {"either fov or focal_length"});
  expectError(R"(<scene version="3.0.0"><sensor type="perspective">
<string name="focal_length" value="wide"/></sensor></scene>)",
              {"focal_length must be a positive length"});
}

TEST(SceneXml, LookAtMatchesMitsuba) {
  auto t = Transform::lookAt(Vec3(0, 0, 5), Vec3(0, 0, 0), Vec3(0, 1, 0));
  ASSERT_TRUE(t);
  const Vec3 dir = t->vector(Vec3(0, 0, 1)), left = t->vector(Vec3(1, 0, 0));
  EXPECT_NEAR(dir.z, -1, 1e-6);
  EXPECT_NEAR(left.x, -1, 1e-6);  // +x is the camera's left: world -x here
}

TEST(SceneXml, ValuesParseInEveryForm) {
  const std::string xml = R"(<scene version="3.0.0">
  <bsdf type="diffuse" id="a"><rgb name="reflectance" value="0.1, 0.2 0.3"/></bsdf>
  <shape type="sphere"><point name="center" value="1 2 3"/><float name="radius" value="+0.5"/>
    <ref id="a"/></shape>
</scene>)";
  SceneDescription d = parseSceneString(xml, "t.xml", ".", {});
  const Color c = d.root->children[0]->getRGB("reflectance", Color(0));
  EXPECT_FLOAT_EQ(c.y, 0.2f);
  EXPECT_FLOAT_EQ(c.z, 0.3f);
  const auto& sphere = d.root->children[1];
  EXPECT_FLOAT_EQ(sphere->getPoint("center", Vec3(0)).z, 3);
  EXPECT_EQ(sphere->children[0].get(), d.root->children[0].get());
}

// As Mitsuba reads its own Cornell box: a <ref> may come before the object
// it names, a top-level area light or texture that a <ref> names belongs to
// the objects that refer to it, and <ref name="..."> gives the object the
// parameter it fills there. A ref to nothing and a ref cycle are refused.
TEST(SceneXml, RefsResolveAcrossTheSceneAndNameTheirParameter) {
  const std::string sensor = R"(<sensor type="perspective"><float name="fov" value="30"/>
<float name="focus_distance" value="3"/>
<transform name="to_world"><lookat origin="0,0,3" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>)";
  const std::string later = "<scene version=\"3.0.0\">" + sensor + R"(
<shape type="rectangle"><ref name="bsdf" id="white"/><ref id="light"/></shape>
<bsdf type="diffuse" id="white"><ref name="reflectance" id="tex"/></bsdf>
<texture type="checkerboard" id="tex"><rgb name="color0" value="0.2"/></texture>
<emitter type="area" id="light"><rgb name="radiance" value="2"/></emitter></scene>)";
  const std::string inline_ = "<scene version=\"3.0.0\">" + sensor + R"(
<shape type="rectangle"><bsdf type="diffuse"><texture type="checkerboard" name="reflectance">
<rgb name="color0" value="0.2"/></texture></bsdf>
<emitter type="area"><rgb name="radiance" value="2"/></emitter></shape></scene>)";
  const Film a = renderScene(*sceneFromString(later), "path", 2, 1, 1);
  const Film b = renderScene(*sceneFromString(inline_), "path", 2, 1, 1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      EXPECT_NEAR(a.pixel(x, y).mean[0], 2.0, 1e-6) << x << " " << y;
      for (int k = 0; k < kSampleValues; ++k)
        ASSERT_EQ(a.pixel(x, y).mean[k], b.pixel(x, y).mean[k]) << x << " " << y << " " << k;
    }
  expectError("<scene version=\"3.0.0\">" + kSensor +
                  "\n<shape type=\"rectangle\"><ref id=\"nope\"/></shape></scene>",
              {"<string>:3:", "<ref id=\"nope\">", "names nothing defined in the scene"});
  expectError("<scene version=\"3.0.0\">" + kSensor +
                  "\n<bsdf type=\"twosided\" id=\"loop\"><ref id=\"loop\"/></bsdf></scene>",
              {"<string>:3:", "holds a <ref> to itself"});
  expectError("<scene version=\"3.0.0\">" + kSensor +
                  "\n<emitter type=\"area\" id=\"unused\"><rgb name=\"radiance\" value=\"1\"/>"
                  "</emitter></scene>",
              {"<string>:3:", "belongs inside a <shape>"});
  std::string bad = sensor;
  bad.replace(bad.find("value=\"3\""), 9, "value=\"0\"");
  expectError("<scene version=\"3.0.0\">" + bad + "</scene>", {"focus_distance must be > 0"});
}

TEST(SceneXml, ErrorsNameFileLineAndWhatToDo) {
  expectError("<scene version=\"3.0.0\">\n<shape type=\"rectangle\">\n</scene>",
              {"<string>:3:", "malformed XML"});
  expectError("<scene version=\"3.0.0\">" + kSensor + "\n<shape type=\"teapot\"/>\n</scene>",
              {"<string>:3:", "unknown shape type \"teapot\""});
  expectError(
      "<scene version=\"3.0.0\">" + kSensor +
          "\n<shape type=\"rectangle\">\n<float name=\"sharpness\" value=\"2\"/>\n</shape></scene>",
      {"<string>:4:", "\"sharpness\"", "not supported"});
  expectError("<scene version=\"3.0.0\">" + kSensor +
                  "\n<shape type=\"rectangle\"><ref id=\"nope\"/></shape></scene>",
              {"<string>:3:", "<ref id=\"nope\">"});
  expectError("<scene version=\"3.0.0\">" + kSensor +
                  "\n<shape type=\"rectangle\"><transform name=\"to_world\">\n"
                  "<matrix value=\"1 0 0 0 0 1 0 0 0 0 0 0 0 0 0 1\"/></transform></shape></scene>",
              {"<string>:4:", "singular"});
  expectError(
      "<scene version=\"3.0.0\">" + kSensor +
          "\n<shape type=\"sphere\">\n<float name=\"radius\" value=\"nan\"/></shape></scene>",
      {"<string>:4:", "not a finite number"});
  expectError(
      "<scene version=\"3.0.0\">" + kSensor +
          "\n<shape type=\"sphere\">\n<float name=\"radius\" value=\"1.5x\"/></shape></scene>",
      {"<string>:4:", "not a number"});
  expectError(
      "<scene version=\"3.0.0\">\n<sensor type=\"perspective\"><film type=\"hdrfilm\">\n"
      "<integer name=\"width\" value=\"0\"/></film></sensor></scene>",
      {"resolution", "out of range"});
  expectError(
      "<scene version=\"3.0.0\">\n<sensor type=\"perspective\"><film type=\"hdrfilm\">\n"
      "<integer name=\"width\" value=\"100000\"/></film></sensor></scene>",
      {"out of range"});
  expectError(
      "<scene version=\"3.0.0\">" + kSensor +
          "\n<shape type=\"obj\"><string name=\"filename\" value=\"missing.obj\"/></shape></scene>",
      {"<string>:3:", "missing.obj", "not found"});
}

// The unknown integrator is only found when the integrator is built.
TEST(SceneXml, UnknownIntegratorIsAnError) {
  auto s = Scene::fromString(
      "<scene version=\"3.0.0\">" + kSensor + "\n<integrator type=\"photon\"/></scene>", ".");
  EXPECT_THROW(createIntegrator(s->integratorType(), s->integratorNode()), Error);
  auto t = Scene::fromString("<scene version=\"3.0.0\">" + kSensor +
                                 "\n<integrator type=\"path\"><integer name=\"max_depth\" "
                                 "value=\"0\"/></integrator></scene>",
                             ".");
  EXPECT_THROW(createIntegrator(t->integratorType(), t->integratorNode()), Error);
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

// Mitsuba's checkerboard, nested as a BSDF's reflectance, with to_uv.
TEST(SceneXml, CheckerboardTextureAsReflectance) {
  const std::string xml = R"(<scene version="3.0.0">
  <bsdf type="diffuse" id="c">
    <texture type="checkerboard" name="reflectance">
      <rgb name="color0" value="0.9"/><rgb name="color1" value="0.1"/>
      <transform name="to_uv"><scale value="2"/></transform>
    </texture>
  </bsdf>
</scene>)";
  SceneDescription d = parseSceneString(xml, "t.xml", ".", {});
  auto bsdf = createBSDF(*d.root->children[0]);
  const Vec3 up(0, 0, 1);
  // uv (0.3, 0.3) -> (0.6, 0.6): both halves agree -> color0; (0.3, 0.1) -> (0.6, 0.2): color1.
  EXPECT_NEAR(bsdf->albedo(up, {0.3f, 0.3f}).x, 0.9f, 1e-6);
  EXPECT_NEAR(bsdf->albedo(up, {0.3f, 0.1f}).x, 0.1f, 1e-6);
  EXPECT_NEAR(bsdf->albedo(up, {0.1f, 0.1f}).x, 0.9f, 1e-6);
  EXPECT_NEAR(bsdf->eval(up, up, {0.3f, 0.1f}).x, 0.1f / kPi, 1e-6);
  expectError(
      R"(<scene version="3.0.0"><bsdf type="diffuse"><texture type="noise" name="reflectance"/></bsdf></scene>)",
      {"unknown texture type \"noise\""});
  expectError(
      R"(<scene version="3.0.0"><bsdf type="diffuse"><rgb name="reflectance" value="1.5"/></bsdf></scene>)",
      {"reflectance must lie in [0, 1]"});
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

// A fresh folder under the test temp dir holding `files` (path -> text).
std::string writeTree(const std::string& name, const std::map<std::string, std::string>& files) {
  const fs::path root = fs::path(testing::TempDir()) / name;
  fs::remove_all(root);
  for (const auto& [rel, text] : files) {
    fs::create_directories((root / rel).parent_path());
    std::ofstream(root / rel) << text;
  }
  return root.string();
}

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// <include> merges the included scene's children where it stands: their ids
// are visible to what follows, their relative file names start at their own
// folder, -D parameters reach into them; <path> puts a folder first on the
// search path of every later file name.
TEST(SceneXml, IncludeAndPathResolveAsMitsubaDoes) {
  const std::string root = writeTree(
      "include_tree",
      {{"parts/materials.xml",
        R"(<scene version="3.0.0"><bsdf type="diffuse" id="grey"><rgb name="reflectance" value="$albedo"/></bsdf>
<shape type="obj"><string name="filename" value="mesh/own.obj"/><ref id="grey"/></shape></scene>)"},
       {"parts/mesh/own.obj", kTriangle},
       {"library/far.obj", kTriangle},
       {"scene.xml", R"(<scene version="3.0.0"><default name="albedo" value="0.25"/>
<path value="library"/>
)" + kSensor + R"(
<include filename="parts/materials.xml"/>
<shape type="obj"><string name="filename" value="far.obj"/><ref id="grey"/></shape>
</scene>)"}});
  SceneOverrides ov;
  ov.defines = {{"albedo", "0.5"}};
  auto s = Scene::load(root + "/scene.xml", ov);
  ASSERT_EQ(s->shapes().size(), 2u);
  for (const auto& shape : s->shapes()) EXPECT_NEAR(shape->bsdf->albedo({0, 0, 1}).x, 0.5f, 1e-6f);
  // The included file is one of the scene's sources: changing it changes
  // the scene's identity (what caches and checkpoints are checked against).
  const auto before = sourcesHash(sceneSources(root + "/scene.xml", ov.defines));
  std::ofstream(root + "/parts/materials.xml", std::ios::app) << "\n";
  EXPECT_NE(sourcesHash(sceneSources(root + "/scene.xml", ov.defines)), before);
}

TEST(SceneXml, MissingIncludesAndFilesNameTheSearchPath) {
  const std::string root = writeTree(
      "include_errors",
      {{"lib/.keep", ""},
       {"missing.xml", "<scene version=\"3.0.0\">\n<path value=\"lib\"/>\n" + kSensor +
                           "\n<include filename=\"nope.xml\"/></scene>"},
       {"missing-mesh.xml",
        "<scene version=\"3.0.0\">\n<path value=\"lib\"/>\n" + kSensor +
            "\n<shape type=\"obj\"><string name=\"filename\" value=\"gone.obj\"/></shape></scene>"},
       {"bad-path.xml",
        "<scene version=\"3.0.0\">\n<path value=\"nowhere\"/>" + kSensor + "</scene>"},
       {"self.xml", "<scene version=\"3.0.0\">\n<include filename=\"self.xml\"/></scene>"}});
  auto expectLoadError = [&](const std::string& file, std::initializer_list<std::string> parts) {
    try {
      Scene::load(root + "/" + file, {});
      ADD_FAILURE() << file << " loaded";
    } catch (const Error& e) {
      for (const std::string& p : parts)
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  };
  expectLoadError("missing.xml",
                  {"missing.xml:5:", "included file nope.xml not found", root + "/lib", root});
  expectLoadError("missing-mesh.xml",
                  {"missing-mesh.xml:5:", "mesh file gone.obj not found", root + "/lib"});
  expectLoadError("bad-path.xml", {"bad-path.xml:2:", "<path>", "nowhere", "not found"});
  expectLoadError("self.xml", {"self.xml:2:", "nest deeper than 16"});
}

// A uniform <spectrum> is its value in every channel of a reflectance and,
// for emitted radiance, the value times the sRGB of XYZ (1, 1, 1), as
// Mitsuba 3's RGB variants read it; wavelength lists are a clear error.
TEST(SceneXml, UniformSpectraReadAsMitsubasRGBVariants) {
  auto s = Scene::fromString(R"(<scene version="3.0.0">)" + kSensor + R"(
<shape type="rectangle"><bsdf type="diffuse"><spectrum name="reflectance" value="0.4"/></bsdf>
<emitter type="area"><spectrum name="radiance" value="2"/></emitter></shape></scene>)",
                             ".");
  const auto& shape = *s->shapes().at(0);
  const Color a = shape.bsdf->albedo({0, 0, 1});
  EXPECT_EQ(a.x, 0.4f);
  EXPECT_EQ(a.z, 0.4f);
  const Color L = shape.areaLight->radiance();
  EXPECT_NEAR(L.x, 2 * 1.204794, 1e-5);
  EXPECT_NEAR(L.y, 2 * 0.948291, 1e-5);
  EXPECT_NEAR(L.z, 2 * 0.908916, 1e-5);
}

// Wavelength:value spectra, as Mitsuba 3's RGB variants convert them: the
// piecewise-linear spectrum against the CIE 1931 observer (Debian's
// colord-data tables), under D65 for surfaces. A flat reflectance is grey
// (sRGB's white is D65: the matrix's rounding leaves 1e-3), a flat emission
// the sRGB of equal energy (XYZ nearly (1, 1, 1)), a band spectrum has its
// hue; malformed lists name the line.
TEST(SceneXml, WavelengthSpectraReadAsMitsubasRGBVariants) {
  auto load = [](const std::string& reflectance, const std::string& radiance) {
    return Scene::fromString(R"(<scene version="3.0.0">)" + kSensor + R"(
<shape type="rectangle"><bsdf type="diffuse"><spectrum name="reflectance" value=")" +
                                 reflectance + R"("/></bsdf>
<emitter type="area"><spectrum name="radiance" value=")" +
                                 radiance + R"("/></emitter></shape></scene>)",
                             ".");
  };
  auto s = load("360:0.5, 830:0.5", "360:2, 600:2, 830:2");
  const Color a = s->shapes().at(0)->bsdf->albedo({0, 0, 1});
  const Color L = s->shapes().at(0)->areaLight->radiance();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], 0.5, 1e-3) << k;
  const Color equalEnergy(1.204794f, 0.948291f, 0.908916f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(L[k], 2 * equalEnergy[k], 2 * 5e-3) << k;
  std::printf("flat 0.5 reflectance -> %.5f %.5f %.5f; flat 2 emission -> %.5f %.5f %.5f\n", a.x,
              a.y, a.z, L.x, L.y, L.z);
  // Bands: red 600-700 nm, green 500-580 nm (written with spaces after ':').
  auto red = load("590:0, 600:0.9, 700:0.9, 710:0", "500:0, 510: 5, 570: 5, 580:0");
  const Color r = red->shapes().at(0)->bsdf->albedo({0, 0, 1});
  const Color g = red->shapes().at(0)->areaLight->radiance();
  EXPECT_GT(r.x, 4 * r.y);
  EXPECT_GT(r.x, 4 * r.z);
  EXPECT_LE(r.x, 1.0f);
  EXPECT_GT(g.y, 2 * g.x);
  EXPECT_GT(g.y, 4 * g.z);
  const std::string head = R"(<scene version="3.0.0">)" + kSensor + R"(
<shape type="rectangle"><bsdf type="diffuse"><spectrum name="reflectance" value=")";
  const std::string tail = R"("/></bsdf></shape></scene>)";
  expectError(head + "500:0.1, 400:0.2" + tail, {"<string>:3:", "wavelengths must increase"});
  expectError(head + "400:0.1, 500:-0.2" + tail, {"must not be negative"});
  expectError(head + "400:0.1" + tail, {"at least two pairs"});
  expectError(head + "900:0.1, 950:0.2" + tail, {"outside 360-830 nm"});
  expectError(head + "400-0.1, 500:0.2" + tail, {"not a wavelength:value pair"});
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

// Mitsuba's moment wrapper renders its nested integrator; Mitsuba's direct
// is Kiln's path tracer at max_depth 2, sample for sample.
// Point, spot and directional lights read as Mitsuba's; what they cannot
// mean is an error naming the line.
TEST(SceneXml, DeltaLightsReadAsMitsubaDefinesThem) {
  auto scene = [](const std::string& emitters) {
    return "<scene version=\"3.0.0\">" + kSensor + emitters + "</scene>";
  };
  auto s = Scene::fromString(scene(R"(<emitter type="point"/>
<emitter type="spot"><transform name="to_world"><lookat origin="0,0,1" target="0,0,0" up="0,1,0"/></transform></emitter>
<emitter type="directional"><vector name="direction" x="0" y="1" z="0"/></emitter>)"),
                             ".");
  EXPECT_EQ(s->lightCount(), 3u);
  EXPECT_TRUE(s->hasDeltaLights());
  EXPECT_FALSE(s->hasEnvironment());
  expectError(scene(R"(<emitter type="point"><point name="position" x="1" y="0" z="0"/>
<transform name="to_world"><translate x="1"/></transform></emitter>)"),
              {":2: <emitter type=\"point\">", "position or its to_world, not both"});
  expectError(scene(R"(<emitter type="spot"><float name="cutoff_angle" value="190"/></emitter>)"),
              {"cutoff_angle must lie strictly between 0 and 180"});
  expectError(scene(R"(<emitter type="spot"><float name="beam_width" value="30"/></emitter>)"),
              {"beam_width must lie in (0, cutoff_angle]"});
  expectError(scene(R"(<emitter type="spot"><point name="position" x="1" y="0" z="0"/></emitter>)"),
              {"position"});
  expectError(
      scene(
          R"(<emitter type="directional"><vector name="direction" x="0" y="0" z="0"/></emitter>)"),
      {"finite, non-zero vector"});
  expectError(scene(R"(<emitter type="point"><rgb name="intensity" value="-1"/></emitter>)"),
              {"intensity must be finite and non-negative"});
  // A spot's projected texture must be a nested texture named "texture".
  expectError(scene(R"(<emitter type="spot"><rgb name="texture" value="0.5"/></emitter>)"),
              {"must be a nested <texture>", "belongs in \"intensity\""});
  expectError(scene(R"(<emitter type="spot"><texture name="tex" type="checkerboard"/></emitter>)"),
              {"takes only a <texture name=\"texture\">"});
  expectError(
      scene(R"(<emitter type="point"><texture name="texture" type="checkerboard"/></emitter>)"),
      {"takes no nested plugins"});
}

// A mask wraps a shape's BSDF once; a masked shape cannot emit.
TEST(SceneXml, MasksThatCannotMeanAnythingAreErrors) {
  auto scene = [](const std::string& shape) {
    return "<scene version=\"3.0.0\">" + kSensor + shape + "</scene>";
  };
  const std::string masked =
      R"(<bsdf type="mask"><float name="opacity" value="0.5"/><bsdf type="diffuse"/></bsdf>)";
  auto s = Scene::fromString(scene("<shape type=\"rectangle\">" + masked + "</shape>"), ".");
  EXPECT_EQ(s->lightCount(), 0u);
  expectError(scene("<shape type=\"rectangle\">" + masked + R"(<emitter type="area"/></shape>)"),
              {"a masked shape cannot emit"});
  expectError(scene(R"(<shape type="rectangle"><bsdf type="mask">)" + masked + "</bsdf></shape>"),
              {"a mask inside a mask"});
  expectError(scene(R"(<shape type="rectangle"><bsdf type="twosided">)" + masked +
                    R"(<bsdf type="diffuse"/></bsdf></shape>)"),
              {"different masks"});
  expectError(
      scene(
          R"(<shape type="rectangle"><bsdf type="mask"><float name="opacity" value="1.5"/><bsdf type="diffuse"/></bsdf></shape>)"),
      {"opacity"});
  expectError(
      scene(
          R"(<shape type="rectangle"><bsdf type="mask"><float name="opacity" value="0.5"/></bsdf></shape>)"),
      {"mask needs exactly one nested <bsdf>"});
}

TEST(SceneXml, MomentAndDirectIntegratorsAsMitsubaDefinesThem) {
  const std::string body = R"(<sensor type="perspective"><float name="fov" value="60"/>
<transform name="to_world"><lookat origin="0,0,3" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
<shape type="rectangle"><bsdf type="diffuse"/></shape>
<shape type="sphere"><point name="center" x="1" y="1" z="1.5"/><float name="radius" value="0.5"/>
<emitter type="area"><rgb name="radiance" value="5"/></emitter></shape></scene>)";
  auto direct = Scene::fromString(R"(<scene version="3.0.0"><integrator type="moment">
<integrator type="direct"><integer name="emitter_samples" value="4"/></integrator></integrator>)" +
                                      body,
                                  ".");
  EXPECT_EQ(direct->integratorType(), "direct");
  auto path = Scene::fromString(
      R"(<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="2"/></integrator>)" +
          body,
      ".");
  const Film a = renderScene(*direct, "direct", 8, 2, 3), b = renderScene(*path, "path", 8, 2, 3);
  double total = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      ASSERT_EQ(a.pixel(x, y).mean[0], b.pixel(x, y).mean[0]) << x << " " << y;
      total += a.pixel(x, y).mean[0];
    }
  EXPECT_GT(total, 0);
  expectError(R"(<scene version="3.0.0"><integrator type="moment"/>)" + body,
              {"moment needs exactly one nested <integrator>"});
}

}  // namespace
}  // namespace kiln::test
