// Stale inputs are refused (issue 24): a scene's identity covers every file
// it reads by content, so a film, cache, checkpoint or shard made before one
// of its meshes changed is not reused, and the message names the mesh.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "render/scene/scene_sources.h"
#include "tests/cli_helpers.h"

namespace kiln::test {
namespace {

const char* kScene = R"(<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="40"/>
<transform name="to_world"><lookat origin="0,0,4" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
</sensor>
<shape type="obj"><string name="filename" value="floor.obj"/></shape>
<shape type="sphere"><point name="center" x="0" y="2" z="2"/><float name="radius" value="0.5"/>
<emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>
</scene>)";

const char* kFloor = "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3\nf 1 3 4\n";
const char* kFloorMoved = "v -2 -2 0.5\nv 2 -2 0.5\nv 2 2 0.5\nv -2 2 0.5\nf 1 2 3\nf 1 3 4\n";

TEST(SceneSources, ListTheSceneAndEveryFileItNames) {
  const std::string dir = testing::TempDir() + "/kiln_sources";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir + "/scene.xml") << kScene;
    std::ofstream(dir + "/floor.obj") << kFloor;
  }
  const auto before = sceneSources(dir + "/scene.xml", {});
  ASSERT_EQ(before.size(), 2u);
  EXPECT_EQ(before[0].name, "scene.xml");
  EXPECT_EQ(before[1].name, "floor.obj");
  EXPECT_EQ(parseManifest(sourcesManifest(before))[1].hash, before[1].hash);
  std::ofstream(dir + "/floor.obj") << kFloorMoved;
  const auto after = sceneSources(dir + "/scene.xml", {});
  EXPECT_EQ(sourcesChanged(before, after), "floor.obj changed");
  EXPECT_NE(sourcesHash(before), sourcesHash(after));
  EXPECT_EQ(sourcesChanged(after, after), "");
}

TEST_F(Cli, AFilmCacheOrShardOfAChangedMeshIsRefusedByName) {
  const std::string scene = write("scene.xml", kScene);
  write("floor.obj", kFloor);
  const std::string film = out("film.exr"), cache = out("c.kic");
  ASSERT_EQ(kiln("render " + scene + " --spp 4 -q -o " + film).code, 0);
  ASSERT_EQ(kiln("cache build " + scene + " -o " + cache).code, 0);
  ASSERT_EQ(kiln("render " + scene + " --spp 4 --shard 0/2 -q -o " + out("s0.exr")).code, 0);
  // Unchanged, everything is reused.
  EXPECT_EQ(
      kiln("render " + scene + " --spp 4 -q --accumulate " + film + " -o " + out("a.exr")).code, 0);
  EXPECT_EQ(
      kiln("render " + scene + " --integrator ic --cache " + cache + " -q -o " + out("ic.exr"))
          .code,
      0);
  write("floor.obj", kFloorMoved);
  ASSERT_EQ(kiln("render " + scene + " --spp 4 --shard 1/2 -q -o " + out("s1.exr")).code, 0);
  const CliResult acc =
      kiln("render " + scene + " --spp 4 -q --accumulate " + film + " -o " + out("b.exr"));
  EXPECT_NE(acc.code, 0);
  EXPECT_NE(acc.output.find("film.exr: was rendered from other contents of the scene: floor.obj "
                            "changed"),
            std::string::npos)
      << acc.output;
  EXPECT_FALSE(std::filesystem::exists(out("b.exr")));
  const CliResult ic =
      kiln("render " + scene + " --integrator ic --cache " + cache + " -q -o " + out("ic2.exr"));
  EXPECT_NE(ic.code, 0);
  EXPECT_NE(ic.output.find("c.kic: was built for other scene contents (floor.obj changed)"),
            std::string::npos)
      << ic.output;
  const CliResult merged =
      kiln("merge " + out("s0.exr") + " " + out("s1.exr") + " -o " + out("m.exr"));
  EXPECT_NE(merged.code, 0);
  EXPECT_NE(merged.output.find("floor.obj changed"), std::string::npos) << merged.output;
}

}  // namespace
}  // namespace kiln::test
