// `kiln render`: scene in, multi-layer EXR of per-pixel statistics out.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "cache/debug_aovs.h"
#include "pipeline/adaptive_render.h"
#include "pipeline/cache_options.h"
#include "pipeline/defines.h"
#include "pipeline/film_state.h"
#include "reconstruct/filters/filter_io.h"
#include "render/core/error.h"
#include "render/core/progress.h"
#include "render/film/checkpoint.h"
#include "render/film/sample_map.h"
#include "render/integrators/renderer.h"
#include "render/io/image_io.h"
#include "tools/commands.h"
#include "tools/option_groups.h"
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
  // Adaptive sampling, fused or staged.
  bool adaptive = false;
  double budget = 0, targetError = 0;
  std::string sampleMap, accumulate;
  AdaptiveArgs adapt;
  // Checkpoints.
  std::string resume;
  double checkpointEvery = 0;
  // Scale-out: one disjoint part of the samples.
  std::string shard;  // "I/N"
  int64_t samplesFrom = -1, samplesTo = -1;
  // Irradiance cache.
  bool irradianceCache = false;
  std::string cacheFile;
  CacheArgs cache;
};

void checkArguments(const RenderArgs& a) {
  if (a.adaptive && (!a.sampleMap.empty() || !a.accumulate.empty()))
    throw Error(
        "--adaptive renders every pass itself; --sample-map and --accumulate are the staged "
        "alternative (kiln adapt, then kiln render --sample-map). Use one or the other");
  if (!a.adaptive && (a.budget > 0 || a.targetError > 0))
    throw Error("--budget and --target-error need --adaptive");
  if (!a.resume.empty() && (a.adaptive || !a.sampleMap.empty() || !a.accumulate.empty()))
    throw Error(
        "--resume continues a uniform render from its checkpoint; it does not combine with "
        "--adaptive, --sample-map or --accumulate");
  if (a.checkpointEvery > 0 && a.adaptive)
    throw Error("--checkpoint-every is for uniform renders; an adaptive render cannot resume");
  if (!a.samples.empty() && (!a.resume.empty() || a.checkpointEvery > 0))
    throw Error("--samples keeps samples in memory only; it does not combine with checkpoints");
  if (a.adaptive && !a.samples.empty())
    throw Error("--samples keeps every sample of a uniform render; drop it with --adaptive");
  const bool range = a.samplesFrom >= 0 || a.samplesTo >= 0;
  if (!a.shard.empty() && range)
    throw Error("--shard and --samples-from/--samples-to both choose the samples; use one");
  if ((!a.shard.empty() || range) && a.adaptive)
    throw Error(
        "--adaptive renders every pass in one process; a farm adapts between rounds with kiln "
        "adapt and --sample-map ... --shard I/N (or kiln farm submit --rounds)");
  if (range && !a.sampleMap.empty())
    throw Error(
        "--samples-from/--samples-to are for uniform renders; with --sample-map use --shard");
  if (range && !a.accumulate.empty())
    throw Error("--samples-from/--samples-to start where you say; drop --accumulate");
  if ((!a.shard.empty() || range) && !a.resume.empty())
    throw Error("--resume continues the shard its checkpoint holds; drop --shard/--samples-from");
  checkErrorEstimator(a.adapt.settings.estimator);
}

struct ShardSpec {
  bool active = false;
  int index = 0, count = 1;
  uint64_t from = 0, to = 0;  // a uniform range
  std::string label;          // "I/N" or "A-B", the film's part
};

ShardSpec shardSpec(const RenderArgs& a, int spp) {
  ShardSpec s;
  if (!a.shard.empty()) {
    const size_t slash = a.shard.find('/');
    try {
      size_t used = 0;
      if (slash == std::string::npos) throw std::invalid_argument("no slash");
      s.index = std::stoi(a.shard.substr(0, slash), &used);
      if (used != slash) throw std::invalid_argument("index");
      const std::string n = a.shard.substr(slash + 1);
      s.count = std::stoi(n, &used);
      if (used != n.size()) throw std::invalid_argument("count");
    } catch (const std::logic_error&) {
      throw Error("--shard " + a.shard + ": expected I/N, e.g. --shard 0/4 (shards 0 to N-1)");
    }
    if (s.count < 1 || s.index < 0 || s.index >= s.count)
      throw Error("--shard " + a.shard + ": I must be 0 to N-1 and N at least 1");
    s.active = true;
    s.from = uint64_t(spp) * uint64_t(s.index) / uint64_t(s.count);
    s.to = uint64_t(spp) * uint64_t(s.index + 1) / uint64_t(s.count);
    s.label = a.shard;
  } else if (a.samplesFrom >= 0 || a.samplesTo >= 0) {
    s.active = true;
    s.from = a.samplesFrom >= 0 ? uint64_t(a.samplesFrom) : 0;
    s.to = a.samplesTo >= 0 ? uint64_t(a.samplesTo) : uint64_t(spp);
    if (s.to <= s.from)
      throw Error("--samples-from " + std::to_string(s.from) + " --samples-to " +
                  std::to_string(s.to) + ": the range is empty; the end must exceed the start");
    if (s.to - s.from > kMaxPixelSamples)
      throw Error("a sample range holds at most 2^24 samples per pixel");
    s.label = std::to_string(s.from) + "-" + std::to_string(s.to);
  }
  return s;
}

