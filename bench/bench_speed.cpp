// `kiln bench speed`: what a user waits for, measured as whole kiln
// processes (this binary, run as a child): start-up, each sampler's time and
// error at equal samples, and a large render's process against its render.
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "bench/bench.h"
#include "render/core/error.h"
#include "render/samplers/sampler.h"

extern char** environ;

namespace kiln::cli {

namespace {

struct Run {
  double seconds = 0;    // wall time of the whole process
  double peakBytes = 0;  // its peak resident memory
  std::string output;    // stdout and stderr
};

// Runs `kiln ARGS` to its end; throws when it fails.
Run runKiln(const std::vector<std::string>& args) {
  std::vector<std::string> all = {"/proc/self/exe"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : all) argv.push_back(s.data());
  argv.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) throw Error("bench speed: cannot make a pipe");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw Error("bench speed: cannot start kiln");
  }
  Run r;
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) r.output.append(buf, size_t(n));
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.peakBytes = double(usage.ru_maxrss) * 1024.0;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd;
    for (const std::string& a : args) cmd += " " + a;
    throw Error("bench speed: kiln" + cmd + " failed:\n" + r.output);
  }
  return r;
}

// The median wall time of `repeats` runs.
double medianSeconds(const std::vector<std::string>& args, int repeats) {
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) t.push_back(runKiln(args).seconds);
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// The seconds a stage's summary line gives for its own work: the first
// number after "AFTER, " that " s" ends ("1 spp, bdpt, 2.69 s" after "spp",
// "box, 2048x2048, 1.596 s" after "box").
double stageSeconds(const std::string& output, const std::string& after) {
  size_t at = output.find(after + ", ");
  while (at != std::string::npos) {
    const size_t begin = output.find_first_of("0123456789", at);
    const size_t end = output.find_first_not_of("0123456789.", begin);
    if (begin == std::string::npos || end == std::string::npos) break;
    if (output.compare(end, 2, " s") == 0) return std::stod(output.substr(begin, end - begin));
    at = end;
  }
  throw Error("bench speed: no time after '" + after + "' in:\n" + output);
}

}  // namespace

void runBenchSpeed(const BenchSpeedArgs& a) {
  namespace fs = std::filesystem;
  fs::create_directories(a.folder);
  const std::string tmp = (fs::path(a.folder) / "speed").string();
  const std::vector<std::string> threads =
      a.threads > 0 ? std::vector<std::string>{"--threads", std::to_string(a.threads)}
                    : std::vector<std::string>{};
  auto withScene = [&](std::vector<std::string> args) {
    args.insert(args.begin() + 1, a.scene);
    for (const std::string& d : a.defines) args.insert(args.begin() + 2, {"-D", d});
    args.insert(args.end(), threads.begin(), threads.end());
    return args;
  };

  std::printf("start-up (median of %d whole processes)\n", a.repeats);
  std::printf("  kiln --help                      %8.1f ms\n",
              1e3 * medianSeconds({"--help"}, a.repeats));
  const std::vector<std::string> small = withScene(
      {"render", "-D", "resx=64", "-D", "resy=64", "--spp", "1", "-q", "-o", tmp + "-64.exr"});
  std::printf("  kiln render, 64x64 at 1 spp      %8.1f ms\n\n",
              1e3 * medianSeconds(small, a.repeats));

  // Every sampler at equal samples, against the scene's reference.
  const BenchScene bs = loadBenchScene(a);
  std::printf("samplers at %d spp, %dx%d, whole process\n", a.spp, bs.scene->width(),
              bs.scene->height());
  std::printf("  %-12s %9s %12s %12s\n", "sampler", "seconds", "relMSE", "1/(relMSE*s)");
  for (const std::string& s : samplerNames()) {
    const std::string out = tmp + "-" + s + ".exr";
    const Run r = runKiln(withScene({"render", "--rfilter", "box", "--spp", std::to_string(a.spp),
                                     "--sampler", s, "-q", "-o", out}));
    const double e = relMSE(rgbOf(readImage(out), out), bs.reference);
    std::printf("  %-12s %9.3f %12.4g %12.1f\n", s.c_str(), r.seconds, e, 1 / (e * r.seconds));
  }

  // A large film: the whole process against its own render, and its memory.
  const std::string side = std::to_string(a.side);
  const std::string big = tmp + "-" + side + ".exr";
  const Run tiny = runKiln(small);
  const Run large = runKiln(
      withScene({"render", "-D", "resx=" + side, "-D", "resy=" + side, "--spp", "1", "-o", big}));
  // Whatever the scene's integrator: "WxH, 1 spp, NAME, SECONDS s".
  const double render = stageSeconds(large.output, "spp");
  const double pixels = double(a.side) * a.side - 64.0 * 64.0;
  std::printf("\n%sx%s at 1 spp\n", side.c_str(), side.c_str());
  std::printf("  render process %.2f s, of it rendering %.2f s: %.2fx\n", large.seconds, render,
              large.seconds / render);
  std::printf("  memory: %.0f bytes per pixel (peak RSS minus the 64x64 render's)\n",
              (large.peakBytes - tiny.peakBytes) / pixels);
  const Run rec = runKiln({"reconstruct", big, "--filter", "box", "-o", tmp + "-box.exr"});
  const double filtering = stageSeconds(rec.output, "box");
  std::printf("  reconstruct --filter box process %.2f s, of it filtering %.2f s: %.2fx\n",
              rec.seconds, filtering, rec.seconds / filtering);
  for (const char* f : {"-64.exr", "-box.exr"}) fs::remove(tmp + f);
  fs::remove(big);
  for (const std::string& s : samplerNames()) fs::remove(tmp + "-" + s + ".exr");
}

}  // namespace kiln::cli
