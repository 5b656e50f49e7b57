// The emitter table (lights/registry.cpp): what a top-level <emitter> makes.
// Area emitters are nested in a shape, so their row makes nothing (create is
// null).
#pragma once

#include <memory>
#include <string>

#include "render/core/plugin_table.h"
#include "render/core/transform.h"
#include "render/lights/light.h"
#include "render/textures/texture.h"

namespace kiln {

class PluginNode;

// What an emitter is read with: the scene file's folder (for relative
// files) and the shift that puts the camera at the origin (applied to
// positions, not directions).
struct EmitterContext {
  std::string directory;
  Transform worldShift;
};

using EmitterFactory = std::unique_ptr<Light> (*)(const PluginNode& node,
                                                  const EmitterContext& ctx);
const PluginTable<EmitterFactory>& emitterTable();
// A top-level <emitter>: an environment (constant, envmap) or a delta light
// (point, spot, directional, projector).
std::unique_ptr<Light> createEmitter(const PluginNode& node, const EmitterContext& ctx);

// A non-negative, finite radiometric value named `name` (radiance, intensity,
// irradiance), or a clear error.
Color readEmission(const PluginNode& node, const std::string& name);
// The same given as a nested <texture name="name"> (non-negative and finite
// everywhere), or null when the parameter is not a texture.
std::shared_ptr<const Texture> readEmissionTexture(const PluginNode& node, const std::string& name);

}  // namespace kiln
