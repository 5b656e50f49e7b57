// Interruption and resume: a checkpoint holds the exact film, so a render
// stopped by SIGINT, by SIGKILL after a periodic checkpoint, or by its time
// limit, resumed, is bitwise the render that never stopped. Damaged
// checkpoints are clear errors.
#include <gtest/gtest.h>
#include <signal.h>

#include <bit>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "render/core/binary_io.h"
#include "render/core/error.h"
#include "render/film/checkpoint.h"
#include "render/io/image_io.h"
#include "tests/cli_helpers.h"
#include "tests/damaged_files.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

TEST(Checkpoint, RoundTripsTheFilmExactly) {
  auto scene = sceneFromString(furnaceScene(0.5, 1.0, 3));
  const Film film = renderScene(*scene, "path", 5);
  const std::string path = (fs::path(testing::TempDir()) / "film.ckpt").string();
  Film shard = renderScene(*scene, "path", 3);
  shard.setFirst(1, 2, 77);  // a shard's range
  CheckpointInfo info{42, 16, 16, 7, "sobol", "path", "/some/scene.xml", 0xabcdef12345ULL, "2/4"};
  writeCheckpoint(film, info, path);
  const Checkpoint c = readCheckpoint(path);
  EXPECT_EQ(c.info.seed, 42u);
  EXPECT_EQ(c.info.targetSpp, 16);
  EXPECT_EQ(c.info.maxDepth, 7);
  EXPECT_EQ(c.info.sampler, "sobol");
  EXPECT_EQ(c.info.scene, "/some/scene.xml");
  EXPECT_EQ(c.info.sceneIdentity, 0xabcdef12345ULL);
  EXPECT_EQ(c.info.part, "2/4");
  ASSERT_EQ(c.film.width(), film.width());
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x) {
      EXPECT_TRUE(film.sums(x, y) == c.film.sums(x, y));
      EXPECT_EQ(film.rejected(x, y), c.film.rejected(x, y));
    }
  const std::string shardPath = (fs::path(testing::TempDir()) / "shard.ckpt").string();
  writeCheckpoint(shard, info, shardPath);
  const Checkpoint s = readCheckpoint(shardPath);
  EXPECT_EQ(s.film.first(1, 2), 77u);
  EXPECT_EQ(s.film.taken(1, 2), shard.taken(1, 2));
  EXPECT_EQ(s.film.first(0, 0), 0u);
}

TEST(Checkpoint, DamagedFilesAreClearErrors) {
  auto scene = sceneFromString(furnaceScene(0.5, 1.0, 3));
  const std::string dir = testing::TempDir();
  const std::string path = (fs::path(dir) / "good.ckpt").string();
  writeCheckpoint(renderScene(*scene, "path", 2),
                  {1, 2, 2, 3, "independent", "path", "s.xml", 0, ""}, path);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  test::expectDamageRefused([](const std::string& p) { readCheckpoint(p); }, dir, "damaged", "ckpt",
                            bytes, "not a kiln checkpoint");
  EXPECT_THROW(readCheckpoint((fs::path(dir) / "missing.ckpt").string()), Error);
}

// A retiring film (a plain render's) keeps only the records of the blocks
// it has retired: its checkpoint holds those records and the other pixels'
// sums, and the film read back writes bitwise the EXR of the film that kept
// every sum.
TEST(Checkpoint, HoldsARetiringFilmsRecordsBesideTheOtherPixelsSums) {
  auto scene = sceneFromString(insideSphereScene(0.5, 1.0, 40));
  const Film whole = renderScene(*scene, "path", 5);
  ASSERT_EQ(whole.width(), 40);
  Film retiring(whole.width(), whole.height());
  retiring.startRetiring(filmRecordFormat());
  for (int y = 0; y < whole.height(); ++y)
    for (int x = 0; x < whole.width(); ++x)
      retiring.setPixel(x, y, whole.sums(x, y), whole.rejected(x, y));
  // Blocks of 16 x 16: 3 by 3, the right and bottom ones cut by the edge.
  ASSERT_EQ(retiring.blockCount(), 9);
  for (int b : {0, 2, 4, 8}) retiring.retireBlock(b);
  EXPECT_TRUE(retiring.retired(15, 15));
  EXPECT_FALSE(retiring.retired(16, 0));
  EXPECT_TRUE(retiring.retired(39, 39));
  EXPECT_THROW(retiring.pixel(3, 3), Error);
  EXPECT_EQ(retiring.taken(3, 3), whole.taken(3, 3));
  EXPECT_EQ(retiring.totalSamples(), whole.totalSamples());
  const std::string dir = testing::TempDir();
  const std::string path = (fs::path(dir) / "retiring.ckpt").string();
  writeCheckpoint(retiring, {1, 5, 5, 3, "independent", "path", "s.xml", 0, ""}, path);
  const Checkpoint c = readCheckpoint(path);
  ASSERT_TRUE(c.film.retiring());
  EXPECT_EQ(c.film.totalSamples(), whole.totalSamples());
  for (int y = 0; y < whole.height(); ++y)
    for (int x = 0; x < whole.width(); ++x) {
      ASSERT_EQ(c.film.retired(x, y), retiring.retired(x, y)) << x << ", " << y;
      EXPECT_EQ(c.film.taken(x, y), whole.taken(x, y));
      if (!c.film.retired(x, y)) {
        EXPECT_TRUE(c.film.sums(x, y) == whole.sums(x, y));
      }
    }
  const Film copy = c.film;
  const RenderMetadata meta;
  const std::string a = (fs::path(dir) / "whole.exr").string(),
                    b = (fs::path(dir) / "retired.exr").string(),
                    d = (fs::path(dir) / "copy.exr").string();
  writeFilmEXR(whole, a, meta);
  writeFilmEXR(c.film, b, meta);
  writeFilmEXR(copy, d, meta);
  const Image x = readImage(a), y = readImage(b), z = readImage(d);
  ASSERT_EQ(x.channels, y.channels);
  ASSERT_EQ(x.data.size(), y.data.size());
  for (size_t i = 0; i < x.data.size(); ++i) {
    ASSERT_EQ(std::bit_cast<uint32_t>(x.data[i]), std::bit_cast<uint32_t>(y.data[i]))
        << "channel " << x.channels[i % x.channels.size()];
    ASSERT_EQ(std::bit_cast<uint32_t>(x.data[i]), std::bit_cast<uint32_t>(z.data[i]));
  }
}

