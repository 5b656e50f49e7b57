// `kiln bench speed`: what a user waits for, measured as whole kiln
// processes (this binary, run as a child): start-up, each sampler's time and
// error at equal samples, and a large render's process against its render.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "bench/bench.h"
#include "bench/child_process.h"
#include "render/core/error.h"
#include "render/samplers/sampler.h"

namespace kiln::cli {

namespace {

// Runs `kiln ARGS` (this binary) to its end; throws when it fails.
ChildRun runKiln(const std::vector<std::string>& args) {
  ChildRun r = runProgram("/proc/self/exe", args);
  if (r.status != 0) {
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

// Blender's Cycles on the same scene, samples and threads, through
// peers/cycles_render.py; its render call is timed, not Blender's start-up.
// A scene the script cannot translate, or no Blender, is reported and skipped.
void runCycles(const BenchSpeedArgs& a, const std::string& out, const BenchScene& bs,
               double bestKiln) {
  std::vector<std::string> args = {"-b",
                                   "--factory-startup",
                                   "--python-exit-code",
                                   "2",
                                   "-noaudio",
                                   "--python",
                                   std::string(KILN_PEERS_DIR) + "/cycles_render.py",
                                   "--",
                                   a.scene,
                                   out,
                                   std::to_string(a.spp),
                                   std::to_string(a.threads),
                                   "1"};
  args.insert(args.end(), a.defines.begin(), a.defines.end());
  const ChildRun r = runProgram(a.blender, args);
  if (r.status == -1 && r.output.empty()) {
    std::printf("  cycles: not run (cannot start %s; Debian: apt-get install blender)\n",
                a.blender.c_str());
    return;
  }
  const size_t err = r.output.find("cycles_render: error: ");
  if (r.status != 0 || err != std::string::npos) {
    const std::string why =
        err == std::string::npos ? r.output : r.output.substr(err, r.output.find('\n', err) - err);
    std::printf("  cycles: not run: %s\n", why.c_str());
    return;
  }
  const double seconds = numberAfter(r.output, "cycles: render call,", a.blender);
  const double e = relMSE(rgbOf(readImageChannels(out, {"R", "G", "B"}), out), bs.reference);
  const size_t v = r.output.find("Blender ");
  const std::string version =
      v == std::string::npos ? "Blender" : r.output.substr(v, r.output.find('\n', v) - v);
  std::printf("  %-12s %9.3f %12.4g %12.1f   (%s's Cycles, PMJ; its render call alone)\n", "cycles",
              seconds, e, 1 / (e * seconds), version.c_str());
  std::printf("  kiln's best efficiency / Cycles': %.2fx\n", bestKiln * e * seconds);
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
  double bestKiln = 0;
  for (const std::string& s : samplerNames()) {
    const std::string out = tmp + "-" + s + ".exr";
    const ChildRun r = runKiln(withScene({"render", "--rfilter", "box", "--spp",
                                          std::to_string(a.spp), "--sampler", s, "-q", "-o", out}));
    const double e = relMSE(rgbOf(readImageChannels(out, {"R", "G", "B"}), out), bs.reference);
    std::printf("  %-12s %9.3f %12.4g %12.1f\n", s.c_str(), r.seconds, e, 1 / (e * r.seconds));
    bestKiln = std::max(bestKiln, 1 / (e * r.seconds));
  }
  if (a.blender != "none") runCycles(a, tmp + "-cycles.exr", bs, bestKiln);

  // A large film: the whole process against its own render, and its memory.
  const std::string side = std::to_string(a.side);
  const std::string big = tmp + "-" + side + ".exr";
  const ChildRun tiny = runKiln(small);
  // The render's own time varies between whole runs on this machine kind
  // (docs/speed.md), so each figure is the median of --repeats runs.
  std::vector<double> processes, renders, ratios;
  double peak = 0;
  for (int i = 0; i < a.repeats; ++i) {
    const ChildRun large = runKiln(
        withScene({"render", "-D", "resx=" + side, "-D", "resy=" + side, "--spp", "1", "-o", big}));
    // Whatever the scene's integrator: "WxH, 1 spp, NAME, SECONDS s".
    const double render = stageSeconds(large.output, "spp");
    processes.push_back(large.seconds);
    renders.push_back(render);
    ratios.push_back(large.seconds / render);
    peak = std::max(peak, large.peakBytes);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double pixels = double(a.side) * a.side - 64.0 * 64.0;
  std::printf("\n%sx%s at 1 spp (medians of %d runs)\n", side.c_str(), side.c_str(), a.repeats);
  std::printf(
      "  render process %.2f s, of it rendering %.2f s; process/render %.2fx (%.2f-%.2fx)\n",
      median(processes), median(renders), median(ratios),
      *std::min_element(ratios.begin(), ratios.end()),
      *std::max_element(ratios.begin(), ratios.end()));
  std::printf("  memory: %.0f bytes per pixel (peak RSS minus the 64x64 render's)\n",
              (peak - tiny.peakBytes) / pixels);
  const ChildRun rec = runKiln({"reconstruct", big, "--filter", "box", "-o", tmp + "-box.exr"});
  const double filtering = stageSeconds(rec.output, "box");
  std::printf("  reconstruct --filter box process %.2f s, of it filtering %.2f s: %.2fx\n",
              rec.seconds, filtering, rec.seconds / filtering);
  for (const char* f : {"-64.exr", "-box.exr", "-cycles.exr"}) fs::remove(tmp + f);
  fs::remove(big);
  for (const std::string& s : samplerNames()) fs::remove(tmp + "-" + s + ".exr");
}

}  // namespace kiln::cli
