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

#include "image_io.h"
#include "metrics.h"
#include "render_helpers.h"
#include "stats.h"

namespace kiln::test {
namespace {

TEST(CornellBox, MatchesTheTungstenReference) {
  const std::string scenePath = sharedPath("scenes/cornell-box/scene.xml");
  const std::string refPath = sharedPath("scenes/cornell-box/TungstenRender.exr");
  if (!std::filesystem::exists(scenePath)) GTEST_SKIP() << "no " << scenePath;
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
  auto isLight = [&](int x, int y) {
    return 0.2126 * full.at(x, y, 0) + 0.7152 * full.at(x, y, 1) + 0.0722 * full.at(x, y, 2) > 5;
  };
  std::vector<unsigned char> mask(64 * 64, 1);
  for (int y = 0; y < 1024; ++y)
    for (int x = 0; x < 1024; ++x) {
      const bool l = isLight(x, y);
      bool edge = false;
      for (int dy = -2; dy <= 2 && !edge; ++dy)
        for (int dx = -2; dx <= 2 && !edge; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u >= 0 && v >= 0 && u < 1024 && v < 1024 && isLight(u, v) != l) edge = true;
        }
      if (edge) mask[size_t(y / f) * 64 + size_t(x / f)] = 0;
    }
  size_t unmasked = 0;
  for (auto m : mask) unmasked += m;
  ASSERT_GT(unmasked, 4000u);

  RGBImage mine;
  mine.width = mine.height = 64;
  mine.rgb.resize(64 * 64 * 3);
  const double zCrit = normalCritical(sidak(1e-3, unmasked * 3));
  int failures = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) {
        const PixelStats& p = film.pixel(x, y);
        mine.rgb[(size_t(y) * 64 + x) * 3 + c] = float(p.mean[c]);
        if (!mask[size_t(y) * 64 + x]) continue;
        double d2 = 0;
        int nd = 0;
        for (int j = 0; j < f; ++j)
          for (int i = 0; i + 1 < f; ++i) {
            const double d =
                full.at(x * f + i + 1, y * f + j, c) - full.at(x * f + i, y * f + j, c);
            d2 += d * d;
            ++nd;
          }
        const double refVar = 0.5 * d2 / nd / (f * f);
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
