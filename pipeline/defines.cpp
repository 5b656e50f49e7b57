#include "pipeline/defines.h"

#include "render/core/error.h"

namespace kiln {

std::map<std::string, std::string> parseDefines(const std::vector<std::string>& defs) {
  std::map<std::string, std::string> out;
  for (const std::string& d : defs) {
    const size_t eq = d.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("-D " + d + ": write -D name=value (for example -D resx=128)");
    out[d.substr(0, eq)] = d.substr(eq + 1);
  }
  return out;
}

}  // namespace kiln
