// The sample patterns: range, stratification, Latin hypercube property,
// Sobol net properties (also for the half buffers), and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "render/samplers/sampler.h"
#include "render/samplers/sobol.h"

namespace kiln::test {
namespace {

// Draws sample `index` of pixel `pixel` and returns its dimensions 0..dims-1.
std::vector<float> draw(Sampler& s, uint32_t pixel, uint64_t index, int dims, bool pairs) {
  s.startSample(pixel, index);
  std::vector<float> v;
  while (int(v.size()) < dims) {
    if (pairs) {
      const Vec2 p = s.get2D();
      v.push_back(p.x);
      v.push_back(p.y);
    } else {
      v.push_back(s.get1D());
    }
  }
  return v;
}

TEST(Sampler, ValuesLieInTheUnitInterval) {
  for (const std::string& name : samplerNames())
    for (int spp : {1, 7, 16, 100}) {
      auto s = createSampler(name, 3, spp);
      for (uint32_t px = 0; px < 4; ++px)
        for (uint64_t i = 0; i < uint64_t(3 * spp); ++i)
          for (float v : draw(*s, px, i, 12, i % 2 == 0)) {
            ASSERT_GE(v, 0.0f) << name;
            ASSERT_LT(v, 1.0f) << name;
          }
    }
}

TEST(Sampler, ValuesArePureFunctionsOfPixelIndexAndDimension) {
  for (const std::string& name : samplerNames()) {
    auto a = createSampler(name, 9, 16), b = createSampler(name, 9, 16);
    const auto first = draw(*a, 5, 11, 8, true);
    draw(*b, 2, 3, 8, true);  // other work in between must not matter
    EXPECT_EQ(first, draw(*b, 5, 11, 8, true)) << name;
    EXPECT_NE(first, draw(*createSampler(name, 10, 16), 5, 11, 8, true)) << name << " seed";
    EXPECT_NE(first, draw(*b, 6, 11, 8, true)) << name << " pixel";
  }
}

// What a sampler keeps between samples (Sobol's per-pixel scramble seeds)
// never changes a value: one sampler drawing runs of samples of two pixels in
// turn, 1-D and 2-D, past the 64 dimensions Sobol keeps, gives what a fresh
// sampler gives for each sample alone.
TEST(Sampler, KeptStateNeverChangesAValue) {
  for (const std::string& name : samplerNames()) {
    auto kept = createSampler(name, 9, 16);
    for (uint64_t run = 0; run < 3; ++run)
      for (uint32_t pixel : {5u, 2u})
        for (uint64_t index = run * 4; index < run * 4 + 4; ++index)
          for (bool pairs : {true, false})
            ASSERT_EQ(draw(*kept, pixel, index, 80, pairs),
                      draw(*createSampler(name, 9, 16), pixel, index, 80, pairs))
                << name << " pixel " << pixel << " sample " << index;
  }
}

// Stratified: each pass of N samples puts at most one point in each of the
// sx x sy cells of every dimension pair (exactly one when N = sx * sy), and one
// per stratum of width 1/N in each 1-D dimension.
TEST(Sampler, StratifiedPutsOnePointPerCell) {
  for (int spp : {16, 12, 10, 7}) {
    auto s = createSampler("stratified", 1, spp);
    const int sx = int(std::floor(std::sqrt(double(spp)))), sy = (spp + sx - 1) / sx;
    for (uint64_t pass = 0; pass < 2; ++pass)
      for (int pair = 0; pair < 3; ++pair) {
        std::set<int> cells;
        for (int k = 0; k < spp; ++k) {
          const auto v = draw(*s, 17, pass * uint64_t(spp) + uint64_t(k), 6, true);
          cells.insert(int(v[size_t(2 * pair)] * sx) + sx * int(v[size_t(2 * pair + 1)] * sy));
        }
        EXPECT_EQ(int(cells.size()), spp) << "spp " << spp << " pair " << pair;
      }
    std::set<int> strata;
    for (int k = 0; k < spp; ++k) strata.insert(int(draw(*s, 3, uint64_t(k), 3, false)[2] * spp));
    EXPECT_EQ(int(strata.size()), spp);
  }
}

TEST(Sampler, LatinHypercubeHasOnePointPerStratumInEveryDimension) {
  for (int spp : {16, 10, 7}) {
    auto s = createSampler("lhs", 1, spp);
    for (int d = 0; d < 6; ++d) {
      std::set<int> strata;
      for (int k = 0; k < spp; ++k)
        strata.insert(int(draw(*s, 8, uint64_t(k), 6, d % 2)[size_t(d)] * spp));
      EXPECT_EQ(int(strata.size()), spp) << "spp " << spp << " dim " << d;
    }
  }
}

// Smallest t for which the points (2^m of them) form a (t, m, 2)-net.
int netT(const std::vector<std::pair<double, double>>& pts, int m) {
  for (int t = 0; t <= m; ++t) {
    bool ok = true;
    for (int k = 0; k <= m - t && ok; ++k) {
      const int l = m - t - k;
      std::map<std::pair<int, int>, int> count;
      for (auto& [x, y] : pts) ++count[{int(x * (1 << k)), int(y * (1 << l))}];
      ok = count.size() == (size_t(1) << (m - t));
      for (auto& [c, n] : count) ok = ok && n == (1 << t);
    }
    if (ok) return t;
  }
  return m;
}

TEST(Sampler, SobolPairsAreNetsAndSoAreTheirHalves) {
  auto s = createSampler("sobol", 5, 1024);
  for (int pair : {0, 1, 3})
    for (int m = 1; m <= 10; ++m) {
      std::vector<std::pair<double, double>> all, halfA, halfB;
      for (uint64_t i = 0; i < (uint64_t(1) << m); ++i) {
        const auto v = draw(*s, 12, i, 2 * pair + 2, true);
        const std::pair<double, double> p{v[size_t(2 * pair)], v[size_t(2 * pair + 1)]};
        all.push_back(p);
        (halfOfSample(i) == 0 ? halfA : halfB).push_back(p);
      }
      // Float values keep 24 bits, enough for m <= 10 on both axes.
      EXPECT_EQ(netT(all, m), 0) << "pair " << pair << " m " << m;
      if (pair == 0 && m >= 2) {
        EXPECT_LE(netT(halfA, m - 1), 1) << "half A, m " << m;
        EXPECT_LE(netT(halfB, m - 1), 1) << "half B, m " << m;
      }
    }
}

// The half split itself, on the unscrambled sequence up to m = 13, and in the
// second aligned block (samples continue across passes).
TEST(Sampler, HalfSplitKeepsSobolHalvesNets) {
  for (int m = 2; m <= 13; ++m)
    for (uint64_t block : {0, 1}) {
      std::vector<std::pair<double, double>> half;
      for (uint64_t i = block << m; i < (block + 1) << m; ++i)
        if (halfOfSample(i) == 0)
          half.push_back(
              {sobolDimension(uint32_t(i), 0) * 0x1p-32, sobolDimension(uint32_t(i), 1) * 0x1p-32});
      ASSERT_EQ(half.size(), size_t(1) << (m - 1));
      EXPECT_LE(netT(half, m - 1), 1) << "m " << m << " block " << block;
    }
}

// Sobol's second dimension by its definition: the XOR of the direction
// numbers v_j = m_j << (31 - j), m_0 = 1, m_j = m_(j-1) xor 2 m_(j-1), of the
// index's set bits. Both are linear over GF(2), so agreeing on the 32 basis
// vectors is agreeing everywhere; the first 2^16 indices and random ones are
// checked as well.
TEST(Sampler, SobolSecondDimensionIsItsDirectionNumbers) {
  std::array<uint32_t, 32> v{};
  uint32_t m = 1;
  for (int j = 0; j < 32; ++j) {
    v[size_t(j)] = m << (31 - j);
    m ^= m << 1;
  }
  auto byDefinition = [&](uint32_t index) {
    uint32_t r = 0;
    for (int j = 0; j < 32; ++j)
      if (index >> j & 1) r ^= v[size_t(j)];
    return r;
  };
  std::vector<uint32_t> indices;
  for (int j = 0; j < 32; ++j) indices.push_back(1u << j);
  for (uint32_t i = 0; i < (1u << 16); ++i) indices.push_back(i);
  for (uint32_t i = 0; i < 4096; ++i) indices.push_back(uint32_t(mix64(i)));
  for (uint32_t i : indices) ASSERT_EQ(sobolDimension(i, 1), byDefinition(i)) << i;
}

// A block of values, computed as the sampler does (the GFNI build where the
// processor has it) and by the portable loops, against the definition from
// the building blocks: a pair's index shuffled by a nested uniform scramble
// (not in the first pair of the first block), each dimension's Sobol point
// scrambled by its own seed, kept to 24 bits.
TEST(Sampler, SobolBlocksAreTheirDefinitionOnEveryBuild) {
  constexpr uint32_t n = SobolSampler::kBlock;
  for (uint64_t t = 0; t < 20000; ++t) {
    const uint32_t index = t < 64 ? uint32_t(t) : uint32_t(mix64(t));
    const bool first = t % 3 == 0;
    uint32_t shuffle[n / 2], scramble[n];
    for (uint32_t j = 0; j < n; ++j) {
      scramble[j] = uint32_t(mix64(t * 97 + j + 1));
      if (j % 2 == 0) shuffle[j / 2] = uint32_t(mix64(t * 89 + j + 7));
    }
    float fast[n], portable[n];
    sobolBlockValues(index, first, shuffle, scramble, fast);
    sobolBlockValues(index, first, shuffle, scramble, portable, true);
    for (uint32_t j = 0; j < n; ++j) {
      const uint32_t pairIndex =
          first && j < 2 ? index : nestedUniformScramble(index, shuffle[j / 2]);
      const float expected =
          float(nestedUniformScramble(sobolDimension(pairIndex, int(j % 2)), scramble[j]) >> 8) *
          0x1p-24f;
      ASSERT_EQ(portable[j], expected) << "portable, index " << index << " dimension " << j;
      ASSERT_EQ(fast[j], expected)
          << (sobolUsesGfni() ? "GFNI" : "portable") << ", index " << index << " dimension " << j;
    }
  }
}

TEST(Sampler, UnknownNameIsAnError) {
  EXPECT_THROW(createSampler("halton", 0, 4), std::exception);
}

}  // namespace
}  // namespace kiln::test
