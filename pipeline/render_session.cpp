#include "pipeline/render_session.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "cache/debug_aovs.h"
#include "pipeline/film_state.h"
#include "pipeline/version.h"
#include "reconstruct/filters/filter_io.h"
#include "render/core/error.h"
#include "render/film/checkpoint.h"
#include "render/film/sample_map.h"
#include "render/integrators/renderer.h"
#include "render/io/image_io.h"
#include "render/scene/scene_sources.h"

namespace kiln {

namespace {

void warn(const std::string& message) {
  std::fprintf(stderr, "kiln: warning: %s\n", message.c_str());
}

struct ShardSpec {
  bool active = false;
  int index = 0, count = 1;
  uint64_t from = 0, to = 0;  // a uniform range
  std::string label;          // "I/N" or "A-B", the film's part
};

ShardSpec parseShard(const std::string& shard) {
  ShardSpec s;
  const size_t slash = shard.find('/');
  try {
    size_t used = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    s.index = std::stoi(shard.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("index");
    const std::string n = shard.substr(slash + 1);
    s.count = std::stoi(n, &used);
    if (used != n.size()) throw std::invalid_argument("count");
  } catch (const std::logic_error&) {
    throw Error("--shard " + shard + ": expected I/N, e.g. --shard 0/4 (shards 0 to N-1)");
  }
  if (s.count < 1 || s.index < 0 || s.index >= s.count)
    throw Error("--shard " + shard + ": I must be 0 to N-1 and N at least 1");
  s.active = true;
  s.label = shard;
  return s;
}

ShardSpec shardSpec(const RenderRequest& r, int spp) {
  ShardSpec s;
  if (!r.shard.empty()) {
    s = parseShard(r.shard);
    s.from = uint64_t(spp) * uint64_t(s.index) / uint64_t(s.count);
    s.to = uint64_t(spp) * uint64_t(s.index + 1) / uint64_t(s.count);
  } else if (r.samplesFrom >= 0 || r.samplesTo >= 0) {
    s.active = true;
    s.from = r.samplesFrom >= 0 ? uint64_t(r.samplesFrom) : 0;
    s.to = r.samplesTo >= 0 ? uint64_t(r.samplesTo) : uint64_t(spp);
    if (s.to <= s.from)
      throw Error("--samples-from " + std::to_string(s.from) + " --samples-to " +
                  std::to_string(s.to) + ": the range is empty; the end must exceed the start");
    if (s.to - s.from > kMaxPixelSamples)
      throw Error("a sample range holds at most 2^24 samples per pixel");
    s.label = std::to_string(s.from) + "-" + std::to_string(s.to);
  }
  return s;
}

// What a film continued with --accumulate or --resume was rendered with;
// each must match.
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

void refuseMismatch(const std::string& path, const std::string& what, const std::string& was,
                    const std::string& now, const std::string& fix) {
  if (was != now)
    throw Error(path, 0,
                "was rendered with " + what + " " + was + ", not " + now +
                    "; continuing it must use the same (" + fix + ")");
}

// The request's renderer and its state, built step by step by run().
class RenderSession {
 public:
  RenderSession(const RenderRequest& r, const std::atomic<bool>* cancel) : r_(r), cancel_(cancel) {}
  RenderReport run();

 private:
  void checkOutputs() const;
  void loadScene();
  void makeIntegrator();
  void continueFrom(const std::string& path, const FilmOrigin& o);
  void refuseOtherSources(const std::string& path, const Image& img) const;
  void makeFilm();
  void newFilm();
  void checkSampleMap();
  void applyShard();
  bool plainRender() const;
  void retireIfPlain();
  void prepareIrradianceCache();
  RenderMetadata metadataOf(const Film& f, double seconds) const;
  RenderOptions renderOptions();
  void render();
  void writeOutputs();
  void writeFiltered(const Image& img);
  void finishCheckpoint();
  bool interrupted() const { return cancel_ && cancel_->load(); }

  const RenderRequest& r_;
  const std::atomic<bool>* cancel_;
  RenderReport report_;
  AdaptiveSettings adaptive_;
  SampleMap map_;
  std::unique_ptr<Scene> scene_;
  std::vector<SourceFile> sources_;  // what the scene is made of, for stale inputs
  std::unique_ptr<Integrator> integrator_;
  IrradianceCacheIntegrator* ic_ = nullptr;
  int w_ = 0, h_ = 0;
  // The sampler's name, seed and pattern size; a continued film's own.
  std::string samplerName_;
  uint64_t seed_ = 0;
  int patternSpp_ = 0, targetSpp_ = 0;
  Film film_;
  std::vector<uint32_t> remaining_;  // per pixel, when resuming
  std::string resumedPart_;          // the shard a checkpoint holds
  bool accumulatedExact_ = false;    // --accumulate read the film's exact state
  ShardSpec shard_;
  std::vector<uint32_t> shardCounts_;
  std::string part_;
  std::unique_ptr<Sampler> sampler_;
  PreparedCache cache_;
  CheckpointInfo checkpointInfo_;
  std::string checkpointPath_;
  std::chrono::steady_clock::time_point renderStart_;
  AdaptiveRun run_;
};

void RenderSession::checkOutputs() const {
  // Fail on an unwritable output before spending time on the render.
  checkWritable(r_.output);
  if (!r_.png.empty()) checkWritable(r_.png);
  if (!r_.samples.empty()) checkWritable(r_.samples);
  if (!r_.filter.empty()) createFilter(r_.filter);  // an unknown name fails before rendering
  checkErrorEstimator(r_.adaptiveSettings.estimator);
}

void RenderSession::loadScene() {
  SceneOverrides ov;
  ov.defines = r_.defines;
  ov.spp = r_.spp;
  ov.rfilter = r_.rfilter;
  ov.integrator = r_.integrator;
  scene_ = Scene::load(r_.scene, ov);
  sources_ = sceneSources(r_.scene, r_.defines);
  for (const std::string& w : scene_->warnings()) warn(w);
  if (scene_->degenerateTriangles() > 0)
    warn(r_.scene + ": skipped " + std::to_string(scene_->degenerateTriangles()) +
         " degenerate triangles");
  if (scene_->lightCount() == 0)
    warn(r_.scene + ": the scene has no emitters; the image will be black");
  w_ = scene_->width();
  h_ = scene_->height();
}

void RenderSession::makeIntegrator() {
  // --integrator ic (or --irradiance-cache, or a cache file): path tracing
  // whose first diffuse bounce reads the irradiance cache.
  const bool useCache =
      scene_->integratorType() == "ic" || r_.irradianceCache || !r_.cacheFile.empty();
  if (useCache) {
    auto c = createCacheIntegrator(scene_->integratorNode());
    ic_ = c.get();
    integrator_ = std::move(c);
  } else {
    integrator_ = createIntegrator(scene_->integratorType(), scene_->integratorNode());
  }
  if (r_.rrThreshold > 0) {
    integrator_->rr.mode = RussianRoulette::Mode::Threshold;
    integrator_->rr.threshold = float(r_.rrThreshold);
    if (ic_) ic_->path().rr = integrator_->rr;
  }
}

void RenderSession::continueFrom(const std::string& path, const FilmOrigin& o) {
  if (!r_.sampler.empty()) refuseMismatch(path, "sampler", o.sampler, r_.sampler, "drop --sampler");
  if (r_.seed >= 0)
    refuseMismatch(path, "seed", std::to_string(o.seed), std::to_string(r_.seed), "drop --seed");
  refuseMismatch(path, "integrator", o.integrator, integrator_->name(), "the same --integrator");
  refuseMismatch(path, "max_depth", std::to_string(int(o.maxDepth)),
                 std::to_string(integrator_->maxDepth), "the same -D max_depth");
  samplerName_ = o.sampler;
  seed_ = o.seed;
  patternSpp_ = o.samplerSpp;
}

// A film made from other scene contents (an OBJ edited since, say) is not
// continued: its samples would mix two scenes. Files from before Kiln
// recorded kiln:sources are taken as they are.
void RenderSession::refuseOtherSources(const std::string& path, const Image& img) const {
  auto it = img.metadata.find("kiln:sources");
  if (it == img.metadata.end()) return;
  const std::string changed = sourcesChanged(parseManifest(it->second), sources_);
  if (!changed.empty())
    throw Error(path, 0,
                "was rendered from other contents of the scene: " + changed +
                    " since; render it again rather than continue it");
}

void RenderSession::makeFilm() {
  auto sizeError = [&](const std::string& path, int fw, int fh) {
    if (fw != w_ || fh != h_)
      throw Error(path, 0,
                  "is " + std::to_string(fw) + "x" + std::to_string(fh) + " but " + r_.scene +
                      " renders " + std::to_string(w_) + "x" + std::to_string(h_) +
                      "; pass the same -D resx/resy as before");
  };
  samplerName_ = r_.sampler.empty() ? scene_->samplerName() : r_.sampler;
  seed_ = r_.seed >= 0 ? uint64_t(r_.seed) : scene_->samplerSeed();
  patternSpp_ = r_.adaptive ? initialSpp(r_.budget > 0 ? r_.budget : scene_->spp()) : scene_->spp();
  targetSpp_ = scene_->spp();
  if (!r_.sampleMap.empty()) {
    map_ = readSampleMap(r_.sampleMap);
    sizeError(r_.sampleMap, map_.width, map_.height);
  }
  if (!r_.resume.empty()) {
    Checkpoint c = readCheckpoint(r_.resume);
    resumedPart_ = c.info.part;
    sizeError(r_.resume, c.film.width(), c.film.height());
    continueFrom(r_.resume, {c.info.sampler, c.info.integrator, c.info.seed, c.info.patternSpp,
                             double(c.info.maxDepth)});
    if (c.info.sceneIdentity !=
        sceneIdentity(sources_, r_.defines, w_, h_, integrator_->maxDepth)) {
      // The EXR a checkpoint is written beside (OUT.ckpt's OUT) names what
      // changed, if it is there.
      const std::string suffix = ".ckpt", &ck = r_.resume;
      if (ck.size() > suffix.size() && ck.ends_with(suffix)) {
        const std::string exr = ck.substr(0, ck.size() - suffix.size());
        if (std::filesystem::exists(exr)) refuseOtherSources(ck, readImage(exr));
      }
      throw Error(r_.resume, 0,
                  "was made from another scene, other -D parameters or other contents of a file "
                  "the scene reads; render again rather than resume");
    }
    targetSpp_ = r_.spp > 0 ? r_.spp : c.info.targetSpp;
    film_ = std::move(c.film);
    remaining_.resize(size_t(w_) * h_);
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x) {
        const uint64_t t = film_.taken(x, y);
        remaining_[size_t(y) * w_ + x] = t < uint64_t(targetSpp_) ? uint32_t(targetSpp_ - t) : 0u;
      }
  } else if (!r_.accumulate.empty()) {
    const Image prior = readImage(r_.accumulate);
    sizeError(r_.accumulate, prior.width, prior.height);
    refuseOtherSources(r_.accumulate, prior);
    continueFrom(r_.accumulate, originOf(prior, r_.accumulate));
    LoadedFilm loaded = loadFilm(prior, r_.accumulate, false);
    film_ = std::move(loaded.film);
    accumulatedExact_ = loaded.exact;
  } else {
    newFilm();
  }
}

void RenderSession::newFilm() {
  // Refuse, before allocating, a film this machine cannot hold. A plain
  // render's film retires its pixels (retireIfPlain), and takes the records'
  // memory instead of the sums' (the sums' pages are never touched).
  const double pixels = double(w_) * h_;
  const bool keep = !r_.samples.empty();
  const size_t perPixel = plainRender() ? Film::retiringBytesPerPixel(filmRecordFormat().channels)
                                        : Film::kBytesPerPixel;
  const double bytes = pixels * double(perPixel) +
                       (keep ? pixels * scene_->spp() * sizeof(Film::StoredSample) : 0.0);
  const double ram = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (ram > 0 && bytes > 0.8 * ram)
    throw Error(r_.scene, 0,
                "the film needs " + std::to_string(int(bytes / (1 << 30))) + " GiB (" +
                    std::to_string(perPixel) + " bytes per pixel" +
                    (keep ? " plus the kept samples" : "") + "), more than this machine's " +
                    std::to_string(int(ram / (1 << 30))) +
                    " GiB allows; lower the resolution (-D resx=... -D resy=...)" +
                    (keep ? " or drop --samples" : ""));
  film_ = Film(w_, h_, keep);
}

void RenderSession::checkSampleMap() {
  if (!r_.sampleMap.empty()) {
    const uint64_t taken = film_.takenSamples();
    if (map_.filmSamples != taken)
      throw Error(r_.sampleMap, 0,
                  "was planned for a film of " + std::to_string(map_.filmSamples) +
                      " samples, but " + (r_.accumulate.empty() ? "a new film" : r_.accumulate) +
                      " has " + std::to_string(taken) +
                      "; run kiln adapt on the film you accumulate into");
    uint32_t most = 0;
    for (uint32_t c : map_.samples) most = std::max(most, c);
    checkSampleCounts(film_, most, r_.sampleMap);
  } else if (!r_.accumulate.empty()) {
    checkSampleCounts(film_, uint64_t(scene_->spp()), r_.accumulate);
  }
}

// A shard holds only its own samples: uniformly [from, to) of every pixel,
// or its I-th of N share of each pixel's count in the sample map, after the
// samples of the film it continues.
void RenderSession::applyShard() {
  shard_ = shardSpec(r_, targetSpp_);
  if (shard_.active && !r_.sampleMap.empty()) {
    Film part(w_, h_);
    shardCounts_.resize(size_t(w_) * h_);
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x) {
        const size_t i = size_t(y) * w_ + x;
        const uint64_t c = map_.samples[i];
        const uint64_t lo = c * shard_.index / shard_.count,
                       hi = c * (shard_.index + 1) / shard_.count;
        part.setFirst(x, y, film_.taken(x, y) + lo);
        shardCounts_[i] = uint32_t(hi - lo);
      }
    film_ = std::move(part);
  } else if (shard_.active) {
    for (int y = 0; y < h_; ++y)
      for (int x = 0; x < w_; ++x) film_.setFirst(x, y, shard_.from);
  }
  part_ = shard_.active ? shard_.label : resumedPart_;
}

// A plain render (one whole film, every pixel the scene's spp, no time limit
// or periodic checkpoints, nothing kept beyond its EXR) needs a pixel's exact
// sums only while the pixel takes samples: the film retires each tile's
// block once the tile is done (Film::startRetiring), which bounds its memory
// by the EXR's floats rather than the sums. The image is the same.
bool RenderSession::plainRender() const {
  return !r_.adaptive && r_.sampleMap.empty() && r_.resume.empty() && r_.accumulate.empty() &&
         r_.shard.empty() && r_.samplesFrom < 0 && r_.samplesTo < 0 && r_.samples.empty() &&
         r_.checkpointEvery <= 0 && r_.timeLimit <= 0 && integrator_->retiresTiles();
}

void RenderSession::retireIfPlain() {
  if (plainRender() && film_.blank()) film_.startRetiring(filmRecordFormat());
}

void RenderSession::prepareIrradianceCache() {
  if (!ic_) return;
  const int budget =
      r_.adaptive ? int(std::ceil(r_.budget > 0 ? r_.budget : scene_->spp())) : targetSpp_;
  const CacheFileInfo info =
      cacheInfoFor(*scene_, r_.scene, r_.defines, ic_->maxDepth, budget, seed_);
  cache_ =
      prepareCache(*scene_, *ic_, r_.cache, r_.cacheFile, info, r_.threads, r_.progress, cancel_);
  if (interrupted())
    throw Interrupted("interrupted while priming the irradiance cache; nothing was written");
}

// The metadata of the EXR, for the film as it stands.
RenderMetadata RenderSession::metadataOf(const Film& f, double seconds) const {
  RenderMetadata meta;
  meta.numbers["spp"] = double(f.takenSamples()) / (double(w_) * h_);
  meta.numbers["samplerSpp"] = patternSpp_;
  meta.numbers["seconds"] = seconds;
  meta.numbers["rejectedSamples"] = double(f.rejectedSamples());
  meta.numbers["maxDepth"] = integrator_->maxDepth;
  meta.strings["seed"] = std::to_string(seed_);
  meta.strings["integrator"] = integrator_->name();
  meta.strings["sampler"] = sampler_->name();
  meta.strings["rfilter"] = scene_->pixelFilter().name();
  meta.strings["filter"] = "none";
  meta.strings["version"] = KILN_VERSION;
  meta.strings["scene"] = std::filesystem::absolute(r_.scene).string();
  meta.strings["sources"] = sourcesManifest(sources_);
  if (!part_.empty()) meta.strings["part"] = part_;
  if (shard_.active && r_.sampleMap.empty()) {
    meta.numbers["samplesFrom"] = double(shard_.from);
    meta.numbers["samplesTo"] = double(shard_.to);
  }
  return meta;
}

RenderOptions RenderSession::renderOptions() {
  RenderOptions opt;
  const bool uniformShard = shard_.active && r_.sampleMap.empty();
  opt.spp = uniformShard ? int(shard_.to - shard_.from) : targetSpp_;
  opt.threads = r_.threads;
  opt.timeLimit = r_.timeLimit;
  opt.progress = r_.progress;
  opt.cancel = cancel_;
  if (!r_.sampleMap.empty()) opt.samplesPerPixel = &map_.samples;
  if (!r_.resume.empty()) opt.samplesPerPixel = &remaining_;
  if (!shardCounts_.empty()) opt.samplesPerPixel = &shardCounts_;
  if (r_.checkpointEvery > 0) {
    // A checkpoint is the EXR so far plus OUT.ckpt with the exact state.
    opt.checkpointEvery = r_.checkpointEvery;
    opt.checkpoint = [this](const Film& f) {
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - renderStart_).count();
      writeFilmEXR(f, r_.output, metadataOf(f, secs));
      writeCheckpoint(f, checkpointInfo_, checkpointPath_);
    };
  }
  return opt;
}

