// The shared Cornell box at 64x64 with a box pixel filter, 1024 spp, against
// Bitterli's Tungsten reference box-downsampled from 1024x1024.
//
// The reference used a tent pixel filter, which blurs the light's bright edge
// (measured: 3.9e-4 relMSE at 64^2 against a converged box render, nearly all
// on that edge), so pixels whose 16x16 block lies within 2 reference pixels of
// the light's boundary are masked. Elsewhere each pixel and channel is z-tested
// with the variance of our mean plus the reference's own noise, estimated from
// differences of neighbouring reference pixels inside the block (an
// overestimate where the image has gradients, so conservative). Family-wise
// significance 1e-3 over all unmasked pixel-channels (Sidak).
#include <gtest/gtest.h>

#include <filesystem>

#include "reconstruct/metrics/metrics.h"
#include "render/io/image_io.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

TEST(CornellBox, MatchesTheTungstenReference) {
  const std::string scenePath = sharedPath("scenes/cornell-box/scene.xml");
  const std::string refPath = sharedPath("scenes/cornell-box/TungstenRender.exr");
  ASSERT_TRUE(std::filesystem::exists(scenePath)) << sharedMissing(scenePath);
  SceneOverrides ov;
  ov.defines = {{"resx", "64"}, {"resy", "64"}};
  ov.rfilter = "box";
  auto scene = Scene::load(scenePath, ov);
  Film film = renderScene(*scene, "path", 1024);

  const RGBImage full = rgbOf(readImage(refPath), refPath);
  ASSERT_EQ(full.width, 1024);
  const int f = 16;
  const RGBImage ref = boxDownsample(full, f);

  // Light pixels at full resolution, and the ring within 2 pixels of its edge.
  const std::vector<unsigned char> mask =
      maskBlocksNear(full, f, 2, [&](int x, int y, int u, int v) {
        return brightPixel(full, x, y, 5) != brightPixel(full, u, v, 5);
      });
  size_t unmasked = 0;
  for (auto m : mask) unmasked += m;
  ASSERT_GT(unmasked, 4000u);

  const RGBImage mine = filmMean(film);
  const double zCrit = normalCritical(sidak(1e-3, unmasked * 3));
  int failures = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) {
        const PixelStats& p = film.pixel(x, y);
        if (!mask[size_t(y) * 64 + x]) continue;
        const double refVar = referenceBlockVariance(full, f, x, y, c);
        const double z = (p.mean[c] - ref.at(x, y, c)) / std::sqrt(p.varianceOfMean(c) + refVar);
        if (std::abs(z) >= zCrit && failures++ < 10)
          ADD_FAILURE() << "pixel " << x << "," << y << " channel " << c << ": " << p.mean[c]
                        << " vs reference " << ref.at(x, y, c) << " (z = " << z << ")";
      }
  EXPECT_EQ(failures, 0);
  const double rel = relMSE(mine, ref, mask);
  std::printf("cornell 64x64 1024spp: relMSE %.3g over %zu unmasked pixels, %.3g with the ring\n",
              rel, unmasked, relMSE(mine, ref));
}

}  // namespace
}  // namespace kiln::test
