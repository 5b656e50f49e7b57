// libFuzzer target: a PLY mesh of arbitrary bytes through Kiln's reader.
#include <cstdint>
#include <string>

#include "render/core/error.h"
#include "render/shapes/ply_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    kiln::parsePly(std::string(reinterpret_cast<const char*>(data), size), "fuzz.ply");
  } catch (const kiln::Error&) {
  }
  return 0;
}
