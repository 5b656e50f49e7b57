// Every test process writes under a folder of its own, /tmp/kiln-tests-<pid>
// (testing::TempDir() reads TEST_TMPDIR), removed when the process ends: two
// suites run at once on one machine (the ordinary and the sanitizer builds)
// cannot delete or overwrite each other's files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

class OwnTempDir : public testing::Environment {
 public:
  void SetUp() override {
    dir_ = std::filesystem::path(testing::TempDir()) / ("kiln-tests-" + std::to_string(getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    setenv("TEST_TMPDIR", dir_.c_str(), 1);
  }
  void TearDown() override {
    unsetenv("TEST_TMPDIR");
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

 private:
  std::filesystem::path dir_;
};

[[maybe_unused]] testing::Environment* const kOwnTempDir =
    testing::AddGlobalTestEnvironment(new OwnTempDir);

}  // namespace
