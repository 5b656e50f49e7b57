// libFuzzer target: the Mitsuba XML scene loader on arbitrary bytes. Any
// input must load or throw kiln::Error; nothing else (crash, hang, other
// exception, sanitizer report) is allowed.
#include <cstdint>
#include <string>

#include "render/core/error.h"
#include "render/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    // Small films only: the fuzzer is after the parser, not the allocator.
    kiln::SceneOverrides ov;
    ov.defines = {{"resx", "8"}, {"resy", "8"}, {"spp", "1"}};
    auto scene = kiln::Scene::fromString(xml, "/nonexistent", ov);
  } catch (const kiln::Error&) {
  }
  return 0;
}
