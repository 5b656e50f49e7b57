// Each `kiln` subcommand registers its options on the CLI11 app and runs from
// the callback; one file per command.
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/render_session.h"
#include "render/core/plugin_table.h"

namespace kiln::cli {

void addRenderCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addReconstructCommand(CLI::App& app);
void addCompareCommand(CLI::App& app);
void addAdaptCommand(CLI::App& app);
void addCacheCommand(CLI::App& app);
void addMergeCommand(CLI::App& app);
void addFarmCommand(CLI::App& app);
void addListCommand(CLI::App& app);

// Thrown after a command interrupted by SIGINT/SIGTERM has written what it had:
// `kiln` prints it and exits with 130.
using Interrupted = kiln::Interrupted;

// Installs a SIGINT/SIGTERM handler that asks long work to stop and keep what
// it has; a second signal ends the process at once.
const std::atomic<bool>& installInterruptHandler();

}  // namespace kiln::cli
