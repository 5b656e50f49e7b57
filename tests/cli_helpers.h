// Running the `kiln` binary as a user would, for the end-to-end tests: its
// exit code and output, and a fixture with a scratch folder per test.
#pragma once

#include <gtest/gtest.h>

#include <sys/types.h>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

namespace kiln::test {

struct CliResult {
  int code;
  std::string output;  // stdout and stderr
};

// Runs `kiln ARGS` (through the shell, with `env` such as "VAR=value" set for
// it); code 128 when it did not exit normally.
CliResult kiln(const std::string& args, const std::string& env = "");

// Starts `kiln ARGS...` without waiting (stdout and stderr inherited).
pid_t spawnKiln(const std::vector<std::string>& args);
// Waits for it; its exit code, or 128 + the signal that ended it.
int waitKiln(pid_t pid);

class Cli : public testing::Test {
 protected:
  void SetUp() override;
  std::string write(const std::string& name, const std::string& text);
  std::string out(const std::string& name) const { return (dir / name).string(); }
  // `kiln ARGS -o never.exr` must fail with "kiln: error: " and every part in
  // its output, and leave no output or temporary file behind.
  void expectFailure(const std::string& args, std::initializer_list<std::string> parts);
  std::filesystem::path dir;
  const std::string cornell = std::string(KILN_SOURCE_DIR) + "/data/cornell-box.xml";
};

}  // namespace kiln::test
