// Option groups that several `kiln` commands share, each defined once.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/adaptive_render.h"
#include "pipeline/cache_options.h"

namespace kiln::cli {

// A command (or subcommand) of `parent` and the arguments its options fill;
// the command's callback captures them, which keeps them alive.
template <class Args>
std::pair<CLI::App*, std::shared_ptr<Args>> addCommand(CLI::App& parent, const std::string& name,
                                                       const std::string& description) {
  return {parent.add_subcommand(name, description), std::make_shared<Args>()};
}

// The options every command that loads a scene takes, each written once:
// the scene file (positional) and its -D parameters.
void addSceneOptions(CLI::App* cmd, std::string& scene, std::vector<std::string>& defines,
                     bool required = true,
                     const std::string& description = "Scene file (Mitsuba 3 XML)");
void addDefinesOption(CLI::App* cmd, std::vector<std::string>& defines);
// -o/--output, required: what the command writes (written atomically, so a
// failed run leaves nothing behind).
void addOutputOption(CLI::App* cmd, std::string& output, const std::string& description);
// A file-to-file stage's positional input (one file or several) and its
// -o/--output, both required.
template <class Input>
void addInputAndOutput(CLI::App* cmd, const std::string& inputName, Input& input,
                       const std::string& inputDescription, std::string& output,
                       const std::string& outputDescription) {
  cmd->add_option(inputName, input, inputDescription)->required();
  addOutputOption(cmd, output, outputDescription);
}
// --threads (0 = all cores); --seed; -q/--quiet.
void addThreadsOption(CLI::App* cmd, int& threads);
void addSeedOption(CLI::App* cmd, int64_t& seed);
void addQuietFlag(CLI::App* cmd, bool& quiet);
// --exr-compression: what the command's EXRs are written with (process-wide).
void addExrCompressionOption(CLI::App* cmd);
// --aovs stages|all: which channels, at which precision, the command's film
// EXRs hold (process-wide; render/io/image_io.h).
void addAovsOption(CLI::App* cmd);

// --spp as one count or a comma-separated list of counts (1 to 2^20).
void addSppOption(CLI::App* cmd, int& spp, const std::string& description);
void addSppListOption(CLI::App* cmd, std::vector<int>& spps, const std::string& description);

// The allocation and estimator options of `kiln adapt` and `kiln render
// --adaptive`; `withFilter` adds --filter and --param for the estimate.
void addAdaptiveOptions(CLI::App* cmd, AdaptiveArgs& a, bool withFilter);
// The irradiance cache's options; `rendering`: the command also renders with
// the cache (--ic-direct-samples).
void addCacheOptions(CLI::App* cmd, CacheArgs& a, bool rendering);

}  // namespace kiln::cli
