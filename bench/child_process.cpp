#include "bench/child_process.h"

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>

#include "render/core/error.h"

extern char** environ;

namespace kiln::cli {

ChildRun runProgram(const std::string& program, const std::vector<std::string>& args) {
  std::vector<std::string> all = {program};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : all) argv.push_back(s.data());
  argv.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) throw Error("cannot make a pipe to run " + program);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid;
  const int rc = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  ChildRun r;
  if (rc != 0) {
    close(fds[0]);
    return r;
  }
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) r.output.append(buf, size_t(n));
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.peakBytes = double(usage.ru_maxrss) * 1024.0;
  if (WIFEXITED(status)) r.status = WEXITSTATUS(status);
  return r;
}

double numberAfter(const std::string& output, const std::string& label,
                   const std::string& program) {
  const size_t at = output.find(label);
  if (at != std::string::npos) {
    const size_t begin = output.find_first_not_of(' ', at + label.size());
    const size_t end = output.find_first_not_of("0123456789.", begin);
    if (begin != std::string::npos && end != begin)
      return std::stod(output.substr(begin, end - begin));
  }
  throw Error(program + " printed no number after \"" + label + "\":\n" + output);
}

}  // namespace kiln::cli
