// The benchmarks behind `kiln bench`: each prints its figures and is run by
// hand, never asserted.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/adaptive_render.h"
#include "pipeline/cache_options.h"
#include "pipeline/defines.h"
#include "reconstruct/metrics/metrics.h"
#include "render/scene/scene.h"

namespace kiln::cli {

// The reference a benchmark measures against: `reference` when it exists
// (box-downsampled when an integer multiple of the render), else the
// TungstenRender.exr beside the scene, else rendered now at `referenceSpp`
// (and written to `reference` when given).
RGBImage benchReference(const std::string& scenePath, const std::string& reference,
                        int referenceSpp, const Scene& scene, int threads);

// A scene as the benches measure it (the box pixel filter the shared
// references were rendered with; `-D` parameters applied) and its reference.
struct BenchScene {
  std::unique_ptr<Scene> scene;
  RGBImage reference;
};
BenchScene loadBenchScene(const std::string& scenePath, const std::vector<std::string>& defines,
                          const std::string& reference, int referenceSpp, int threads);

// What every bench of one scene against its reference is given.
struct BenchSceneArgs {
  std::string scene, reference;
  std::vector<std::string> defines;
  int referenceSpp = 4096, threads = 0;
};
BenchScene loadBenchScene(const BenchSceneArgs& a);

struct BenchRaysArgs {
  std::string scene;
  std::vector<std::string> defines;
  int threads = 0, spp = 16;
  int64_t rays = 4 << 20;
};
void runBenchRays(const BenchRaysArgs& a);

struct BenchSpeedArgs : BenchSceneArgs {
  int spp = 64, side = 2048, repeats = 5;
  std::string folder = "out";
  // Blender, whose Cycles renders the scene beside the samplers ("none": not run).
  std::string blender = "blender";
};
void runBenchSpeed(const BenchSpeedArgs& a);

struct BenchSamplersArgs {
  std::string scene;
  std::vector<std::string> defines;
  int referenceSpp = 65536, threads = 0;
  std::string outputPrefix = "out/samplers";
};
void runBenchSamplers(const BenchSamplersArgs& a);

struct BenchFiltersArgs : BenchSceneArgs {
  std::string sampler = "independent";
  int spp = 16, seeds = 4;
  // Open Image Denoise beside the filters, through ../shared/anchors/oidn:
  // its training/ folder and a weight file (both empty: not run).
  std::string oidnTraining, oidnWeights;
  std::string folder = "out";  // where OIDN's input and output images go, removed after
};
void runBenchFilters(const BenchFiltersArgs& a);

struct BenchConsistencyArgs {
  std::string scene;
  std::vector<std::string> defines;
  std::vector<int> spps = {16, 32, 64, 128, 256, 512, 1024};
  uint64_t seed = 11;
  int threads = 0;
};
void runBenchConsistency(const BenchConsistencyArgs& a);

struct BenchAdaptiveArgs : BenchSceneArgs {
  std::string filter = "auto", svg;
  std::vector<int> spps = {4, 16, 64};
  std::vector<std::string> estimators = {"variance", "halves", "filtered"};
  int seeds = 1;  // each method runs with seeds 1..seeds; the rows are means
  AdaptiveArgs adapt;
};
void runBenchAdaptive(const BenchAdaptiveArgs& a);

struct BenchMatrixArgs {
  std::vector<std::string> scenes, defines, filters = {"box", "nlmeans", "nfor", "auto"},
                                            samplers = {"independent", "sobol"};
  std::vector<int> spps = {4, 16, 64, 256};
  bool adaptive = false;
  std::string report;
  int referenceSpp = 4096, threads = 0;
};
void runBenchMatrix(const BenchMatrixArgs& a);

struct BenchCacheArgs : BenchSceneArgs {
  std::string filter = "auto", svg;
  std::vector<int> budgets = {1, 2, 4, 8, 16, 64};
  CacheArgs cache;
};
void runBenchCache(const BenchCacheArgs& a);

struct BenchIntegratorsArgs {
  std::vector<std::string> scenes, defines, integrators = {"path", "bdpt", "pssmlt", "mmlt"};
  std::vector<double> seconds = {2, 8, 32};
  std::string filter = "auto", svgPrefix = "out/integrators";
  int referenceSpp = 4096, threads = 0;
};
void runBenchIntegrators(const BenchIntegratorsArgs& a);

struct BenchMitsubaArgs {
  std::string scenes;        // mitsuba-data's tests/scenes
  int64_t budget = 2000000;  // samples per scene, as Mitsuba's test
  uint64_t seed = 0;
  int threads = 0;
};
void runBenchMitsuba(const BenchMitsubaArgs& a);

}  // namespace kiln::cli