// A pixel whose counts cannot be, in a file whose checksum is sound, is
// named; the same pixel in a file that fails its checksum is called damaged.
TEST(Checkpoint, AnImpossiblePixelIsNamedOnlyInAnIntactFile) {
  auto scene = sceneFromString(furnaceScene(0.5, 1.0, 3));
  const Film film = renderScene(*scene, "path", 2);
  const std::string dir = testing::TempDir();
  const std::string path = (fs::path(dir) / "counts.ckpt").string();
  writeCheckpoint(film, {1, 2, 2, 3, "independent", "path", "s.xml", 0, ""}, path);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The pixels are the last width * height records before the checksum; a
  // record is the first index, four counts, what it holds, then per value two
  // 128-bit sums and a 192-bit sum of squares. It starts with the first
  // index, then n.
  const size_t record = 8 + 4 * 4 + 4 + size_t(kSampleValues) * 7 * 8;
  const size_t pixels = bytes.size() - 8 - record * size_t(film.width() * film.height());
  const size_t n = pixels + record * size_t(film.width() + 1) + 8;  // pixel (1, 1)
  bytes[n] ^= 0x40;
  auto reseal = [](std::string b) {
    const uint64_t sum = fnv1a(b.substr(0, b.size() - 8));
    std::memcpy(b.data() + b.size() - 8, &sum, 8);
    return b;
  };
  test::expectRefused([](const std::string& p) { readCheckpoint(p); }, dir, "impossible.ckpt",
                      reseal(bytes), "pixel (1, 1) has impossible sample counts");
  test::expectRefused([](const std::string& p) { readCheckpoint(p); }, dir, "unsealed.ckpt", bytes,
                      "checksum");
}

// Every channel of the two EXRs is bitwise equal.
void expectSameImage(const std::string& a, const std::string& b) {
  const Image x = readImage(a), y = readImage(b);
  ASSERT_EQ(x.channels, y.channels);
  ASSERT_EQ(x.data.size(), y.data.size());
  for (size_t i = 0; i < x.data.size(); ++i)
    ASSERT_EQ(x.data[i], y.data[i]) << "channel " << x.channels[i % x.channels.size()];
}

class Resume : public Cli {
 protected:
  std::vector<std::string> args(const std::string& o, const std::string& spp = "512",
                                const std::vector<std::string>& more = {}) {
    std::vector<std::string> a = {"render", cornell,  "-D", "resx=48", "-D", "resy=48", "--spp",
                                  spp,      "--seed", "3",  "-q",      "-o", o};
    a.insert(a.end(), more.begin(), more.end());
    return a;
  }
  std::string reference(const std::string& spp = "512", const std::vector<std::string>& more = {}) {
    const std::string full = out("full" + spp + ".exr");
    std::vector<std::string> a = args(full, spp, more);
    std::string cmd;
    for (size_t i = 1; i < a.size(); ++i) cmd += " " + a[i];
    EXPECT_EQ(kiln("render" + cmd).code, 0);
    return full;
  }
  void resume(const std::string& o) {
    const CliResult r =
        kiln("render " + cornell + " -D resx=48 -D resy=48 -q --threads 1 --resume " + o +
             ".ckpt -o " + o);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_FALSE(fs::exists(o + ".ckpt")) << "a finished render leaves no checkpoint";
  }
};

