// The ZIP and ZIPS films kiln writes and reads through libdeflate
// (render/io/exr_zip.h) against OpenEXR's own C++ library: every value's bits
// come back, whether a block is stored compressed or, where compression would
// not shrink it, as it is; a damaged block is an error naming the file; a
// subset of the channels reads back as the whole file's.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "render/core/error.h"
#include "render/io/exr_file.h"

namespace kiln::test {
namespace {

std::string out(const std::string& name) {
  return (std::filesystem::path(testing::TempDir()) / name).string();
}

// Read by OpenEXR's C++ library, channel by channel in `names` order,
// interleaved.
std::vector<float> readByOpenExr(const std::string& path, const std::vector<std::string>& names,
                                 std::string& compression) {
  Imf::InputFile file(path.c_str());
  const Imath::Box2i dw = file.header().dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  compression = file.header().compression() == Imf::ZIP_COMPRESSION    ? "zip"
                : file.header().compression() == Imf::ZIPS_COMPRESSION ? "zips"
                                                                       : "other";
  std::vector<float> v(size_t(w) * h * names.size());
  Imf::FrameBuffer fb;
  const size_t xs = sizeof(float) * names.size();
  for (size_t c = 0; c < names.size(); ++c)
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(v.data() + c), xs, xs * w));
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return v;
}

bool sameBits(const std::vector<float>& a, const float* b) {
  return std::memcmp(a.data(), b, a.size() * sizeof(float)) == 0;
}

// An odd width and a height that is no multiple of ZIP's 16 lines, channels
// given out of their sorted order. `noise`: every value's bits random (NaNs
// among them), so that no block compresses; otherwise constant, smooth and
// random channels side by side.
struct TestImage {
  int w = 37, h = 35;
  std::vector<std::string> names = {"b.noise", "Z", "a.ramp", "R", "zero"};
  std::vector<float> values;
  explicit TestImage(bool noise) {
    std::mt19937 rng(7);
    values.resize(size_t(w) * h * names.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float* p = &values[(size_t(y) * w + x) * names.size()];
        for (size_t c = 0; c < names.size(); ++c) {
          const uint32_t bits = rng();
          std::memcpy(&p[c], &bits, 4);
        }
        if (noise) continue;
        p[1] = 1.5f;
        p[2] = 0.01f * float(x + y);
        p[4] = 0.0f;
      }
  }
};

TEST(ExrFiles, ZipBlocksReadBackBitwiseThroughOpenExrAndKiln) {
  for (const bool noise : {false, true})
    for (const ExrCompression c : {ExrCompression::Zip, ExrCompression::Zips}) {
      const std::string name = std::string(c == ExrCompression::Zip ? "zip" : "zips");
      const std::string path = out(name + (noise ? "-noise" : "-mixed") + ".exr");
      const TestImage img(noise);
      writeExrFile(path, img.w, img.h, img.names, img.values, {{{"kiln:note", "x"}}, {}}, c);
      std::string compression;
      const std::vector<float> theirs = readByOpenExr(path, img.names, compression);
      EXPECT_EQ(compression, name);
      EXPECT_TRUE(sameBits(img.values, theirs.data())) << path;

      const DecodedImage ours = readExrFile(path);
      ASSERT_EQ(ours.width, img.w);
      ASSERT_EQ(ours.height, img.h);
      ASSERT_EQ(ours.channels.size(), img.names.size());
      EXPECT_EQ(ours.metadata.at("kiln:note"), "x");
      // Kiln's reading order, back to the written order.
      std::vector<float> reordered(img.values.size());
      for (size_t c = 0; c < img.names.size(); ++c) {
        const size_t k =
            size_t(std::find(ours.channels.begin(), ours.channels.end(), img.names[c]) -
                   ours.channels.begin());
        ASSERT_LT(k, ours.channels.size()) << img.names[c];
        for (size_t p = 0; p < size_t(img.w) * img.h; ++p)
          reordered[p * img.names.size() + c] = ours.values[p * img.names.size() + k];
      }
      EXPECT_TRUE(sameBits(img.values, reordered.data())) << path;
    }
}

TEST(ExrFiles, ADamagedZipBlockIsAnErrorNamingTheFile) {
  const std::string path = out("damaged.exr");
  const TestImage img(false);
  writeExrFile(path, img.w, img.h, img.names, img.values, {}, ExrCompression::Zip);
  // Overwrite bytes in the middle of the pixel data (past the header and the
  // offset table, inside a compressed block).
  const auto size = std::filesystem::file_size(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(size / 2));
    const std::string junk(64, '\x5a');
    f.write(junk.data(), std::streamsize(junk.size()));
  }
  try {
    readExrFile(path);
    FAIL() << "a damaged block was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// Reading some channels (`only`) gives those channels' values bitwise as a
// whole read does, in the same order, and no others, through kiln's ZIP
// reader and through OpenEXR's for the other compressions; a name the file
// lacks is left out, and none kept gives an image with no channels.
TEST(ExrFiles, ASubsetOfTheChannelsReadsBackAsTheWholeFilesValues) {
  for (const ExrCompression c :
       {ExrCompression::Zip, ExrCompression::Zips, ExrCompression::Piz, ExrCompression::None}) {
    const std::string path = out("subset-" + std::to_string(int(c)) + ".exr");
    const TestImage img(false);
    writeExrFile(path, img.w, img.h, img.names, img.values, {{{"kiln:note", "y"}}, {}}, c);
    const DecodedImage whole = readExrFile(path);
    const std::vector<std::string> only = {"zero", "R", "missing", "a.ramp"};
    const DecodedImage part = readExrFile(path, &only);
    EXPECT_EQ(part.metadata.at("kiln:note"), "y");
    std::vector<std::string> expected;
    for (const std::string& n : whole.channels)
      if (n == "zero" || n == "R" || n == "a.ramp") expected.push_back(n);
    ASSERT_EQ(part.channels, expected) << path;
    const size_t pixels = size_t(img.w) * img.h;
    ASSERT_EQ(part.values.size(), pixels * expected.size());
    for (size_t k = 0; k < expected.size(); ++k) {
      const size_t c0 =
          size_t(std::find(whole.channels.begin(), whole.channels.end(), expected[k]) -
                 whole.channels.begin());
      for (size_t p = 0; p < pixels; ++p)
        ASSERT_EQ(std::memcmp(&part.values[p * expected.size() + k],
                              &whole.values[p * whole.channels.size() + c0], 4),
                  0)
            << path << " " << expected[k] << " pixel " << p;
    }
    const std::vector<std::string> none = {"missing"};
    const DecodedImage empty = readExrFile(path, &none);
    EXPECT_TRUE(empty.channels.empty());
    EXPECT_TRUE(empty.values.empty());
    EXPECT_EQ(empty.width, img.w);
  }
}

}  // namespace
}  // namespace kiln::test
