// The emitter table: one row per Mitsuba 3 emitter plugin Kiln reads.
#include <memory>

#include "render/lights/environment.h"
#include "render/scene/scene_xml.h"

namespace kiln {

const PluginTable<EmitterFactory>& emitterTable() {
  static const PluginTable<EmitterFactory> table(
      "emitter type", {
                          {{"area",
                            "emission from a shape's surface (nested in the <shape>)",
                            {{"radiance", "rgb", "1", ">= 0, finite", "emitted radiance"}}},
                           nullptr},
                          {{"constant",
                            "uniform radiance from every direction at infinity",
                            {{"radiance", "rgb", "1", ">= 0, finite", "emitted radiance"}}},
                           createConstantEnvironment},
                          {{"envmap",
                            "a latitude-longitude image at infinity, importance-sampled",
                            {{"filename", "string", "(required)", "", "the image (EXR, HDR, ...)"},
                             {"scale", "float", "1", ">= 0", "multiplies every pixel"},
                             {"to_world", "transform", "identity", "", "orients the map"}}},
                           createEnvironmentMap},
                      });
  return table;
}

std::unique_ptr<Environment> createEnvironment(const PluginNode& node,
                                               const std::string& directory) {
  const auto& entry = emitterTable().find(node.type, node.file, node.line);
  if (!entry.create)
    node.fail("an \"" + node.type + "\" emitter belongs inside a <shape>; the top level takes " +
              "constant or envmap");
  std::unique_ptr<Environment> env = entry.create(node, directory);
  for (auto& c : node.children) c->fail("an environment emitter takes no nested plugins");
  node.checkAllRead();
  return env;
}

}  // namespace kiln
