// libFuzzer target: the Mitsuba XML scene loader on arbitrary bytes, and the
// render of what loads. Any input must load or throw kiln::Error; a scene
// that loads renders one sample per pixel (with its own integrator, the
// emission and features included) to a film whose every value is finite.
// Nothing else (crash, hang, other exception, sanitizer report, a NaN
// reaching the film) is allowed.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "render/core/error.h"
#include "render/film/film.h"
#include "render/integrators/renderer.h"
#include "render/scene/scene.h"

namespace {

void renderSmall(const kiln::Scene& scene) {
  // Small films only: the fuzzer is after the code, not the allocator.
  if (int64_t(scene.width()) * scene.height() > 64 * 64) return;
  const kiln::Film film = kiln::renderWith(scene, scene.integratorType(), "independent", 1, 1, 1);
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x) {
      const kiln::PixelStats p = film.pixel(x, y);
      for (double v : p.mean)
        if (!std::isfinite(v)) std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    kiln::SceneOverrides ov;
    ov.defines = {{"resx", "8"}, {"resy", "8"}, {"spp", "1"}};
    auto scene = kiln::Scene::fromString(xml, "/nonexistent", ov);
    renderSmall(*scene);
  } catch (const kiln::Error&) {
  }
  return 0;
}
