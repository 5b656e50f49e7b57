// Scale-out: shards of a render's samples, merged by kiln merge, are bitwise
// the single render (uniform ranges, uneven splits, the irradiance cache, an
// adaptive round), and mismatched, overlapping or missing parts are refused.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "render/io/image_io.h"
#include "tests/cli_helpers.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

// Every channel of `a` is in `b` with the same bits, and no other.
void expectBitwiseEqual(const std::string& a, const std::string& b) {
  const Image x = readImage(a), y = readImage(b);
  ASSERT_EQ(x.width, y.width);
  ASSERT_EQ(x.height, y.height);
  ASSERT_EQ(x.channels.size(), y.channels.size()) << a << " vs " << b;
  for (size_t c = 0; c < x.channels.size(); ++c) {
    const int cy = y.channel(x.channels[c]);
    ASSERT_GE(cy, 0) << x.channels[c] << " missing from " << b;
    size_t differ = 0;
    for (int j = 0; j < x.height; ++j)
      for (int i = 0; i < x.width; ++i) {
        const float u = x.at(i, j, int(c)), v = y.at(i, j, cy);
        differ += std::memcmp(&u, &v, sizeof(float)) != 0;
      }
    EXPECT_EQ(differ, 0u) << x.channels[c] << ": " << differ << " pixels differ";
  }
}

// STEM + i + ".exr", built by appending (GCC 12 warns falsely on
// "literal" + std::to_string).
std::string numbered(const std::string& stem, int i) {
  std::string s = stem;
  s += std::to_string(i);
  s += ".exr";
  return s;
}

class Shards : public Cli {
 protected:
  std::string scene = cornell + " -q -D resx=48 -D resy=40";
  void run(const std::string& args) {
    const CliResult r = kiln(args);
    ASSERT_EQ(r.code, 0) << args << "\n" << r.output;
  }
};

TEST_F(Shards, MergedShardsAreBitwiseTheSingleRender) {
  for (const std::string sampler : {"independent", "sobol"}) {
    const std::string opts = scene + " --sampler " + sampler;
    run("render " + opts + " --spp 10 -o " + out("single.exr"));
    std::string parts;
    for (int i : {2, 0, 1}) {  // uneven: 3, 3 and 4 samples
      run("render " + opts + " --spp 10 --shard " + std::to_string(i) + "/3 -o " +
          out(numbered("part", i)));
      parts += ' ';
      parts += out(numbered("part", i));
    }
    run("merge" + parts + " -o " + out("merged.exr"));
    expectBitwiseEqual(out("single.exr"), out("merged.exr"));
    // Explicit ranges, merged with an earlier merge.
    run("render " + opts + " --spp 10 --samples-from 10 --samples-to 13 -o " + out("more.exr"));
    run("render " + opts + " --spp 13 -o " + out("single13.exr"));
    run("merge " + out("more.exr") + " " + out("merged.exr") + " -o " + out("merged13.exr"));
    expectBitwiseEqual(out("single13.exr"), out("merged13.exr"));
  }
}

TEST_F(Shards, ShardsShareOneIrradianceCache) {
  const std::string opts = scene + " --spp 4";
  run("cache build " + opts + " -o " + out("c.kic"));
  run("render " + opts + " --cache " + out("c.kic") + " -o " + out("single.exr"));
  for (int i = 0; i < 2; ++i)
    run("render " + opts + " --cache " + out("c.kic") + " --shard " + std::to_string(i) + "/2 -o " +
        out(numbered("p", i)));
  run("merge " + out("p0.exr") + " " + out("p1.exr") + " -o " + out("merged.exr"));
  expectBitwiseEqual(out("single.exr"), out("merged.exr"));  // the ic.* AOVs too
}