// What a film continued with --accumulate was rendered with; each must match.
struct FilmOrigin {
  std::string sampler, integrator;
  uint64_t seed = 0;
  int samplerSpp = 0;
  double maxDepth = 0;
};

FilmOrigin originOf(const Image& img, const std::string& path) {
  auto get = [&](const std::string& k) -> const std::string& {
    auto it = img.metadata.find("kiln:" + k);
    if (it == img.metadata.end())
      throw Error(path, 0,
                  "has no kiln:" + k +
                      " attribute, so it cannot be continued; render it with "
                      "this kiln's render command");
    return it->second;
  };
  FilmOrigin o;
  try {
    o.sampler = get("sampler");
    o.integrator = get("integrator");
    o.seed = std::stoull(get("seed"));
    o.samplerSpp = std::stoi(get("samplerSpp"));
    o.maxDepth = std::stod(get("maxDepth"));
  } catch (const std::logic_error&) {
    throw Error(path, 0, "has a malformed kiln: attribute (seed, samplerSpp or maxDepth)");
  }
  return o;
}

void runRender(const RenderArgs& a) {
  // First, so that Ctrl-C during scene loading already means "stop and keep".
  const std::atomic<bool>& interrupted = installInterruptHandler();
  checkArguments(a);
  // Fail on an unwritable output before spending time on the render.
  checkWritable(a.output);
  if (!a.png.empty()) checkWritable(a.png);
  if (!a.samples.empty()) checkWritable(a.samples);
  if (!a.filter.empty()) createFilter(a.filter);  // an unknown name fails before rendering
  AdaptiveSettings adaptive = a.adapt.settings;
  if (!a.filter.empty()) {
    adaptive.filter = a.filter;
    adaptive.filterParams = a.filterParams;
  }
  SampleMap map;
  if (!a.sampleMap.empty()) map = readSampleMap(a.sampleMap);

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

  // --integrator ic (or --irradiance-cache, or a cache file): path tracing
  // whose first diffuse bounce reads the irradiance cache.
  const bool useCache =
      scene->integratorType() == "ic" || a.irradianceCache || !a.cacheFile.empty();
  std::unique_ptr<Integrator> integrator;
  IrradianceCacheIntegrator* ic = nullptr;
  if (useCache) {
    auto c = createCacheIntegrator(scene->integratorNode());
    ic = c.get();
    integrator = std::move(c);
  } else {
    integrator = createIntegrator(scene->integratorType(), scene->integratorNode());
  }
  if (a.rrThreshold > 0) {
    integrator->rr.mode = RussianRoulette::Mode::Threshold;
    integrator->rr.threshold = float(a.rrThreshold);
    if (ic) ic->path().rr = integrator->rr;
  }
  const int w = scene->width(), h = scene->height();
  auto sizeError = [&](const std::string& path, int fw, int fh) {
    if (fw != w || fh != h)
      throw Error(path, 0,
                  "is " + std::to_string(fw) + "x" + std::to_string(fh) + " but " + a.scene +
                      " renders " + std::to_string(w) + "x" + std::to_string(h) +
                      "; pass the same -D resx/resy as before");
  };

  // Sampler: its name, seed and pattern size continue an accumulated film's.
  std::string samplerName = a.sampler.empty() ? scene->samplerName() : a.sampler;
  uint64_t seed = a.seed >= 0 ? uint64_t(a.seed) : scene->samplerSeed();
  int patternSpp = a.adaptive ? initialSpp(a.budget > 0 ? a.budget : scene->spp()) : scene->spp();
  int targetSpp = scene->spp();
  Film film;
  auto mismatch = [&](const std::string& path, const std::string& what, const std::string& was,
                      const std::string& now, const std::string& fix) {
    if (was != now)
      throw Error(path, 0,
                  "was rendered with " + what + " " + was + ", not " + now +
                      "; continuing it must use the same (" + fix + ")");
  };
  // The same checks for a film continued from an EXR or a checkpoint.
  auto continueFrom = [&](const std::string& path, const FilmOrigin& o) {
    if (!a.sampler.empty()) mismatch(path, "sampler", o.sampler, a.sampler, "drop --sampler");
    if (a.seed >= 0)
      mismatch(path, "seed", std::to_string(o.seed), std::to_string(a.seed), "drop --seed");
    mismatch(path, "integrator", o.integrator, integrator->name(), "the same --integrator");
    mismatch(path, "max_depth", std::to_string(int(o.maxDepth)),
             std::to_string(integrator->maxDepth), "the same -D max_depth");
    samplerName = o.sampler;
    seed = o.seed;
    patternSpp = o.samplerSpp;
  };
  std::vector<uint32_t> remaining;  // per pixel, when resuming
  std::string resumedPart;          // the shard a checkpoint holds
  bool accumulatedExact = false;    // --accumulate read the film's exact state
  if (!a.resume.empty()) {
    Checkpoint c = readCheckpoint(a.resume);
    resumedPart = c.info.part;
    sizeError(a.resume, c.film.width(), c.film.height());
    continueFrom(a.resume, {c.info.sampler, c.info.integrator, c.info.seed, c.info.patternSpp,
                            double(c.info.maxDepth)});
    targetSpp = a.spp > 0 ? a.spp : c.info.targetSpp;
    film = std::move(c.film);
    remaining.resize(size_t(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const uint64_t t = film.taken(x, y);
        remaining[size_t(y) * w + x] = t < uint64_t(targetSpp) ? uint32_t(targetSpp - t) : 0u;
      }
  } else if (!a.accumulate.empty()) {
    const Image prior = readImage(a.accumulate);
    sizeError(a.accumulate, prior.width, prior.height);
    continueFrom(a.accumulate, originOf(prior, a.accumulate));
    LoadedFilm loaded = loadFilm(prior, a.accumulate, false);
    film = std::move(loaded.film);
    accumulatedExact = loaded.exact;
  } else {
    // Refuse, before allocating, a film this machine cannot hold.
    const double pixels = double(w) * h;
    const double bytes =
        pixels * double(Film::kBytesPerPixel) +
        (a.samples.empty() ? 0.0 : pixels * scene->spp() * sizeof(Film::StoredSample));
    const double ram = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
    if (ram > 0 && bytes > 0.8 * ram)
      throw Error(a.scene, 0,
                  "the film needs " + std::to_string(int(bytes / (1 << 30))) + " GiB (" +
                      std::to_string(Film::kBytesPerPixel) + " bytes per pixel" +
                      (a.samples.empty() ? "" : " plus the kept samples") +
                      "), more than this machine's " + std::to_string(int(ram / (1 << 30))) +
                      " GiB allows; lower the resolution (-D resx=... -D resy=...)" +
                      (a.samples.empty() ? "" : " or drop --samples"));
    film = Film(w, h, !a.samples.empty());
  }
  if (!a.sampleMap.empty()) {
    sizeError(a.sampleMap, map.width, map.height);
    const uint64_t taken = film.takenSamples();
    if (map.filmSamples != taken)
      throw Error(a.sampleMap, 0,
                  "was planned for a film of " + std::to_string(map.filmSamples) +
                      " samples, but " + (a.accumulate.empty() ? "a new film" : a.accumulate) +
                      " has " + std::to_string(taken) +
                      "; run kiln adapt on the film you accumulate into");
    uint32_t most = 0;
    for (uint32_t c : map.samples) most = std::max(most, c);
    checkSampleCounts(film, most, a.sampleMap);
  } else if (!a.accumulate.empty()) {
    checkSampleCounts(film, uint64_t(scene->spp()), a.accumulate);
  }
  // A shard holds only its own samples: uniformly [from, to) of every pixel,
  // or its I-th of N share of each pixel's count in the sample map, after the
  // samples of the film it continues.
  const ShardSpec shard = shardSpec(a, targetSpp);
  std::vector<uint32_t> shardCounts;
  if (shard.active && !a.sampleMap.empty()) {
    Film part(w, h);
    shardCounts.resize(size_t(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * w + x;
        const uint64_t c = map.samples[i];
        const uint64_t lo = c * shard.index / shard.count, hi = c * (shard.index + 1) / shard.count;
        part.setFirst(x, y, film.taken(x, y) + lo);
        shardCounts[i] = uint32_t(hi - lo);
      }
    film = std::move(part);
  } else if (shard.active) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) film.setFirst(x, y, shard.from);
  }
  const std::string part = shard.active ? shard.label : resumedPart;
  // The exact state goes beside the EXR for every part of a render, and for a
  // film continued from one, so that kiln merge and the next round stay exact.
  const bool writeState = !part.empty() || accumulatedExact;
  auto sampler = createSampler(samplerName, seed, patternSpp);

  PreparedCache cache;
  if (ic) {
    const int budget =
        a.adaptive ? int(std::ceil(a.budget > 0 ? a.budget : scene->spp())) : targetSpp;
    const CacheFileInfo info =
        cacheInfoFor(*scene, a.scene, ov.defines, ic->maxDepth, budget, seed);
    cache = prepareCache(*scene, *ic, a.cache, a.cacheFile, info, a.threads,
                         !a.quiet && Progress::stderrIsTerminal(), &interrupted);
    if (interrupted.load())
      throw Interrupted("interrupted while priming the irradiance cache; nothing was written");
  }

  // The metadata of the EXR, for the film as it stands.
  auto metadataOf = [&](const Film& f, double seconds) {
    RenderMetadata meta;
    meta.numbers["spp"] = double(f.takenSamples()) / (double(w) * h);
    meta.numbers["samplerSpp"] = patternSpp;
    meta.numbers["seconds"] = seconds;
    meta.numbers["rejectedSamples"] = double(f.rejectedSamples());
    meta.numbers["maxDepth"] = integrator->maxDepth;
    meta.strings["seed"] = std::to_string(seed);
    meta.strings["integrator"] = integrator->name();
    meta.strings["sampler"] = sampler->name();
    meta.strings["rfilter"] = scene->pixelFilter().name();
    meta.strings["filter"] = "none";
    meta.strings["version"] = KILN_VERSION;
    meta.strings["scene"] = std::filesystem::absolute(a.scene).string();
    if (!part.empty()) meta.strings["part"] = part;
    if (shard.active && a.sampleMap.empty()) {
      meta.numbers["samplesFrom"] = double(shard.from);
      meta.numbers["samplesTo"] = double(shard.to);
    }
    return meta;
  };
  // A checkpoint is the EXR so far plus OUT.ckpt with the exact state.
  const std::string checkpointPath = a.output + ".ckpt";
  // A uniform shard's checkpoint resumes up to the end of its range.
  const CheckpointInfo checkpointInfo{
      seed,
      shard.active && a.sampleMap.empty() ? int(shard.to) : targetSpp,
      patternSpp,
      integrator->maxDepth,
      sampler->name(),
      integrator->name(),
      std::filesystem::absolute(a.scene).string(),
      sceneIdentity(a.scene, ov.defines, w, h, integrator->maxDepth),
      accumulatedExact && part.empty() ? "accumulated" : part};
  const auto renderStart = std::chrono::steady_clock::now();
  auto saveCheckpoint = [&](const Film& f) {
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - renderStart).count();
    writeFilmEXR(f, a.output, metadataOf(f, secs));
    writeCheckpoint(f, checkpointInfo, checkpointPath);
  };

  RenderOptions opt;
  opt.spp = shard.active && a.sampleMap.empty() ? int(shard.to - shard.from) : targetSpp;
  opt.threads = a.threads;
  opt.timeLimit = a.timeLimit;
  opt.progress = !a.quiet && Progress::stderrIsTerminal();
  opt.cancel = &interrupted;
  if (!a.sampleMap.empty()) opt.samplesPerPixel = &map.samples;
  if (!a.resume.empty()) opt.samplesPerPixel = &remaining;
  if (!shardCounts.empty()) opt.samplesPerPixel = &shardCounts;
  if (a.checkpointEvery > 0) {
    opt.checkpointEvery = a.checkpointEvery;
    opt.checkpoint = saveCheckpoint;
  }
  RenderStats st;
  AdaptiveRun run;
  if (a.adaptive) {
    run =
        renderAdaptive(*scene, *integrator, *sampler, film, a.budget > 0 ? a.budget : scene->spp(),
                       a.targetError, adaptive, opt, a.scene, true);
    st = run.stats;
  } else {
    st = renderFilm(*scene, *integrator, *sampler, film, opt);
  }

  RenderMetadata meta = metadataOf(film, st.seconds);
  if (writeState)
    writeFilmState(film, checkpointInfo, a.output, meta);
  else
    removeFilmState(a.output);
  const double averageSpp = meta.numbers["spp"];
  CacheAovs cacheAovs;
  if (ic) {
    cacheAovs = cacheDebugAovs(*scene, *ic, seed, a.threads);
    meta.numbers["cacheRecords"] = double(cache.cache->records().size());
    meta.numbers["cachePrimingSeconds"] = cache.priming.seconds;
    meta.numbers["cacheFallbackRate"] = cacheAovs.fallbackRate;
    meta.numbers["cacheKappa"] = cache.cache->settings().kappa;
    meta.strings["cacheSource"] = a.cacheFile.empty() ? "primed" : a.cacheFile;
  }
  if (a.adaptive) {
    meta.strings["adaptiveError"] = adaptive.estimator;
    meta.numbers["estimatedRelMSE"] = meanError(run.finalEstimate.error);
  }
  Image img = filmToImage(film, meta);
  if (ic) {
    Plane aovs(cacheAovs.width, cacheAovs.height, int(kCacheAovNames.size()));
    aovs.data = cacheAovs.data;
    setChannels(img, kCacheAovNames, aovs);
  }
  if (a.filter.empty()) {
    if (a.adaptive) setChannels(img, {"error"}, run.finalEstimate.error);
    writeImageEXR(img.data, img.width, img.height, img.channels, a.output, meta);
    if (!a.png.empty()) writeFilmPNG(film, a.png, float(a.exposure));
  } else {
    // Fused reconstruction: the same filter `kiln reconstruct` runs, on the
    // Film in memory; the EXR keeps every statistic and adds error.R/G/B. An
    // adaptive run whose estimate already filtered the final film reuses it.
    FilterResult r;
    if (a.adaptive && adaptive.estimator == "filtered") {
      r.color = run.finalEstimate.filtered;
      r.error = run.finalEstimate.mse;
      r.warnings = run.finalEstimate.warnings;
      r.seconds = run.finalEstimate.filterSeconds;
    } else {
      r = runFilter(img, a.filter, a.filterParams, a.output);
    }
    for (const auto& warn : r.warnings) std::fprintf(stderr, "kiln: warning: %s\n", warn.c_str());
    writeFilteredEXR(
        img, r.color, r.error, a.output,
        {{"kiln:filter", a.filter}, {"kiln:filterSeconds", std::to_string(r.seconds)}});
    if (!a.png.empty())
      writeRGBPNG(r.color.data, r.color.width, r.color.height, a.png, float(a.exposure));
    std::printf("kiln render: filtered with %s in %.3f s\n", a.filter.c_str(), r.seconds);
  }
  if (!a.samples.empty()) writeSamplesDeepEXR(film, a.samples, meta);
  // A uniform render that stopped short can be resumed; a finished one leaves
  // no stale checkpoint behind.
  const bool resumable = !a.adaptive && a.sampleMap.empty() && a.accumulate.empty();
  if (resumable && st.stoppedEarly) {
    writeCheckpoint(film, checkpointInfo, checkpointPath);
  } else if (resumable) {
    std::error_code ec;
    std::filesystem::remove(checkpointPath, ec);
  }

  const double secs = std::max(st.seconds, 1e-9);
  std::printf(
      "kiln render: %dx%d, %.4g spp%s, %s, %.2f s, %.3g samples/s, %.3g rays/s, %llu NaN/Inf "
      "samples dropped -> %s\n",
      film.width(), film.height(), averageSpp, st.stoppedEarly ? " (stopped early)" : "",
      integrator->name().c_str(), st.seconds, double(st.samples) / secs, double(st.rays) / secs,
      (unsigned long long)st.rejected, a.output.c_str());
  if (st.mltNormalisation > 0) {
    const std::string what = st.mltPilotSpp > 0 ? "the mean of L w, w from a " +
                                                      std::to_string(st.mltPilotSpp) + "-spp pilot"
                                                : "mean image luminance";
    std::printf(
        "kiln render: %s normalisation b (%s) %.6g +- %.2g from the bootstrap and large steps; "
        "the passes were scaled by %.6g on average\n",
        integrator->name().c_str(), what.c_str(), st.mltNormalisation, st.mltNormalisationError,
        st.mltPassNormalisation);
  }
  if (ic)
    std::printf(
        "kiln render: irradiance cache: %zu records (%s), kappa %.3g, fallback to path tracing "
        "at %.2f%% of diffuse lookups\n",
        cache.cache->records().size(),
        cache.loaded ? ("loaded from " + a.cacheFile).c_str()
                     : ("primed in " + std::to_string(cache.priming.seconds) + " s").c_str(),
        double(cache.cache->settings().kappa), 100 * cacheAovs.fallbackRate);
  if (a.adaptive)
    std::printf("kiln render: adaptive (%s), estimated relMSE %.4g%s\n", adaptive.estimator.c_str(),
                meanError(run.finalEstimate.error),
                a.targetError > 0 ? (run.targetMet ? " (target met)" : " (target not met)") : "");
  if (st.stoppedEarly && !a.adaptive && a.sampleMap.empty() && st.completedSpp < scene->spp())
    std::fprintf(stderr, "kiln: warning: stopped after %d of %d spp; some pixels have more\n",
                 st.completedSpp, scene->spp());
  else if (st.stoppedEarly)
    std::fprintf(stderr, "kiln: warning: stopped early at %.4g spp on average\n", averageSpp);
  if (resumable && st.stoppedEarly)
    std::fprintf(stderr, "kiln: resume with: kiln render %s --resume %s -o %s\n", a.scene.c_str(),
                 checkpointPath.c_str(), a.output.c_str());
  if (interrupted.load())
    throw Interrupted("interrupted; " + a.output + " holds what was rendered");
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
  const std::string names = joinNames(integratorNames());
  cmd->add_option("--integrator", args->integrator,
                  "Estimator: " + names +
                      ", ic (path tracing with the irradiance cache at the first diffuse bounce); "
                      "overrides the scene's integrator type");
  cmd->add_flag("--irradiance-cache", args->irradianceCache, "The same as --integrator ic");
  cmd->add_option("--cache", args->cacheFile,
                  "Use this irradiance cache (from kiln cache build) instead of priming one; "
                  "implies --integrator ic");
  addCacheOptions(cmd, args->cache, true);
  const std::string snames = joinNames(samplerNames());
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
  const std::string fnames = joinNames(filterNames());
  cmd->add_option("--filter", args->filter,
                  "Reconstruct in the same process with this filter (" + fnames +
                      "); the EXR then holds the filtered R,G,B and error.R/G/B");
  cmd->add_option("--param", args->filterParams, "Parameter key=value for --filter (repeatable)");
  cmd->add_flag("--adaptive", args->adaptive,
                "Adaptive sampling: a uniform first pass, then passes that double the average "
                "spp up to --budget, each putting samples where the estimated error is");
  cmd->add_option("--budget", args->budget,
                  "Average spp an adaptive render ends at (default: --spp or the scene's)")
      ->check(CLI::Range(1.0, double(1 << 24)));
  cmd->add_option("--target-error", args->targetError,
                  "Stop an adaptive render once its estimated relMSE is at most this")
      ->check(CLI::PositiveNumber);
  addAdaptiveOptions(cmd, args->adapt, false);
  cmd->add_option("--sample-map", args->sampleMap,
                  "Take each pixel's sample count from this map (written by kiln adapt)");
  cmd->add_option("--accumulate", args->accumulate,
                  "Add the new samples to this earlier render's statistics (its sampler, seed "
                  "and sample indices continue)");
  cmd->add_option("--checkpoint-every", args->checkpointEvery,
                  "Every this many seconds, write the EXR so far and OUT.ckpt (the exact state), "
                  "so a killed render loses at most this much")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--resume", args->resume,
                  "Continue an interrupted uniform render from its OUT.ckpt, bitwise as if it "
                  "had not stopped");
  cmd->add_option("--shard", args->shard,
                  "Render only the I-th of N disjoint parts of the samples (I = 0..N-1): samples "
                  "[I*spp/N, (I+1)*spp/N) of every pixel, or with --sample-map its I-th share of "
                  "each pixel's count; also writes OUT.kfilm, the exact state kiln merge reads");
  cmd->add_option("--samples-from", args->samplesFrom,
                  "Render only sample indices from this one (with --samples-to; default 0)")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 40));
  cmd->add_option("--samples-to", args->samplesTo,
                  "... up to, not including, this one (default: --spp or the scene's)")
      ->check(CLI::Range(int64_t(1), int64_t(1) << 40));
  cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
  cmd->callback([args] { runRender(*args); });
}

}  // namespace kiln::cli
