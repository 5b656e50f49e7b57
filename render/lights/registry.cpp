// The emitter table: one row per Mitsuba 3 emitter plugin Kiln reads.
#include <cmath>
#include <memory>

#include "render/lights/emitter.h"
#include "render/scene/scene_xml.h"

namespace kiln {

std::unique_ptr<Light> createConstantEnvironment(const PluginNode& node, const EmitterContext& ctx);
std::unique_ptr<Light> createEnvironmentMap(const PluginNode& node, const EmitterContext& ctx);
std::unique_ptr<Light> createPointLight(const PluginNode& node, const EmitterContext& ctx);
std::unique_ptr<Light> createSpotLight(const PluginNode& node, const EmitterContext& ctx);
std::unique_ptr<Light> createDirectionalLight(const PluginNode& node, const EmitterContext& ctx);
std::unique_ptr<Light> createProjector(const PluginNode& node, const EmitterContext& ctx);

const PluginTable<EmitterFactory>& emitterTable() {
  static const PluginTable<EmitterFactory> table(
      "emitter type",
      {
          {{"area",
            "emission from a shape's surface (nested in the <shape>)",
            {{"radiance", "rgb or texture", "1", ">= 0, finite",
              "emitted radiance (a texture over the shape's uv weights each sampled point)"}}},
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
          {{"point",
            "a point shining equally in every direction (a delta light: found by light "
            "sampling only)",
            {{"intensity", "rgb", "1", ">= 0, finite", "radiant intensity (W/sr)"},
             {"position", "point", "0, 0, 0", "", "where it is (or to_world's translation)"},
             {"to_world", "transform", "identity", "", "places it (not with position)"}}},
           createPointLight},
          {{"spot",
            "a point shining into a cone about its local +z, linear falloff in angle from "
            "beam_width to cutoff_angle (a delta light)",
            {{"intensity", "rgb", "1", ">= 0, finite", "radiant intensity on the axis (W/sr)"},
             {"cutoff_angle", "float", "20", "(0, 180)", "degrees; dark beyond"},
             {"beam_width", "float", "cutoff_angle x 3/4", "(0, cutoff_angle]",
              "degrees; full intensity within"},
             {"texture", "texture", "none", ">= 0",
              "projected along the beam: uv = 0.5 + 0.5 (x, y) / (z tan(cutoff_angle)) in "
              "to_world's frame"},
             {"to_world", "transform", "identity", "", "places and aims it (a lookat)"}}},
           createSpotLight},
          {{"directional",
            "light arriving from one direction, as from a distant sun (a delta light)",
            {{"irradiance", "rgb", "1", ">= 0, finite",
              "irradiance on a surface facing it (W/m^2)"},
             {"direction", "vector", "0, 0, 1", "non-zero", "the way the light travels"},
             {"to_world", "transform", "identity", "",
              "orients local +z as the direction (not with direction)"}}},
           createDirectionalLight},
          {{"projector",
            "a pinhole projecting an image, the perspective camera's reciprocal (a delta light)",
            {{"irradiance", "rgb or texture", "1", ">= 0, finite",
              "the image on the plane z = 1, where it lands as pi scale irradiance"},
             {"scale", "float", "1", ">= 0", "multiplies the irradiance"},
             {"fov", "float", "from focal_length", "(0, 180)", "degrees along fov_axis"},
             {"fov_axis", "string", "x", "x, y, diagonal, smaller, larger",
              "the axis fov measures (only with fov)"},
             {"focal_length", "string", "50mm", "> 0", "35 mm film equivalent (not with fov)"},
             {"to_world", "transform", "identity", "rotation and translation",
              "places and aims it (a lookat): local +z forward, x and y orient the image"}}},
           createProjector},
      });
  return table;
}

Color readEmission(const PluginNode& node, const std::string& name) {
  const Color c = node.getRadiance(name, Color(1));
  if (!isFinite(c) || minComponent(c) < 0) node.fail(name + " must be finite and non-negative");
  return c;
}

std::shared_ptr<const Texture> readEmissionTexture(const PluginNode& node,
                                                   const std::string& name) {
  if (!hasNestedTexture(node, name)) return nullptr;
  auto texture = readNonNegativeTexture(node, name, Color(1));
  if (!std::isfinite(texture->maxValue())) node.fail("the " + name + " texture must be finite");
  return texture;
}

std::unique_ptr<Light> createEmitter(const PluginNode& node, const EmitterContext& ctx) {
  const auto& entry = emitterTable().find(node.type, node.file, node.line);
  if (!entry.create)
    node.fail("an \"" + node.type + "\" emitter belongs inside a <shape>; the top level takes " +
              "constant, envmap, point, spot, directional or projector");
  std::unique_ptr<Light> light = entry.create(node, ctx);
  // Nested plugins are only the textures the emitter documents (the spot
  // light's projected texture); its factory has read them.
  std::vector<std::string> textures;
  for (const auto& p : entry.doc.parameters)
    if (p.type.find("texture") != std::string::npos) textures.push_back(p.name);
  for (auto& c : node.children) {
    bool documented = false;
    for (const std::string& t : textures) documented |= c->tag == "texture" && c->name == t;
    if (documented) continue;
    if (textures.empty()) c->fail("a top-level emitter takes no nested plugins");
    c->fail("a " + node.type + " emitter takes only a <texture name=\"" + joinNames(textures) +
            "\">");
  }
  node.checkAllRead();
  return light;
}

}  // namespace kiln
