// `kiln render`: scene in, multi-layer EXR of per-pixel statistics out.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "error.h"
#include "filter_io.h"
#include "image_io.h"
#include "progress.h"
#include "renderer.h"
#include "version.h"

namespace kiln::cli {

namespace {

struct RenderArgs {
  std::string scene, output, png, samples, integrator, rfilter, sampler, filter;
  std::vector<std::string> filterParams;
  std::vector<std::string> defines;
  int spp = 0, threads = 0;
  int64_t seed = -1;
  double timeLimit = 0, rrThreshold = 0, exposure = 0;
  bool quiet = false;
};

void runRender(const RenderArgs& a) {
  // First, so that Ctrl-C during scene loading already means "stop and keep".
  const std::atomic<bool>& interrupted = installInterruptHandler();
  // Fail on an unwritable output before spending time on the render.
  checkWritable(a.output);
  if (!a.png.empty()) checkWritable(a.png);
  if (!a.samples.empty()) checkWritable(a.samples);
  if (!a.filter.empty()) createFilter(a.filter);  // an unknown name fails before rendering

  SceneOverrides ov;
  ov.defines = parseDefines(a.defines);
  ov.spp = a.spp;
  ov.rfilter = a.rfilter;
  ov.integrator = a.integrator;
  auto scene = Scene::load(a.scene, ov);
  for (const std::string& w : scene->warnings())
    std::fprintf(stderr, "kiln: warning: %s\n", w.c_str());
  if (scene->degenerateTriangles() > 0)
    std::fprintf(stderr, "kiln: warning: %s: skipped %zu degenerate triangles\n", a.scene.c_str(),
                 scene->degenerateTriangles());
  if (scene->lightCount() == 0)
    std::fprintf(stderr, "kiln: warning: %s: the scene has no emitters; the image will be black\n",
                 a.scene.c_str());

  auto integrator = createIntegrator(scene->integratorType(), scene->integratorNode());
  if (a.rrThreshold > 0) {
    integrator->rr.mode = RussianRoulette::Mode::Threshold;
    integrator->rr.threshold = float(a.rrThreshold);
  }
  const uint64_t seed = a.seed >= 0 ? uint64_t(a.seed) : scene->samplerSeed();
  auto sampler =
      createSampler(a.sampler.empty() ? scene->samplerName() : a.sampler, seed, scene->spp());

  // Refuse, before allocating, a film this machine cannot hold.
  const double pixels = double(scene->width()) * scene->height();
  const double bytes =
      pixels * (sizeof(PixelStats) + sizeof(uint32_t)) +
      (a.samples.empty() ? 0.0 : pixels * scene->spp() * sizeof(Film::StoredSample));
  const double ram = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (ram > 0 && bytes > 0.8 * ram)
    throw Error(a.scene, 0,
                "the film needs " + std::to_string(int(bytes / (1 << 30))) + " GiB (" +
                    std::to_string(int(sizeof(PixelStats) + sizeof(uint32_t))) +
                    " bytes per pixel" + (a.samples.empty() ? "" : " plus the kept samples") +
                    "), more than this machine's " + std::to_string(int(ram / (1 << 30))) +
                    " GiB allows; lower the resolution (-D resx=... -D resy=...)" +
                    (a.samples.empty() ? "" : " or drop --samples"));
  Film film(scene->width(), scene->height(), !a.samples.empty());
  RenderOptions opt;
  opt.spp = scene->spp();
  opt.threads = a.threads;
  opt.timeLimit = a.timeLimit;
  opt.progress = !a.quiet && Progress::stderrIsTerminal();
  opt.cancel = &interrupted;
  const RenderStats st = renderFilm(*scene, *integrator, *sampler, film, opt);

  RenderMetadata meta;
  meta.numbers["spp"] = st.completedSpp;
  meta.numbers["seconds"] = st.seconds;
  meta.numbers["seed"] = double(seed);
  meta.numbers["rejectedSamples"] = double(st.rejected);
  meta.numbers["maxDepth"] = integrator->maxDepth;
  meta.strings["integrator"] = integrator->name();
  meta.strings["sampler"] = sampler->name();
  meta.strings["rfilter"] = scene->pixelFilter().name();
  meta.strings["filter"] = "none";
  meta.strings["version"] = KILN_VERSION;
  meta.strings["scene"] = std::filesystem::absolute(a.scene).string();
  if (a.filter.empty()) {
    writeFilmEXR(film, a.output, meta);
    if (!a.png.empty()) writeFilmPNG(film, a.png, float(a.exposure));
  } else {
    // Fused reconstruction: the same filter `kiln reconstruct` runs, on the
    // Film in memory; the EXR keeps every statistic and adds error.R/G/B.
    const Image img = filmToImage(film, meta);
    const FilterResult r = runFilter(img, a.filter, a.filterParams, a.output);
    for (const auto& w : r.warnings) std::fprintf(stderr, "kiln: warning: %s\n", w.c_str());
    writeFilteredEXR(
        img, r.color, r.error, a.output,
        {{"kiln:filter", a.filter}, {"kiln:filterSeconds", std::to_string(r.seconds)}});
    if (!a.png.empty())
      writeRGBPNG(r.color.data, r.color.width, r.color.height, a.png, float(a.exposure));
    std::printf("kiln render: filtered with %s in %.3f s\n", a.filter.c_str(), r.seconds);
  }
  if (!a.samples.empty()) writeSamplesDeepEXR(film, a.samples, meta);

  const double secs = std::max(st.seconds, 1e-9);
  std::printf(
      "kiln render: %dx%d, %d spp%s, %s, %.2f s, %.3g samples/s, %.3g rays/s, %llu NaN/Inf "
      "samples dropped -> %s\n",
      film.width(), film.height(), st.completedSpp, st.stoppedEarly ? " (stopped early)" : "",
      integrator->name().c_str(), st.seconds, double(st.samples) / secs, double(st.rays) / secs,
      (unsigned long long)st.rejected, a.output.c_str());
  if (st.stoppedEarly && st.completedSpp < scene->spp())
    std::fprintf(stderr, "kiln: warning: stopped after %d of %d spp; some pixels have more\n",
                 st.completedSpp, scene->spp());
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render a Mitsuba 3 XML scene to a multi-layer EXR: beauty (R,G,B), variance of the mean, "
      "half buffers A/B, spp, and albedo/N/Z features with their own statistics.");
  cmd->add_option("scene", args->scene, "Scene file (Mitsuba 3 XML)")->required();
  cmd->add_option("-o,--output", args->output, "Output EXR path")->required();
  cmd->add_option("--spp", args->spp, "Samples per pixel (overrides the scene's sample_count)")
      ->check(CLI::Range(1, 1 << 24));
  std::string names;
  for (auto& n : integratorNames()) names += (names.empty() ? "" : ", ") + n;
  cmd->add_option("--integrator", args->integrator,
                  "Estimator: " + names + " (overrides the scene's integrator type)");
  std::string snames;
  for (auto& n : samplerNames()) snames += (snames.empty() ? "" : ", ") + n;
  cmd->add_option("--sampler", args->sampler,
                  "Sample pattern: " + snames + " (overrides the scene's sampler)");
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--seed", args->seed, "Random seed (default: the scene sampler's seed, 0)")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 62));
  cmd->add_option("-D", args->defines, "Set a scene parameter: -D name=value (repeatable)");
  cmd->add_option("--rfilter", args->rfilter, "Pixel filter: box, tent or gaussian (overrides)");
  cmd->add_option("--time-limit", args->timeLimit,
                  "Stop after this many seconds and write what was rendered")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--png", args->png, "Also write a tone-mapped sRGB PNG here");
  cmd->add_option("--exposure", args->exposure, "Exposure in stops for --png (default 0)");
  cmd->add_option("--samples", args->samples,
                  "Also write every sample as a deep EXR here (see README: per-sample stream)");
  cmd->add_option("--rr-threshold", args->rrThreshold,
                  "The lecture's Russian roulette: when the path weight drops below this, "
                  "continue with probability weight/threshold")
      ->check(CLI::PositiveNumber);
  std::string fnames;
  for (auto& n : filterNames()) fnames += (fnames.empty() ? "" : ", ") + n;
  cmd->add_option("--filter", args->filter,
                  "Reconstruct in the same process with this filter (" + fnames +
                      "); the EXR then holds the filtered R,G,B and error.R/G/B");
  cmd->add_option("--param", args->filterParams, "Parameter key=value for --filter (repeatable)");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
  cmd->callback([args] { runRender(*args); });
}

}  // namespace kiln::cli
