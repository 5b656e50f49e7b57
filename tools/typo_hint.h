// When the command line does not parse, the word that broke it and the
// nearest known word: `kiln rendr` names `render`, `kiln render --thread 2`
// names `--threads`.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace kiln::cli {

// "" when every command and option on the line is known.
std::string typoHint(CLI::App& app, int argc, const char* const* argv);

}  // namespace kiln::cli
