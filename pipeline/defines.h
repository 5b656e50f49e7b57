// Scene parameters from the command line: repeated "-D name=value".
#pragma once

#include <map>
#include <string>
#include <vector>

namespace kiln {

// Throws kiln::Error on an argument without a name or an '='.
std::map<std::string, std::string> parseDefines(const std::vector<std::string>& defs);

}  // namespace kiln
