// Every random number is a pure function of (seed, pixel, sample index,
// dimension), so the Film is bitwise identical whatever the thread count.
#include <gtest/gtest.h>

#include <cstring>

#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

bool sameFilm(const Film& a, const Film& b) {
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const PixelStats &p = a.pixel(x, y), &q = b.pixel(x, y);
      if (p.n != q.n || p.nA != q.nA || std::memcmp(p.mean.data(), q.mean.data(), sizeof(p.mean)) ||
          std::memcmp(p.m2.data(), q.m2.data(), sizeof(p.m2)) ||
          std::memcmp(p.meanA.data(), q.meanA.data(), sizeof(p.meanA)) ||
          std::memcmp(p.meanB.data(), q.meanB.data(), sizeof(p.meanB)))
        return false;
    }
  return true;
}

class Determinism : public testing::TestWithParam<std::string> {};

TEST_P(Determinism, IdenticalForOneAndTwoThreads) {
  SceneOverrides ov;
  ov.defines = {{"resx", "40"}, {"resy", "24"}, {"max_depth", "8"}};  // mmlt needs a depth
  auto scene = Scene::load(std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml", ov);
  const Film one = renderScene(*scene, GetParam(), 8, 1, 3);
  const Film two = renderScene(*scene, GetParam(), 8, 2, 3);
  EXPECT_TRUE(sameFilm(one, two));
  const Film otherSeed = renderScene(*scene, GetParam(), 8, 2, 4);
  EXPECT_FALSE(sameFilm(one, otherSeed));
}

INSTANTIATE_TEST_SUITE_P(AllIntegrators, Determinism,
                         testing::Values("naive", "emit-reflect", "bsdf", "nee", "path", "bdpt",
                                         "pssmlt", "mmlt"),
                         integratorParamName);

}  // namespace
}  // namespace kiln::test