TEST_F(Shards, AnAdaptiveRoundOverShardsIsBitwiseTheStagedRender) {
  const std::string opts = scene + " --spp 4";
  // One machine: a first pass, its sample map, the pass it plans.
  run("render " + opts + " --shard 0/1 -o " + out("s1.exr"));
  run("adapt " + out("s1.exr") + " --budget 8 -o " + out("s1-map.exr"));
  run("render " + opts + " --accumulate " + out("s1.exr") + " --sample-map " + out("s1-map.exr") +
      " -o " + out("s2.exr"));
  // A farm: two shards per round, merged between rounds.
  run("render " + opts + " --shard 0/2 -o " + out("a0.exr"));
  run("render " + opts + " --shard 1/2 -o " + out("a1.exr"));
  run("merge " + out("a0.exr") + " " + out("a1.exr") + " -o " + out("m1.exr"));
  run("adapt " + out("m1.exr") + " --budget 8 -o " + out("m1-map.exr"));
  for (int i = 0; i < 2; ++i)
    run("render " + opts + " --accumulate " + out("m1.exr") + " --sample-map " + out("m1-map.exr") +
        " --shard " + std::to_string(i) + "/2 -o " + out(numbered("b", i)));
  run("merge " + out("m1.exr") + " " + out("b1.exr") + " " + out("b0.exr") + " -o " +
      out("m2.exr"));
  expectBitwiseEqual(out("s2.exr"), out("m2.exr"));
}

TEST_F(Shards, MismatchedOverlappingAndMissingPartsAreRefused) {
  const std::string opts = scene + " --spp 8";
  auto part = [&](const std::string& name, const std::string& args) {
    run("render " + opts + " " + args + " -o " + out(name));
    return out(name);
  };
  const std::string p0 = part("p0.exr", "--shard 0/4"), p1 = part("p1.exr", "--shard 1/4"),
                    p3 = part("p3.exr", "--shard 3/4");
  expectFailure("merge " + p0 + " " + p0, {"given twice"});
  expectFailure("merge " + p0 + " " + p3, {"no film holds samples [2, 6)", "a shard is missing"});
  const std::string wide = part("wide.exr", "--samples-from 1 --samples-to 5");
  expectFailure("merge " + p0 + " " + wide, {"wide.exr holds samples [1, 5)", "overlap"});
  expectFailure("merge " + p0 + " " + part("seed.exr", "--shard 1/4 --seed 9"),
                {"seed.exr: was rendered with seed 9", "merge only shards of one render"});
  expectFailure("merge " + p0 + " " + part("depth.exr", "--shard 1/4 -D max_depth=3"),
                {"depth.exr", "max_depth"});
  run("render " + cornell + " -q -D resx=40 -D resy=40 --spp 8 --shard 1/4 -o " + out("size.exr"));
  expectFailure("merge " + p0 + " " + out("size.exr"),
                {"size.exr", "another resolution", "scene identity"});
  run("render " + opts + " -o " + out("plain.exr"));
  expectFailure("merge " + p0 + " " + out("plain.exr"), {"plain.exr", "has no exact state"});
  // A state from another render of the same name is refused, not used.
  fs::copy_file(p1 + ".kfilm", out("saved.kfilm"));
  part("p1.exr", "--shard 2/4");
  fs::copy_file(out("saved.kfilm"), p1 + ".kfilm", fs::copy_options::overwrite_existing);
  expectFailure("merge " + p0 + " " + p1, {"p1.exr.kfilm: is not the state", "checksums differ"});
  fs::remove(p1 + ".kfilm");
  expectFailure("merge " + p0 + " " + p1, {"p1.exr.kfilm is missing"});
  expectFailure("render " + opts + " --shard 4/4", {"--shard 4/4", "0 to N-1"});
  expectFailure("render " + opts + " --shard 1of4", {"expected I/N"});
  expectFailure("render " + opts + " --samples-from 5 --samples-to 5", {"the range is empty"});
  expectFailure("render " + opts + " --shard 0/2 --adaptive", {"--adaptive"});
}

}  // namespace
}  // namespace kiln::test
