// The bad-input corpus (tests/corpus/cases.tsv): every malformed scene, mesh,
// image, sample map, checkpoint and command line gives its expected message
// and exit code, never a crash (exit codes of 128 and above mean a signal),
// and leaves no output or temporary file behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/cli_helpers.h"

namespace kiln::test {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string name, fragment, args;
  int code = 0;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

std::string corpusDir() {
  return std::string(KILN_SOURCE_DIR) + "/tests/corpus";
}

std::vector<Case> loadCases() {
  std::ifstream in(corpusDir() + "/cases.tsv");
  std::vector<Case> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    Case c;
    std::string code;
    std::getline(s, c.name, '\t');
    std::getline(s, code, '\t');
    std::getline(s, c.fragment, '\t');
    std::getline(s, c.args);
    c.code = std::stoi(code);
    cases.push_back(c);
  }
  return cases;
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

class Corpus : public testing::TestWithParam<Case> {};

TEST_P(Corpus, GivesItsMessageAndExitCode) {
  const Case& c = GetParam();
  // One folder per case: ctest runs cases in parallel, and a case that succeeds
  // writes out.exr, which a failing case's "nothing left behind" check would see.
  std::string folder = "kiln_corpus_";
  for (char ch : c.name) folder += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  const fs::path dir = fs::path(testing::TempDir()) / folder;
  fs::create_directories(dir);
  const std::string o = (dir / "out.exr").string();
  fs::remove(o);
  const std::string args = replaceAll(replaceAll(c.args, "{c}", corpusDir()), "{out}", o);
  const CliResult r = kiln(args);
  EXPECT_EQ(r.code, c.code) << args << "\n" << r.output;
  EXPECT_LT(r.code, 128) << "crashed: " << args;
  EXPECT_NE(r.output.find(c.fragment), std::string::npos)
      << "output lacks \"" << c.fragment << "\":\n"
      << r.output;
  if (c.code != 0) {
    EXPECT_NE(r.output.find("kiln: error: "), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(o)) << "output left behind";
  }
  for (auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(BadInput, Corpus, testing::ValuesIn(loadCases()),
                         [](const testing::TestParamInfo<Case>& info) {
                           std::string n;
                           for (char ch : info.param.name) n += std::isalnum(ch) ? ch : '_';
                           return n;
                         });

TEST(CorpusSize, HoldsAtLeastFortyCases) {
  EXPECT_GE(loadCases().size(), 40u);
}

}  // namespace
}  // namespace kiln::test
