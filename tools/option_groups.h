// Option groups that several `kiln` commands share, each defined once.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/adaptive_render.h"
#include "pipeline/cache_options.h"

namespace kiln::cli {

// The options every command that loads a scene takes, each written once:
// the scene file (positional) and its -D parameters.
void addSceneOptions(CLI::App* cmd, std::string& scene, std::vector<std::string>& defines,
                     bool required = true,
                     const std::string& description = "Scene file (Mitsuba 3 XML)");
void addDefinesOption(CLI::App* cmd, std::vector<std::string>& defines);
// -o/--output, required: what the command writes (written atomically, so a
// failed run leaves nothing behind).
void addOutputOption(CLI::App* cmd, std::string& output, const std::string& description);
// --threads (0 = all cores); --seed; -q/--quiet.
void addThreadsOption(CLI::App* cmd, int& threads);
void addSeedOption(CLI::App* cmd, int64_t& seed);
void addQuietFlag(CLI::App* cmd, bool& quiet);

// The allocation and estimator options of `kiln adapt` and `kiln render
// --adaptive`; `withFilter` adds --filter and --param for the estimate.
void addAdaptiveOptions(CLI::App* cmd, AdaptiveArgs& a, bool withFilter);
// The irradiance cache's options; `rendering`: the command also renders with
// the cache (--ic-direct-samples).
void addCacheOptions(CLI::App* cmd, CacheArgs& a, bool rendering);

}  // namespace kiln::cli