TEST_F(Resume, AfterSigintIsBitwiseTheUninterruptedRender) {
  // 2048 spp, and the signal sent once the render has written its first
  // periodic checkpoint: mid-render however fast the machine is (a fixed
  // sleep let a quick machine finish first).
  const std::string full = reference("2048");
  const std::string part = out("part.exr");
  std::vector<std::string> a = args(part, "2048");
  a.push_back("--checkpoint-every");
  a.push_back("0.1");
  const pid_t pid = spawnKiln(a);
  ASSERT_GT(pid, 0);
  for (int i = 0; i < 400 && !fs::exists(part + ".ckpt"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGINT);
  ASSERT_EQ(waitKiln(pid), 130);
  ASSERT_TRUE(fs::exists(part + ".ckpt"));
  const double spp = std::stod(readImage(part).metadata.at("kiln:spp"));
  EXPECT_LT(spp, 2048) << "the render finished before the signal; the test needs it to stop early";
  resume(part);
  expectSameImage(full, part);
}

// A plain render (no periodic checkpoints, no time limit) retires each
// tile's block of the film once the tile is done. Stopped by SIGINT about
// half-way (timed by the uninterrupted render; one thread each, so that the
// two go at one pace and the tiles in order), its checkpoint holds the
// finished tiles' records beside the other pixels' sums, and the resumed
// render is bitwise the one that never stopped.
TEST_F(Resume, AfterSigintOfAPlainRenderIsBitwiseTheUninterruptedRender) {
  const std::vector<std::string> oneThread = {"--threads", "1"};
  const auto t0 = std::chrono::steady_clock::now();
  const std::string full = reference("2048", oneThread);
  const auto whole = std::chrono::steady_clock::now() - t0;
  const std::string part = out("plain.exr");
  const pid_t pid = spawnKiln(args(part, "2048", oneThread));
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(whole / 2);
  kill(pid, SIGINT);
  ASSERT_EQ(waitKiln(pid), 130);
  ASSERT_TRUE(fs::exists(part + ".ckpt"));
  const Image img = readImage(part);
  int finished = 0, unfinished = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      (img.at(x, y, img.channel("spp")) == 2048 ? finished : unfinished)++;
  EXPECT_GT(finished, 0) << "no tile finished before the signal";
  EXPECT_GT(unfinished, 0) << "the render finished before the signal";
  resume(part);
  expectSameImage(full, part);
}

TEST_F(Resume, AfterSigkillLosesAtMostOneCheckpointInterval) {
  // 2048 spp: long enough to be killed mid-way even on a fast machine.
  const std::string full = reference("2048");
  const std::string part = out("killed.exr");
  std::vector<std::string> a = args(part, "2048");
  a.push_back("--checkpoint-every");
  a.push_back("0.25");
  const pid_t pid = spawnKiln(a);
  ASSERT_GT(pid, 0);
  // Wait for the first checkpoint (start-up is slow under sanitizers), then
  // let it run a few more intervals.
  const std::string ckpt = part + ".ckpt";
  for (int i = 0; i < 400 && !fs::exists(ckpt); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(ckpt)) << "no checkpoint after 20 s";
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  kill(pid, SIGKILL);
  const auto killedAt = fs::file_time_type::clock::now();
  EXPECT_EQ(waitKiln(pid), 128 + SIGKILL);
  // The newest checkpoint is at most one interval old, plus one wave's
  // overrun (waves are sized by their pace to the interval) and the time to
  // write it: under 2 x 0.25 s + 0.5 s.
  const double age = std::chrono::duration<double>(killedAt - fs::last_write_time(ckpt)).count();
  EXPECT_LT(age, 1.0) << "the newest checkpoint was " << age << " s old when killed";
  const double spp = std::stod(readImage(part).metadata.at("kiln:spp"));
  EXPECT_LT(spp, 2048);
  resume(part);
  expectSameImage(full, part);
}

TEST_F(Resume, AfterTheTimeLimitAndWithClearErrors) {
  const std::string full = reference();
  const std::string part = out("limited.exr");
  std::vector<std::string> a = args(part);
  std::string cmd;
  for (size_t i = 1; i < a.size(); ++i) cmd += " " + a[i];
  ASSERT_EQ(kiln("render" + cmd + " --time-limit 0.3").code, 0);
  ASSERT_TRUE(fs::exists(part + ".ckpt"));
  expectFailure("render " + cornell + " -D resx=48 -D resy=48 --seed 9 --resume " + part + ".ckpt",
                {"seed"});
  expectFailure("render " + cornell + " -D resx=32 -D resy=48 --resume " + part + ".ckpt",
                {"is 48x48"});
  expectFailure(
      "render " + cornell + " -D resx=48 -D resy=48 --adaptive --resume " + part + ".ckpt",
      {"--resume"});
  resume(part);
  expectSameImage(full, part);
}

}  // namespace
}  // namespace kiln::test
