// The reference a benchmark measures against.
#include <cstdio>
#include <filesystem>

#include "bench/bench.h"
#include "render/core/error.h"
#include "render/integrators/renderer.h"

namespace kiln::cli {

RGBImage benchReference(const std::string& scenePath, const std::string& reference,
                        int referenceSpp, const Scene& scene, int threads) {
  std::string path = reference;
  const std::string beside =
      (std::filesystem::path(scenePath).parent_path() / "TungstenRender.exr").string();
  if (path.empty() && std::filesystem::exists(beside)) path = beside;
  if (!path.empty() && std::filesystem::exists(path)) {
    RGBImage ref = rgbOf(readImageChannels(path, {"R", "G", "B"}), path);
    if (ref.width != scene.width()) {
      const int f = ref.width / scene.width();
      if (f * scene.width() != ref.width || f * scene.height() != ref.height)
        throw Error(path, 0, "is not an integer multiple of the render's size");
      ref = boxDownsample(ref, f);
    }
    std::printf("reference %s\n", path.c_str());
    return ref;
  }
  std::fprintf(stderr, "rendering the reference: %d spp...\n", referenceSpp);
  const Film film =
      renderWith(scene, scene.integratorType(), "independent", referenceSpp, 1000, threads);
  if (!path.empty()) writeFilmEXR(film, path, {});
  return filmMean(film);
}

BenchScene loadBenchScene(const std::string& scenePath, const std::vector<std::string>& defines,
                          const std::string& reference, int referenceSpp, int threads) {
  SceneOverrides ov;
  ov.defines = parseDefines(defines);
  ov.rfilter = "box";
  BenchScene b;
  b.scene = Scene::load(scenePath, ov);
  b.reference = benchReference(scenePath, reference, referenceSpp, *b.scene, threads);
  return b;
}

BenchScene loadBenchScene(const BenchSceneArgs& a) {
  return loadBenchScene(a.scene, a.defines, a.reference, a.referenceSpp, a.threads);
}

}  // namespace kiln::cli
