// `kiln compare --report`: the HTML page opens in headless Chromium (Debian's
// `chromium`, installed by tools/setup) with no console message, every image
// drawn, and a screenshot saved as a test artefact (build/test-artifacts/).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/cli_helpers.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST_F(Cli, ReportOpensInHeadlessChromium) {
  const std::string scene = cornell + " -D resx=32 -D resy=32 -q";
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
