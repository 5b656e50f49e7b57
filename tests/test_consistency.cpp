// Biased but consistent (issue 22): as the samples grow, the default
// filters' output tends to their input, on the whole image and on its
// brightest pixels, and the energy they keep there tends to the input's.
// The scenes are the shared ones with sub-pixel lights (veach-mis) and a
// glossy highlight on dark metal (veach-bidir's spot lamp), each rendered at
// 16 to 1024 spp with one seed, as `kiln bench consistency` does;
// deterministic, so no significance level: the margins are printed. Not covered:
// data/hard-features.xml, where nfor's bright distance still grows from 64
// to 128 spp (docs/bench/consistency-hard-features.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "reconstruct/filters/filter_io.h"
#include "reconstruct/metrics/metrics.h"
#include "reconstruct/metrics/regions.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

TEST(Consistency, DefaultFiltersTendToTheirInputOnLightsAndHighlights) {
  struct Case {
    std::string scene;
    int w, h, depth;
  };
  const std::vector<int> spps = {16, 32, 64, 128, 256, 512, 1024};
  for (const Case& c : {Case{"veach-mis", 128, 72, 2}, Case{"veach-bidir", 64, 64, 6}}) {
    const std::string path = sharedPath("scenes/" + c.scene + "/scene.xml");
    ASSERT_TRUE(std::filesystem::exists(path)) << sharedMissing(path);
    SceneOverrides ov;
    ov.defines = {{"resx", std::to_string(c.w)},
                  {"resy", std::to_string(c.h)},
                  {"max_depth", std::to_string(c.depth)}};
    ov.rfilter = "box";
    auto scene = Scene::load(path, ov);
    std::vector<Image> inputs;
    for (int spp : spps) inputs.push_back(filmToImage(renderScene(*scene, "path", spp, 0, 11), {}));
    const std::vector<unsigned char> bright = regionMasks(rgbOf(inputs.back(), "input")).bright;
    for (const char* f : {"nfor", "auto"}) {
      double lastWhole = INFINITY, lastBright = INFINITY, kept = 0;
      for (size_t i = 0; i < spps.size(); ++i) {
        const RGBImage in = rgbOf(inputs[i], "input");
        const RGBImage out = rgbOf(runFilter(inputs[i], f, {}, "input").color);
        const double whole = relMSE(out, in), br = relMSE(out, in, bright);
        kept = keptEnergy(out, in, bright);
        std::printf("%-12s %-5s %5d spp: distance %.4g, bright %.4g, kept %.4f\n", c.scene.c_str(),
                    f, spps[i], whole, br, kept);
        EXPECT_LT(whole, lastWhole) << c.scene << " " << f << " at " << spps[i] << " spp";
        EXPECT_LT(br, lastBright) << c.scene << " " << f << " at " << spps[i] << " spp";
        lastWhole = whole;
        lastBright = br;
      }
      EXPECT_NEAR(kept, 1.0, 0.01) << c.scene << " " << f << " at 1024 spp";
    }
  }
}

}  // namespace
}  // namespace kiln::test
