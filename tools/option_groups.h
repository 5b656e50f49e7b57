// Option groups that several `kiln` commands share, each defined once.
#pragma once

#include <CLI/CLI.hpp>

#include "pipeline/adaptive_render.h"
#include "pipeline/cache_options.h"

namespace kiln::cli {

// The allocation and estimator options of `kiln adapt` and `kiln render
// --adaptive`; `withFilter` adds --filter and --param for the estimate.
void addAdaptiveOptions(CLI::App* cmd, AdaptiveArgs& a, bool withFilter);
// The irradiance cache's options; `rendering`: the command also renders with
// the cache (--ic-direct-samples).
void addCacheOptions(CLI::App* cmd, CacheArgs& a, bool rendering);

}  // namespace kiln::cli
