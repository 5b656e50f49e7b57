// The plugin tables: every plugin is documented with what it reads, unknown
// names and parameters are errors that name the nearest known one, and
// `kiln list` and the CLI's typo hints read the same tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "reconstruct/filters/filter.h"
#include "render/bsdfs/bsdf.h"
#include "render/core/error.h"
#include "render/core/plugin_table.h"
#include "render/film/rfilter.h"
#include "render/integrators/integrator.h"
#include "render/io/image_io.h"
#include "render/lights/emitter.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"
#include "render/textures/texture.h"
#include "tests/cli_helpers.h"

namespace kiln::test {
namespace {

std::shared_ptr<PluginNode> node(const std::string& tag, const std::string& type) {
  auto n = std::make_shared<PluginNode>();
  n->tag = tag;
  n->type = type;
  n->file = "<test>";
  n->line = 1;
  return n;
}

// Every name the plugin asked its node for is one it documents.
void expectDocumented(const PluginDoc& doc, const PluginNode& n) {
  std::set<std::string> documented;
  for (const ParameterSpec& p : doc.parameters) documented.insert(p.name);
  for (const std::string& asked : n.askedNames())
    EXPECT_TRUE(documented.count(asked))
        << doc.name << " reads \"" << asked << "\" but its table row does not list it";
}

template <class Table>
void expectUniqueAndDescribed(const Table& table) {
  std::set<std::string> names;
  for (const auto& e : table.entries()) {
    EXPECT_TRUE(names.insert(e.doc.name).second) << table.kind() << " " << e.doc.name;
    EXPECT_FALSE(e.doc.summary.empty()) << table.kind() << " " << e.doc.name;
  }
}

TEST(PluginTables, NamesAreUniqueAndEachHasASummary) {
  expectUniqueAndDescribed(integratorTable());
  expectUniqueAndDescribed(samplerTable());
  expectUniqueAndDescribed(bsdfTable());
  expectUniqueAndDescribed(shapeTable());
  expectUniqueAndDescribed(emitterTable());
  expectUniqueAndDescribed(textureTable());
  expectUniqueAndDescribed(pixelFilterTable());
  expectUniqueAndDescribed(filterTable());
}

// README.md's table of the scene subset names every plugin each table has,
// in the row of its kind.
TEST(PluginTables, TheReadmeListsEveryPlugin) {
  std::ifstream in(std::string(KILN_SOURCE_DIR) + "/README.md");
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto row = [&](const std::string& kind) {
    const size_t at = readme.find("\n| " + kind + " | ");
    return at == std::string::npos ? std::string()
                                   : readme.substr(at, readme.find('\n', at + 1) - at);
  };
  auto expectListed = [&](const std::string& kind, const auto& table) {
    const std::string r = row(kind);
    ASSERT_FALSE(r.empty()) << "README.md has no row for " << kind;
    for (const auto& e : table.entries())
      EXPECT_NE(r.find("`" + e.doc.name + "`"), std::string::npos)
          << "README.md's " << kind << " row lacks " << e.doc.name;
  };
  expectListed("shape", shapeTable());
  expectListed("bsdf", bsdfTable());
  expectListed("texture", textureTable());
  expectListed("emitter", emitterTable());
}

TEST(PluginTables, UnknownNamesNameTheNearestKnownOne) {
  auto message = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message([] { createSampler("sobl", 0, 4); }).find("did you mean \"sobol\""),
            std::string::npos);
  EXPECT_NE(message([] { createFilter("nfro"); }).find("did you mean \"nfor\""), std::string::npos);
  EXPECT_NE(message([] { pixelFilterByName("gauss"); }).find("did you mean \"gaussian\""),
            std::string::npos);
  EXPECT_NE(message([] { createBSDF(*node("bsdf", "difuse")); }).find("did you mean \"diffuse\""),
            std::string::npos);
  EXPECT_NE(message([] {
              createIntegrator("bdtp", *node("integrator", "bdtp"));
            }).find("did you mean \"bdpt\""),
            std::string::npos);
  // Nothing close: no guess, but the list.
  const std::string far = message([] { createSampler("halton", 0, 4); });
  EXPECT_EQ(far.find("did you mean"), std::string::npos) << far;
  EXPECT_NE(far.find("Kiln has independent, stratified, lhs, sobol"), std::string::npos) << far;
  EXPECT_EQ(nearestName("strat", samplerNames()), "stratified");
}

TEST(PluginTables, EveryIntegratorDocumentsWhatItReads) {
  for (const auto& e : integratorTable().entries()) {
    auto n = node("integrator", e.doc.name);
    if (e.doc.name == "mmlt") {
      n->props.push_back({});
      n->props.back().name = "max_depth";
      n->props.back().kind = Property::Kind::Integer;
      n->props.back().number = 4;
    }
    createIntegrator(e.doc.name, *n);
    expectDocumented(e.doc, *n);
  }
}

TEST(PluginTables, EveryBSDFShapeTextureAndPixelFilterDocumentsWhatItReads) {
  for (const auto& e : bsdfTable().entries()) {
    auto n = node("bsdf", e.doc.name);
    if (e.doc.name == "twosided" || e.doc.name == "mask")
      n->children.push_back(node("bsdf", "diffuse"));
    if (e.doc.name == "bumpmap" || e.doc.name == "normalmap") {
      n->children.push_back(node("bsdf", "diffuse"));
      n->children.push_back(node("texture", "checkerboard"));
      n->children.back()->name = "normalmap";
    }
    if (e.doc.name == "roughconductor") {
      for (const char* name : {"alpha_u", "alpha_v"}) {
        n->props.push_back({});
        n->props.back().name = name;
        n->props.back().number = 0.2;
      }
    }
    createBSDF(*n);
    expectDocumented(e.doc, *n);
  }
  const std::string dir = testing::TempDir();
  {
    std::ofstream obj(dir + "/tri.obj");
    obj << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::ofstream ply(dir + "/tri.ply");
    ply << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
           "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
           "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  }
  for (const auto& e : shapeTable().entries()) {
    if (!e.create) continue;  // shapegroup and instance: read by the Scene (test_instancing)
    auto n = node("shape", e.doc.name);
    if (e.doc.name == "obj" || e.doc.name == "ply") {
      n->props.push_back({});
      n->props.back().name = "filename";
      n->props.back().kind = Property::Kind::String;
      n->props.back().text = "tri." + e.doc.name;
    }
    ShapeStats stats;
    createShape(*n, dir, stats);
    expectDocumented(e.doc, *n);
  }
  const std::string png = dir + "/texels.png";
  writeRGBPNG(std::vector<float>(12, 0.5f), 2, 2, png);
  for (const auto& e : textureTable().entries()) {
    auto n = node("texture", e.doc.name);
    if (e.doc.name == "bitmap") {
      n->props.push_back({});
      n->props.back().name = "filename";
      n->props.back().kind = Property::Kind::String;
      n->props.back().text = png;
    }
    if (e.doc.name == "rawconstant") {
      n->props.push_back({});
      n->props.back().name = "value";
      n->props.back().number = 0.5;
    }
    createTexture(*n);
    expectDocumented(e.doc, *n);
  }
  for (const auto& e : pixelFilterTable().entries()) {
    auto n = node("rfilter", e.doc.name);
    createPixelFilter(*n);
    expectDocumented(e.doc, *n);
  }
  // Every top-level emitter (envmap reads the texture's PNG).
  for (const auto& e : emitterTable().entries()) {
    if (!e.create) continue;
    auto n = node("emitter", e.doc.name);
    if (e.doc.name == "envmap") {
      n->props.push_back({});
      n->props.back().name = "filename";
      n->props.back().kind = Property::Kind::String;
      n->props.back().text = png;
    }
    createEmitter(*n, EmitterContext{dir, Transform()});
    expectDocumented(e.doc, *n);
  }
}

TEST(PluginTables, AnUnknownParameterNamesTheNearestOneThePluginReads) {
  auto n = node("bsdf", "diffuse");
  n->props.push_back({});
  n->props.back().name = "reflectanse";
  n->props.back().kind = Property::Kind::RGB;
  n->props.back().line = 7;
  try {
    createBSDF(*n);
    FAIL() << "a misspelt parameter was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("<test>:7:"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean \"reflectance\""), std::string::npos) << m;
  }
}