void RenderSession::render() {
  sampler_ = createSampler(samplerName_, seed_, patternSpp_);
  prepareIrradianceCache();
  checkpointPath_ = r_.output + ".ckpt";
  // A uniform shard's checkpoint resumes up to the end of its range.
  checkpointInfo_ = {seed_,
                     shard_.active && r_.sampleMap.empty() ? int(shard_.to) : targetSpp_,
                     patternSpp_,
                     integrator_->maxDepth,
                     sampler_->name(),
                     integrator_->name(),
                     std::filesystem::absolute(r_.scene).string(),
                     sceneIdentity(sources_, r_.defines, w_, h_, integrator_->maxDepth),
                     accumulatedExact_ && part_.empty() ? "accumulated" : part_};
  renderStart_ = std::chrono::steady_clock::now();
  const RenderOptions opt = renderOptions();
  if (r_.adaptive) {
    run_ = renderAdaptive(*scene_, *integrator_, *sampler_, film_,
                          r_.budget > 0 ? r_.budget : scene_->spp(), r_.targetError, adaptive_, opt,
                          r_.scene, true);
    report_.stats = run_.stats;
  } else {
    report_.stats = renderFilm(*scene_, *integrator_, *sampler_, film_, opt);
  }
}

void RenderSession::writeOutputs() {
  RenderMetadata meta = metadataOf(film_, report_.stats.seconds);
  // The exact state goes beside the EXR for every part of a render, and for a
  // film continued from one, so that kiln merge and the next round stay exact.
  if (!part_.empty() || accumulatedExact_)
    writeFilmState(film_, checkpointInfo_, r_.output, meta);
  else
    removeFilmState(r_.output);
  report_.averageSpp = meta.numbers["spp"];
  CacheAovs cacheAovs;
  if (ic_) {
    cacheAovs = cacheDebugAovs(*scene_, *ic_, seed_, r_.threads);
    meta.numbers["cacheRecords"] = double(cache_.cache->records().size());
    meta.numbers["cachePrimingSeconds"] = cache_.priming.seconds;
    meta.numbers["cacheFallbackRate"] = cacheAovs.fallbackRate;
    meta.numbers["cacheKappa"] = cache_.cache->settings().kappa;
    meta.strings["cacheSource"] = r_.cacheFile.empty() ? "primed" : r_.cacheFile;
    report_.cache = true;
    report_.cacheLoaded = cache_.loaded;
    report_.cacheRecords = cache_.cache->records().size();
    report_.cacheKappa = cache_.cache->settings().kappa;
    report_.cachePrimingSeconds = cache_.priming.seconds;
    report_.cacheFallbackRate = cacheAovs.fallbackRate;
  }
  if (r_.adaptive) {
    report_.adaptive = true;
    report_.adaptiveError = adaptive_.estimator;
    report_.estimatedRelMSE = meanError(run_.finalEstimate.error);
    report_.targetMet = run_.targetMet;
    meta.strings["adaptiveError"] = report_.adaptiveError;
    meta.numbers["estimatedRelMSE"] = report_.estimatedRelMSE;
  }
  if (r_.filter.empty()) {
    // Streamed from the film: the whole image of floats is never held.
    std::vector<ExtraChannels> extra;
    if (ic_) extra.push_back({kCacheAovNames, cacheAovs.data});
    if (r_.adaptive) extra.push_back({{"error"}, run_.finalEstimate.error.data});
    writeFilmEXR(film_, r_.output, meta, extra);
    if (!r_.png.empty()) writeFilmPNG(film_, r_.png, float(r_.exposure));
  } else {
    Image img = filmToImage(film_, meta);
    if (ic_) {
      Plane aovs(cacheAovs.width, cacheAovs.height, int(kCacheAovNames.size()));
      aovs.data.assign(cacheAovs.data.begin(), cacheAovs.data.end());
      setChannels(img, kCacheAovNames, aovs);
    }
    writeFiltered(img);
  }
  if (!r_.samples.empty()) writeSamplesDeepEXR(film_, r_.samples, meta);
}

