// The Film's statistics: exact sums against a two-pass computation, merges
// bitwise equal to a single pass (and refusing overlaps and gaps), half buffers by sample index,
// NaN/Inf rejection.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "render/core/hash.h"
#include "render/film/film.h"
#include "render/io/image_io.h"

namespace kiln::test {
namespace {

PathSample sampleValue(uint64_t i) {
  PathSample s;
  const float u = toUnitFloat(hash4(1, i, 0, 0));
  s.L = Color(1000 + u, 2 * u, u * u);  // a large offset stresses cancellation
  s.albedo = Color(u);
  s.normal = Vec3(0, 0, 1);
  s.depth = 3 + u;
  return s;
}

TEST(Film, WelfordMatchesTwoPass) {
  Film film(1, 1);
  const int n = 1000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    film.add(0, 0, uint64_t(i), sampleValue(uint64_t(i)));
    sum += sampleValue(uint64_t(i)).L.x;
  }
  const double mean = sum / n;
  double ss = 0;
  for (int i = 0; i < n; ++i) ss += std::pow(sampleValue(uint64_t(i)).L.x - mean, 2);
  const PixelStats& p = film.pixel(0, 0);
  EXPECT_EQ(p.n, uint32_t(n));
  EXPECT_NEAR(p.mean[0], mean, 1e-9);
  EXPECT_NEAR(p.varianceOfMean(0), ss / (n - 1) / n, 1e-12);
}

TEST(Film, MergeIsBitwiseOnePassInAnyOrder) {
  Film all(1, 1), a(1, 1), b(1, 1), c(1, 1);
  b.setFirst(0, 0, 173);
  c.setFirst(0, 0, 301);
  for (uint64_t i = 0; i < 500; ++i) {
    all.add(0, 0, i, sampleValue(i));
    (i < 173 ? a : i < 301 ? b : c).add(0, 0, i, sampleValue(i));
  }
  const Film m = mergeFilms({&c, &a, &b}, {"c", "a", "b"});
  EXPECT_TRUE(m.sums(0, 0) == all.sums(0, 0));
  EXPECT_EQ(m.first(0, 0), 0u);
  EXPECT_EQ(m.taken(0, 0), 500u);
  const PixelStats p = all.pixel(0, 0), q = m.pixel(0, 0);
  EXPECT_EQ(p.nA, q.nA);
  for (int k = 0; k < kSampleValues; ++k) {
    EXPECT_EQ(p.mean[k], q.mean[k]);
    EXPECT_EQ(p.m2[k], q.m2[k]);
    EXPECT_EQ(p.meanA[k], q.meanA[k]);
    EXPECT_EQ(p.meanB[k], q.meanB[k]);
  }
  a.merge(b);
  EXPECT_EQ(a.taken(0, 0), 301u);
  EXPECT_THROW(a.merge(Film(2, 1)), std::exception);
}

TEST(Film, MergeRefusesOverlapsAndGaps) {
  Film a(2, 1), b(2, 1), c(2, 1);
  for (uint64_t i = 0; i < 8; ++i) a.add(1, 0, i, sampleValue(i));
  b.setFirst(1, 0, 6);  // overlaps a's [0, 8)
  for (uint64_t i = 6; i < 10; ++i) b.add(1, 0, i, sampleValue(i));
  c.setFirst(1, 0, 9);  // leaves [8, 9) to nobody
  for (uint64_t i = 9; i < 12; ++i) c.add(1, 0, i, sampleValue(i));
  auto message = [](const Film& x, const Film& y) {
    try {
      mergeFilms({&x, &y}, {"x.exr", "y.exr"});
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string overlap = message(a, b), gap = message(a, c);
  EXPECT_NE(overlap.find("pixel (1, 0): y.exr holds samples [6, 10), which overlap x.exr's [0, 8)"),
            std::string::npos)
      << overlap;
  EXPECT_NE(gap.find("no film holds samples [8, 9)"), std::string::npos) << gap;
  EXPECT_NE(gap.find("a shard is missing"), std::string::npos) << gap;
}

TEST(Film, SumsGiveTwoPassStatisticsForNegativeAndLargeValues) {
  Film film(1, 1);
  std::vector<double> v;
  for (uint64_t i = 0; i < 301; ++i) {
    PathSample s = sampleValue(i);
    s.normal = Vec3(-0.5f - float(i % 7) * 0.01f, float(i % 3) - 1.0f, 0.25f);
    // Fireflies of either sign up to the film's 2^51 limit among tiny values.
    s.L.z = i % 50 == 0 ? 2e15f : i % 50 == 25 ? -1e14f : 1e-6f;
    film.add(0, 0, i, s);
    v.push_back(double(s.L.z));
  }
  double mean = 0, ss = 0;
  for (double x : v) mean += x / double(v.size());
  for (double x : v) ss += (x - mean) * (x - mean);
  const PixelStats p = film.pixel(0, 0);
  EXPECT_NEAR(p.mean[2], mean, 1e-12 * mean);
  EXPECT_NEAR(p.m2[2], ss, 1e-12 * ss);
  EXPECT_NEAR(p.mean[6], -0.53, 1e-3);
  // The statistics back to sums and again change nothing but rounding.
  const PixelStats q = statsOf(sumsFrom(p));
  for (int k = 0; k < kSampleValues; ++k) {
    EXPECT_NEAR(q.mean[k], p.mean[k], 1e-9 * std::abs(p.mean[k]) + 1e-9);
    EXPECT_NEAR(q.m2[k], p.m2[k], 1e-9 * std::abs(p.m2[k]) + 1e-9);
  }
  PathSample huge = sampleValue(0);
  huge.L.x = 3e15f;  // beyond the fixed point's range: dropped and counted apart
  EXPECT_FALSE(film.add(0, 0, 301, huge));
  EXPECT_EQ(film.rejected(0, 0), 1u);
  EXPECT_EQ(film.outOfRangeSamples(), 1u);
  PathSample bad = sampleValue(0);
  bad.albedo.y = std::nanf("");
  EXPECT_FALSE(film.add(0, 0, 302, bad));
  EXPECT_EQ(film.rejected(0, 0), 2u);
  EXPECT_EQ(film.outOfRangeSamples(), 1u);
  // A film copied or merged carries the count.
  const Film copy = film;
  EXPECT_EQ(copy.outOfRangeSamples(), 1u);
}

// The film keeps a pixel in 64- and 128-bit sums while they fit and moves it
// to the wide sums when one would overflow; either way its sums must be the
// exact ones, bitwise, through adds, copies, setPixel and merges.
TEST(Film, PixelsLeaveTheNarrowFormExactlyWhenTheirSumsOutgrowIt) {
  Film film(4, 1);
  std::array<PixelSums, 4> exact;
  auto value = [](int x, uint64_t i) {
    PathSample s = sampleValue(i);
    if (x == 1) s.L.x = 1e9f;                      // the sum passes 2^31 at the third
    if (x == 2 && i == 5) s.depth = 1e12f;         // one value past 2^30 at once
    if (x == 3) s.L.y = i % 2 ? 5.4e8f : -5.4e8f;  // squares pass 2^64 in value units
    return s;
  };
  for (uint64_t i = 0; i < 200; ++i)
    for (int x = 0; x < 4; ++x) {
      const PathSample s = value(x, i);
      ASSERT_TRUE(film.add(x, 0, i, s));
      const Color rest = s.L - s.emission;
      exact[size_t(x)].add(
          {s.L.x, s.L.y, s.L.z, s.albedo.x, s.albedo.y, s.albedo.z, s.normal.x, s.normal.y,
           s.normal.z, s.depth, s.emission.x, s.emission.y, s.emission.z, rest.x, rest.y, rest.z},
          halfOfSample(i));
    }
  EXPECT_EQ(film.widePixels(), 3u);
  auto expectExact = [&](const Film& f, const char* what) {
    for (int x = 0; x < 4; ++x) {
      EXPECT_TRUE(f.sums(x, 0) == exact[size_t(x)]) << what << " pixel " << x;
      const PixelStats p = f.pixel(x, 0), q = statsOf(exact[size_t(x)]);
      for (int k = 0; k < kSampleValues; ++k) {
        EXPECT_EQ(p.mean[k], q.mean[k]) << what << " pixel " << x << " value " << k;
        EXPECT_EQ(p.m2[k], q.m2[k]) << what << " pixel " << x << " value " << k;
        EXPECT_EQ(p.meanA[k], q.meanA[k]) << what << " pixel " << x << " value " << k;
      }
    }
  };
  expectExact(film, "added");
  const Film copy = film;
  expectExact(copy, "copied");
  Film set(4, 1);
  for (int x = 0; x < 4; ++x) set.setPixel(x, 0, exact[size_t(x)], 0);
  EXPECT_EQ(set.widePixels(), 3u);
  expectExact(set, "set");
  // Shards whose own sums fit the narrow form merge into a pixel whose sum does not.
  Film a(4, 1), b(4, 1);
  for (int x = 0; x < 4; ++x) b.setFirst(x, 0, 2);
  for (uint64_t i = 0; i < 200; ++i)
    for (int x = 0; x < 4; ++x) (i < 2 ? a : b).add(x, 0, i, value(x, i));
  expectExact(mergeFilms({&b, &a}, {"b", "a"}), "merged");
}

// A narrow pixel's statistics take a shorter road (64-bit sums, divisions
// through reciprocals) while its sums are ordinary; whichever road, they must
// be bitwise those of the same sums held wide, for values of every size and
// sign, sums on either side of where the shorter road ends, and any counts.
TEST(Film, NarrowPixelsGiveTheWideFormsStatisticsBitwise) {
  const int counts[] = {1, 2, 3, 5, 16, 17, 255, 1000};
  int checked = 0;
  for (uint64_t pixel = 0; pixel < 4000; ++pixel) {
    const int n = counts[pixel % std::size(counts)];
    const uint64_t kind = (pixel / std::size(counts)) % 5;
    CompactSums c;
    bool fits = true;
    for (int i = 0; i < n && fits; ++i) {
      std::array<float, kSampleValues> v;
      for (int k = 0; k < kSampleValues; ++k) {
        const float u = toUnitFloat(hash4(7, pixel, uint64_t(i), uint64_t(k)));
        const float sign = hash4(8, pixel, uint64_t(i), uint64_t(k)) & 1 ? -1.0f : 1.0f;
        // Magnitudes from 2^-30 to 2^28 in value units; kind 3 puts every sum
        // near 2^51 in fixed point (2^19 in value units), kind 4 is constant.
        const float magnitude =
            kind == 3 ? std::ldexp(1.0f + u, 18) / float(n) : std::exp2(-30.0f + 58.0f * u);
        v[size_t(k)] = kind == 4 ? 0.37f : kind == 0 ? std::fabs(magnitude) : sign * magnitude;
      }
      fits = c.add(v, halfOfSample(uint64_t(i) + pixel));
    }
    if (!fits) continue;
    const PixelStats p = statsOf(c), q = statsOf(c.widen());
    ASSERT_EQ(p.n, q.n);
    for (int k = 0; k < kSampleValues; ++k) {
      EXPECT_EQ(p.mean[k], q.mean[k]) << "pixel " << pixel << " value " << k;
      EXPECT_EQ(p.m2[k], q.m2[k]) << "pixel " << pixel << " value " << k;
      EXPECT_EQ(p.meanA[k], q.meanA[k]) << "pixel " << pixel << " value " << k;
      EXPECT_EQ(p.meanB[k], q.meanB[k]) << "pixel " << pixel << " value " << k;
    }
    ++checked;
  }
  EXPECT_GT(checked, 3000);
}

// The film keeps no sums of the rest (the colour less the emission): each
// sample's rest is the colour's fixed-point value less the emission's, so its
// sums are theirs, exactly, wherever a pixel is held. A pixel whose given
// rest sums are not (a checkpoint of an earlier version, which rounded the
// rest apart) is kept in the wide form, unchanged.
TEST(Film, TheRestsSumsAreTheColoursLessTheEmissions) {
  Film film(2, 1);
  PixelSums exact;
  for (uint64_t i = 0; i < 64; ++i) {
    PathSample s = sampleValue(i);
    // Emission whose float difference from the colour rounds apart from
    // the two values' own roundings.
    s.emission = Color(0.1f + 1e-3f * float(i), 1.0f / 3.0f, 0.0f);
    ASSERT_TRUE(film.add(0, 0, i, s));
    const Color rest = s.L - s.emission;
    exact.add(
        {s.L.x, s.L.y, s.L.z, s.albedo.x, s.albedo.y, s.albedo.z, s.normal.x, s.normal.y,
         s.normal.z, s.depth, s.emission.x, s.emission.y, s.emission.z, rest.x, rest.y, rest.z},
        halfOfSample(i));
  }
  EXPECT_EQ(film.widePixels(), 0u);
  const PixelSums held = film.sums(0, 0);
  EXPECT_TRUE(held == exact);
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(held.sum[kRestValue + c] == held.sum[c] - held.sum[kEmissionValue + c]) << c;
    EXPECT_TRUE(held.sumA[kRestValue + c] == held.sumA[c] - held.sumA[kEmissionValue + c]) << c;
    const PixelStats p = film.pixel(0, 0);
    EXPECT_NEAR(p.mean[kRestValue + c], p.mean[c] - p.mean[kEmissionValue + c], 0x1p-31) << c;
    EXPECT_GT(p.m2[kRestValue + c], 0.0) << c;
  }
  PixelSums earlier = exact;
  earlier.sum[kRestValue] += 1;
  earlier.sumA[kRestValue] += 1;
  film.setPixel(1, 0, earlier, 0);
  EXPECT_EQ(film.widePixels(), 1u);
  EXPECT_TRUE(film.sums(1, 0) == earlier);
  film.setPixel(1, 0, exact, 0);  // a wide pixel stays wide, and exact
  EXPECT_TRUE(film.sums(1, 0) == exact);
}

// README.md states the film's memory; the machine check in newFilm uses it.
TEST(Film, MemoryPerPixelIsWhatTheReadmeSays) {
  std::ifstream in(std::string(KILN_SOURCE_DIR) + "/README.md");
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string claim = "The Film takes " + std::to_string(Film::kBytesPerPixel) +
                            " bytes per pixel",
                    wide = "takes " + std::to_string(sizeof(PixelSums)) + " more";
  EXPECT_NE(readme.find(claim), std::string::npos) << "README.md lacks: " << claim;
  EXPECT_NE(readme.find(wide), std::string::npos) << "README.md lacks: " << wide;
}

TEST(Film, HalvesSplitEveryAlignedBlockEvenly) {
  for (uint64_t base = 0; base < 64; base += 4) {
    int a = 0;
    for (uint64_t i = base; i < base + 4; ++i) a += halfOfSample(i) == 0;
    EXPECT_EQ(a, 2);
  }
  Film film(1, 1);
  for (uint64_t i = 0; i < 16; ++i) film.add(0, 0, i, sampleValue(i));
  EXPECT_EQ(film.pixel(0, 0).nA, 8u);
  EXPECT_EQ(film.pixel(0, 0).nB, 8u);
}

TEST(Film, NonFiniteSamplesAreDroppedAndCounted) {
  Film film(2, 1);
  PathSample bad = sampleValue(0);
  bad.L.y = NAN;
  PathSample inf = sampleValue(1);
  inf.depth = INFINITY;
  EXPECT_FALSE(film.add(0, 0, 0, bad));
  EXPECT_FALSE(film.add(1, 0, 1, inf));
  EXPECT_TRUE(film.add(0, 0, 2, sampleValue(2)));
  EXPECT_EQ(film.rejectedSamples(), 2u);
  EXPECT_EQ(film.pixel(0, 0).n, 1u);
  EXPECT_EQ(film.pixel(1, 0).n, 0u);
  EXPECT_TRUE(std::isfinite(film.pixel(0, 0).mean[1]));
}

TEST(Film, ExrHoldsTheDesignChannelsAndRoundTrips) {
  Film film(3, 2);
  for (uint64_t i = 0; i < 10; ++i)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) film.add(x, y, i, sampleValue(i * 7 + uint64_t(x + 3 * y)));
  const std::string path = testing::TempDir() + "/kiln_film_roundtrip.exr";
  RenderMetadata meta;
  meta.numbers["spp"] = 10;
  meta.strings["integrator"] = "path";
  writeFilmEXR(film, path, meta);
  const Image img = readImage(path);
  for (const char* ch : {"R",
                         "G",
                         "B",
                         "variance.R",
                         "variance.G",
                         "variance.B",
                         "halfA.R",
                         "halfB.B",
                         "albedo.R",
                         "albedo.G",
                         "albedo.B",
                         "N.X",
                         "N.Y",
                         "N.Z",
                         "Z",
                         "spp",
                         "albedoVariance.R",
                         "albedoHalfA.G",
                         "albedoHalfB.B",
                         "NVariance.X",
                         "NHalfA.Y",
                         "NHalfB.Z",
                         "ZVariance",
                         "ZHalfA",
                         "ZHalfB"})
    EXPECT_GE(img.channel(ch), 0) << ch;
  EXPECT_EQ(img.metadata.at("kiln:integrator"), "path");
  const PixelStats& p = film.pixel(2, 1);
  EXPECT_FLOAT_EQ(img.at(2, 1, img.channel("R")), float(p.mean[0]));
  EXPECT_FLOAT_EQ(img.at(2, 1, img.channel("variance.G")), float(p.varianceOfMean(1)));
  EXPECT_FLOAT_EQ(img.at(2, 1, img.channel("halfB.B")), float(p.meanB[2]));
  EXPECT_FLOAT_EQ(img.at(2, 1, img.channel("spp")), 10.0f);
  EXPECT_FLOAT_EQ(img.at(2, 1, img.channel("ZVariance")), float(p.varianceOfMean(9)));
}

}  // namespace
}  // namespace kiln::test