TEST_F(Cli, ListShowsEveryPluginOfAKindWithItsParameters) {
  const CliResult all = kiln("list");
  ASSERT_EQ(all.code, 0) << all.output;
  for (const std::string& n : integratorNames())
    EXPECT_NE(all.output.find(n), std::string::npos) << n;
  const CliResult bsdfs = kiln("list bsdfs");
  ASSERT_EQ(bsdfs.code, 0) << bsdfs.output;
  for (const auto& e : bsdfTable().entries()) {
    EXPECT_NE(bsdfs.output.find(e.doc.name), std::string::npos) << e.doc.name;
    for (const ParameterSpec& p : e.doc.parameters)
      EXPECT_NE(bsdfs.output.find(p.name), std::string::npos) << e.doc.name << " " << p.name;
  }
  const CliResult nfor = kiln("list filters nfor");
  ASSERT_EQ(nfor.code, 0) << nfor.output;
  for (const auto& p : createFilter("nfor")->parameters())
    EXPECT_NE(nfor.output.find(p.name), std::string::npos) << p.name;
  const CliResult bad = kiln("list bsdf");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("did you mean \"bsdfs\""), std::string::npos) << bad.output;
}

TEST_F(Cli, AnUnknownCommandOrOptionNamesTheNearestKnownOne) {
  const CliResult cmd = kiln("rendr " + cornell);
  EXPECT_EQ(cmd.code, 2);
  EXPECT_NE(cmd.output.find("did you mean `kiln render`"), std::string::npos) << cmd.output;
  const CliResult sub = kiln("bench filtrs");
  EXPECT_EQ(sub.code, 2);
  EXPECT_NE(sub.output.find("did you mean `kiln bench filters`"), std::string::npos) << sub.output;
  const CliResult opt = kiln("render " + cornell + " --thread 2 -o " + out("x.exr"));
  EXPECT_EQ(opt.code, 2);
  EXPECT_NE(opt.output.find("did you mean --threads"), std::string::npos) << opt.output;
  EXPECT_FALSE(std::filesystem::exists(out("x.exr")));
}

}  // namespace
}  // namespace kiln::test
