// `kiln render` as a library: a scene rendered into a film (uniform or
// adaptive; new, resumed from a checkpoint or accumulated onto an earlier
// film; whole or one shard of the samples; with or without the irradiance
// cache) and written as the EXR with its exact state, checkpoints, PNG, deep
// samples and fused reconstruction. The CLI drives it; so can the benches
// and tests. What it prints is the CLI's: run() returns a report.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/adaptive_render.h"
#include "pipeline/cache_options.h"

namespace kiln {

// Thrown after work interrupted by SIGINT/SIGTERM has written what it had.
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RenderRequest {
  std::string scene, output;
  std::string png, samples;  // optional extra outputs
  double exposure = 0;       // stops, for png
  // Overrides of the scene's own settings; empty or 0 keeps the scene's.
  std::map<std::string, std::string> defines;
  std::string integrator, sampler, rfilter;
  int spp = 0;
  int64_t seed = -1;
  double rrThreshold = 0;  // > 0: the threshold Russian roulette
  int threads = 0;
  double timeLimit = 0;
  bool progress = false;
  // Fused reconstruction.
  std::string filter;
  std::vector<std::string> filterParams;
  // Adaptive sampling in this process, or one staged pass of it.
  bool adaptive = false;
  double budget = 0, targetError = 0;
  AdaptiveSettings adaptiveSettings;
  std::string sampleMap, accumulate;
  // Checkpoints.
  std::string resume;
  double checkpointEvery = 0;
  // Scale-out: one disjoint part of the samples.
  std::string shard;  // "I/N"
  int64_t samplesFrom = -1, samplesTo = -1;
  // The irradiance cache.
  bool irradianceCache = false;
  std::string cacheFile;
  CacheArgs cache;
};

// What the render did, for the summary a caller prints.
struct RenderReport {
  int width = 0, height = 0;
  double averageSpp = 0;
  int sceneSpp = 0;
  std::string integrator;
  RenderStats stats;
  // Fused reconstruction.
  std::string filter;
  double filterSeconds = 0;
  // The irradiance cache.
  bool cache = false, cacheLoaded = false;
  size_t cacheRecords = 0;
  double cacheKappa = 0, cachePrimingSeconds = 0, cacheFallbackRate = 0;
  // Adaptive sampling.
  bool adaptive = false, targetMet = false;
  std::string adaptiveError;
  double estimatedRelMSE = 0;
  // Set when a uniform render stopped short and left a checkpoint.
  std::string checkpoint;
  // The render took its tiles one by one to their full spp (a plain render,
  // whose film retires them).
  bool tileByTile = false;
};

// Throws kiln::Error, naming the file, for anything wrong with the request
// or its inputs, before any output is written; and Interrupted once a
// cancelled render has written what it had.
RenderReport renderScene(const RenderRequest& request, const std::atomic<bool>* cancel);

}  // namespace kiln