// Fused reconstruction: the same filter `kiln reconstruct` runs, on the Film
// in memory; the EXR keeps every statistic and adds error.R/G/B. An adaptive
// run whose estimate already filtered the final film reuses it.
void RenderSession::writeFiltered(const Image& img) {
  FilterResult f;
  if (r_.adaptive && adaptive_.estimator == "filtered") {
    f.color = run_.finalEstimate.filtered;
    f.error = run_.finalEstimate.mse;
    f.warnings = run_.finalEstimate.warnings;
    f.seconds = run_.finalEstimate.filterSeconds;
  } else {
    f = runFilter(img, r_.filter, r_.filterParams, r_.output);
  }
  for (const auto& message : f.warnings) warn(message);
  writeFilteredEXR(img, f.color, f.error, r_.output,
                   {{"kiln:filter", r_.filter}, {"kiln:filterSeconds", std::to_string(f.seconds)}});
  if (!r_.png.empty())
    writeRGBPNG(f.color.data, f.color.width, f.color.height, r_.png, float(r_.exposure));
  report_.filter = r_.filter;
  report_.filterSeconds = f.seconds;
}

// A uniform render that stopped short can be resumed; a finished one leaves
// no stale checkpoint behind.
void RenderSession::finishCheckpoint() {
  const bool resumable = !r_.adaptive && r_.sampleMap.empty() && r_.accumulate.empty();
  if (resumable && report_.stats.stoppedEarly) {
    writeCheckpoint(film_, checkpointInfo_, checkpointPath_);
    report_.checkpoint = checkpointPath_;
  } else if (resumable) {
    std::error_code ec;
    std::filesystem::remove(checkpointPath_, ec);
  }
}

RenderReport RenderSession::run() {
  checkOutputs();
  adaptive_ = r_.adaptiveSettings;
  if (!r_.filter.empty()) {
    adaptive_.filter = r_.filter;
    adaptive_.filterParams = r_.filterParams;
  }
  loadScene();
  makeIntegrator();
  makeFilm();
  checkSampleMap();
  applyShard();
  retireIfPlain();
  render();
  writeOutputs();
  finishCheckpoint();
  report_.tileByTile = film_.retiring();
  report_.width = w_;
  report_.height = h_;
  report_.sceneSpp = scene_->spp();
  report_.integrator = integrator_->name();
  return report_;
}

}  // namespace

RenderReport renderScene(const RenderRequest& request, const std::atomic<bool>* cancel) {
  return RenderSession(request, cancel).run();
}

}  // namespace kiln
