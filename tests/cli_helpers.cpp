#include "tests/cli_helpers.h"

#include <spawn.h>
#include <sys/wait.h>

extern char** environ;
#include <array>
#include <cstdio>
#include <fstream>

namespace kiln::test {

namespace fs = std::filesystem;

CliResult kiln(const std::string& args, const std::string& env) {
  const std::string cmd = env + (env.empty() ? "" : " ") + KILN_BINARY + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, out};
}

pid_t spawnKiln(const std::vector<std::string>& args) {
  std::vector<std::string> all = {KILN_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, KILN_BINARY, nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
}

int waitKiln(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 255;
}

void Cli::SetUp() {
  dir = fs::path(testing::TempDir()) /
        ("kiln_cli_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::remove_all(dir);
  fs::create_directories(dir);
}

std::string Cli::write(const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

void Cli::expectFailure(const std::string& args, std::initializer_list<std::string> parts) {
  const std::string o = out("never.exr");
  const CliResult r = kiln(args + " -o " + o);
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("kiln: error: "), std::string::npos) << r.output;
  for (const std::string& p : parts)
    EXPECT_NE(r.output.find(p), std::string::npos) << "output lacks \"" << p << "\":\n" << r.output;
  EXPECT_FALSE(fs::exists(o)) << "output left behind for: " << args;
  EXPECT_FALSE(fs::exists(o + ".kfilm")) << "state left behind for: " << args;
  for (auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace kiln::test
