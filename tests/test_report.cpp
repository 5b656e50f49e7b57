// `kiln compare --report`: the HTML page opens in headless Chromium (Debian's
// `chromium`, installed by tools/setup) with no console message, every image
// drawn in a pane of its aspect ratio, whole-image and crop figures labelled
// as such, the scene's name as the title, and a screenshot saved as a test
// artefact (build/test-artifacts/). The automatic crops find planted errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "report/difference_crops.h"
#include "report/report_html.h"
#include "tests/cli_helpers.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void addBlock(RGBImage& im, int x0, int y0, int side, float dv) {
  for (int y = y0; y < y0 + side; ++y)
    for (int x = x0; x < x0 + side; ++x)
      for (int c = 0; c < 3; ++c) im.rgb[(size_t(y) * im.width + x) * 3 + size_t(c)] += dv;
}

TEST(DifferenceCrops, FindEachImagesPlantedErrorWithoutOverlap) {
  const RGBImage ref = constantImage(96, 64, 0.5f);
  // a: small errors everywhere and one bright blob; b: ten times the
  // background error and a blob of its own. Each image's error is judged
  // against its own mean, so b's noise does not hide a's blob.
  RGBImage a = ref, b = ref;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    a.rgb[i] += (i % 7 == 0) ? 0.01f : 0.f;
    b.rgb[i] += (i % 5 == 0) ? 0.1f : 0.f;
  }
  addBlock(a, 70, 40, 4, 2.0f);
  addBlock(b, 10, 8, 4, 6.0f);
  const auto crops = cli::largestDifferences(ref, {&a, &b}, 3, 8);
  ASSERT_EQ(crops.size(), 3u);
  auto covers = [](const cli::CropWindow& c, int x, int y) {
    return c.x <= x && x + 4 <= c.x + c.w && c.y <= y && y + 4 <= c.y + c.h;
  };
  EXPECT_TRUE(covers(crops[0], 70, 40) || covers(crops[0], 10, 8));
  EXPECT_TRUE(covers(crops[1], 70, 40) || covers(crops[1], 10, 8));
  EXPECT_FALSE(covers(crops[0], 70, 40) && covers(crops[1], 70, 40));
  for (size_t i = 0; i < crops.size(); ++i)
    for (size_t j = i + 1; j < crops.size(); ++j)
      EXPECT_TRUE(crops[i].x + 8 <= crops[j].x || crops[j].x + 8 <= crops[i].x ||
                  crops[i].y + 8 <= crops[j].y || crops[j].y + 8 <= crops[i].y);
  // Identical images have nothing to show.
  EXPECT_TRUE(cli::largestDifferences(ref, {&ref}, 3, 8).empty());
  EXPECT_EQ(cli::defaultCropSide(256, 144), 18);
  EXPECT_EQ(cli::defaultCropSide(32, 32), 8);
  EXPECT_EQ(cli::defaultCropSide(4, 40), 4);
}

TEST(ReportTitle, NamesTheSceneNotThePath) {
  EXPECT_EQ(cli::sceneNameOf("/a/b/veach-mis/scene.xml"), "veach-mis");
  EXPECT_EQ(cli::sceneNameOf("../shared/scenes/cornell-box/TungstenRender.exr"), "cornell-box");
  EXPECT_EQ(cli::sceneNameOf("/tmp/x/my-render.exr"), "my-render");
}

TEST_F(Cli, ReportOpensInHeadlessChromium) {
  // A wide image: its panes must be wide too.
  const std::string scene = cornell + " -D resx=48 -D resy=24 -q";
  const std::string ref = out("ref.exr"), noisy = out("noisy.exr"), filtered = out("f.exr");
  ASSERT_EQ(kiln("render " + scene + " --spp 256 -o " + ref).code, 0);
  ASSERT_EQ(kiln("render " + scene + " --spp 4 -o " + noisy).code, 0);
  ASSERT_EQ(kiln("reconstruct " + noisy + " --filter nlmeans -q -o " + filtered).code, 0);
  const std::string report = out("report");
  const CliResult r = kiln("compare --ref " + ref + " " + noisy + " " + filtered +
                           " --crop 4,4,12,12 --report " + report);
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path page = fs::path(report) / "index.html";
  ASSERT_TRUE(fs::exists(page));

  ASSERT_EQ(std::system("command -v chromium >/dev/null"), 0)
      << "chromium is not installed; run tools/setup";
  const std::string profile = out("chromium-profile");
  const std::string base =
      "chromium --headless --no-sandbox --disable-gpu --user-data-dir=" + profile +
      " --enable-logging=stderr --v=0 ";
  const std::string dom = out("dom.html"), log = out("chromium.log");
  ASSERT_EQ(
      std::system((base + "--dump-dom file://" + page.string() + " >" + dom + " 2>" + log).c_str()),
      0);
  const std::string html = readFile(dom), messages = readFile(log);
  EXPECT_NE(html.find("id=\"status\">loaded 3 images<"), std::string::npos)
      << "the page did not draw every image:\n"
      << html.substr(0, 2000);
  EXPECT_NE(html.find("<h1>kiln compare: cornell-box</h1>"), std::string::npos);
  EXPECT_NE(html.find("width: 320px; height: 160px;"), std::string::npos)
      << "a 48x24 image's pane is not 2:1";
  EXPECT_NE(html.find("whole-image relMSE"), std::string::npos);
  EXPECT_NE(html.find("Metrics, on the crop 4,4 12"), std::string::npos);
  EXPECT_NE(html.find("--crop: pixels 4,4, 12"), std::string::npos);
  EXPECT_NE(html.find("largest difference 1: pixels"), std::string::npos);
  EXPECT_NE(html.find(": crop relMSE "), std::string::npos);
  // Chromium prints every console message (log, warning, error, uncaught
  // exception) as a CONSOLE line; the page logs nothing when it works.
  EXPECT_EQ(messages.find("CONSOLE"), std::string::npos) << messages;
  EXPECT_EQ(messages.find("Uncaught"), std::string::npos) << messages;

  const fs::path artefacts = fs::path(KILN_BINARY).parent_path().parent_path() / "test-artifacts";
  fs::create_directories(artefacts);
  const fs::path shot = artefacts / "report.png";
  fs::remove(shot);
  ASSERT_EQ(std::system((base + "--hide-scrollbars --window-size=1400,2000 --screenshot=" +
                         shot.string() + " file://" + page.string() + " >/dev/null 2>&1")
                            .c_str()),
            0);
  ASSERT_TRUE(fs::exists(shot));
  EXPECT_GT(fs::file_size(shot), 20000u) << "the screenshot looks empty";
}

TEST_F(Cli, ReportRejectsImagesOfOtherSizes) {
  const std::string a = out("a.exr"), b = out("b.exr");
  ASSERT_EQ(kiln("render " + cornell + " -D resx=16 -D resy=16 -q --spp 2 -o " + a).code, 0);
  ASSERT_EQ(kiln("render " + cornell + " -D resx=8 -D resy=8 -q --spp 2 -o " + b).code, 0);
  // b is compared against a downsampled reference, but the page shows one size.
  const CliResult r = kiln("compare --ref " + a + " " + a + " " + b + " --report " + out("rep"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("one size"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out("rep") + "/index.html"));
}

}  // namespace
}  // namespace kiln::test
