#include "tools/option_groups.h"

#include <string>

#include "reconstruct/filters/filter.h"
#include "render/io/exr_file.h"
#include "render/io/image_io.h"
#include "tools/commands.h"

namespace kiln::cli {

void addSceneOptions(CLI::App* cmd, std::string& scene, std::vector<std::string>& defines,
                     bool required, const std::string& description) {
  CLI::Option* opt = cmd->add_option("scene", scene, description);
  if (required) opt->required();
  addDefinesOption(cmd, defines);
}

void addDefinesOption(CLI::App* cmd, std::vector<std::string>& defines) {
  cmd->add_option("-D", defines, "Set a scene parameter: -D name=value (repeatable)");
}

void addOutputOption(CLI::App* cmd, std::string& output, const std::string& description) {
  cmd->add_option("-o,--output", output, description)->required();
}

void addThreadsOption(CLI::App* cmd, int& threads) {
  cmd->add_option("--threads", threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 1024));
}

void addSeedOption(CLI::App* cmd, int64_t& seed) {
  cmd->add_option("--seed", seed, "Random seed (default: the scene sampler's seed, 0)")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 62));
}

void addQuietFlag(CLI::App* cmd, bool& quiet) {
  cmd->add_flag("-q,--quiet", quiet, "No progress bar");
}

void addExrCompressionOption(CLI::App* cmd) {
  cmd->add_option_function<std::string>(
         "--exr-compression",
         [](const std::string& name) { setExrCompression(exrCompressionNamed(name)); },
         "Lossless compression of the EXRs written: " + joinNames(exrCompressionNames()) +
             " (default zip; rle and none write faster and larger, docs/speed.md)")
      ->check(CLI::IsMember(exrCompressionNames()));
}

void addAovsOption(CLI::App* cmd) {
  cmd->add_option_function<std::string>(
         "--aovs",
         [](const std::string& v) { setFilmAovs(v == "all" ? FilmAovs::All : FilmAovs::Stages); },
         "Channels of the film EXRs written: stages (default: what a later stage reads; "
         "leaves out rest.R/G/B and restHalfA/B.*, which are R,G,B and halfA/B less "
         "emission's) or all (every AOV the film keeps)")
      ->check(CLI::IsMember({"stages", "all"}));
}

void addAdaptiveOptions(CLI::App* cmd, AdaptiveArgs& a, bool withFilter) {
  const std::string names = joinNames(errorEstimatorNames());
  cmd->add_option("--adaptive-error", a.settings.estimator,
                  "Per-pixel error that guides the samples: " + names +
                      " (default filtered: the reconstruction filter's own estimate)");
  if (withFilter) {
    const std::string fnames = joinNames(filterNames());
    cmd->add_option("--filter", a.settings.filter,
                    "Filter whose error estimate 'filtered' reads (" + fnames + "; default auto)");
    cmd->add_option("--param", a.settings.filterParams,
                    "Parameter key=value for that filter (repeatable)");
  }
  cmd->add_option("--max-spp-factor", a.settings.allocation.maxFactor,
                  "No pixel gets more than this times the average spp (default 16)")
      ->check(CLI::Range(1.0, 1e6));
  cmd->add_option("--min-spp-fraction", a.settings.allocation.minFraction,
                  "Every pixel gets at least this times the average spp (default 0; the minimum "
                  "is never below sqrt of the average)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--max-growth", a.settings.allocation.maxGrowth,
                  "In one pass no pixel's count grows more than this many times, or the "
                  "average's growth when that is larger (default 0: no cap)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--pool", a.settings.allocation.pool,
                  "Tiles of this many pixels square take their 95th-percentile error before "
                  "smoothing (default 0: off)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--smooth", a.settings.allocation.smooth,
                  "Radius in pixels of the box blur on the error map (default 2)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--dilate", a.settings.allocation.dilate,
                  "Radius in pixels of the max filter on the error map (default 1)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--clamp-quantile", a.settings.allocation.clampQuantile,
                  "Errors above this quantile are clamped to it (default 0.99; 1 = off)")
      ->check(CLI::Range(0.5, 1.0));
}

void addCacheOptions(CLI::App* cmd, CacheArgs& a, bool rendering) {
  cmd->add_option("--ic-kappa", a.base.kappa,
                  "Irradiance cache error knob kappa: weights reach zero at R/kappa (default 1; "
                  "larger = more records, less bias)")
      ->check(CLI::Range(0.05, 100.0));
  cmd->add_option("--ic-rays", a.base.hemisphereRays,
                  "Hemisphere rays per record, stratified M x N (default 256)")
      ->check(CLI::Range(4, 1 << 20));
  cmd->add_option("--ic-min-radius", a.base.minRadiusPixels,
                  "Smallest record radius in pixels (default 1.5)")
      ->check(CLI::Range(0.1, 1e4));
  cmd->add_option("--ic-max-radius", a.base.maxRadiusPixels,
                  "Largest record radius in pixels (default 24)")
      ->check(CLI::Range(0.1, 1e4));
  cmd->add_option("--ic-min-weight", a.base.minWeight,
                  "Weight sum below which a lookup fails: priming adds a record, the render "
                  "path-traces (default 0.5)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--ic-radius", a.radius,
                  "Record radius from the hemisphere's hit distances: harmonic (Ward's mean) or "
                  "min (the nearest hit)")
      ->check(CLI::IsMember({"harmonic", "min"}));
  if (rendering)
    cmd->add_option("--ic-direct-samples", a.directSamples,
                    "Light samples per camera sample at a cached hit (default " +
                        std::to_string(IrradianceCacheIntegrator::kDefaultDirectSamples) + ")")
        ->check(CLI::Range(1, 1024));
  cmd->add_flag("--ic-no-schedule", a.fixed,
                "Keep kappa, the max radius and the rays per record fixed at every budget (the "
                "cache is then not consistent as spp grows)");
}

void addSppOption(CLI::App* cmd, int& spp, const std::string& description) {
  cmd->add_option("--spp", spp, description)->check(CLI::Range(1, 1 << 20));
}

void addSppListOption(CLI::App* cmd, std::vector<int>& spps, const std::string& description) {
  cmd->add_option("--spp", spps, description)->delimiter(',')->check(CLI::Range(1, 1 << 20));
}

}  // namespace kiln::cli
