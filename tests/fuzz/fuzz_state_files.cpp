// libFuzzer target: the readers of Kiln's own state files on arbitrary bytes:
// the render checkpoint, the sample map and the irradiance cache file.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "cache/cache_file.h"
#include "render/core/error.h"
#include "render/film/checkpoint.h"
#include "render/film/sample_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/kiln-fuzz-state-XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  for (const char* ext : {".ckpt", ".exr", ".kic"}) {
    std::ofstream(dir + "/state" + ext, std::ios::binary)
        .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    kiln::readCheckpoint(dir + "/state.ckpt");
  } catch (const kiln::Error&) {
  }
  try {
    kiln::readSampleMap(dir + "/state.exr");
  } catch (const kiln::Error&) {
  }
  try {
    kiln::readCacheFile(dir + "/state.kic");
  } catch (const kiln::Error&) {
  }
  return 0;
}
