#include "render/integrators/direct.h"

#include "render/scene/scene_xml.h"

namespace kiln {

std::unique_ptr<Integrator> createDirectIntegrator(const PluginNode& node) {
  for (const char* n : {"emitter_samples", "bsdf_samples", "shading_samples"})
    if (node.getInt(n, 1) < 0) node.fail(std::string(n) + " must not be negative");
  if (node.getBool("hide_emitters", false))
    node.fail("hide_emitters=true is not supported: Kiln's images always show the emitters");
  return std::make_unique<DirectIntegrator>();
}

}  // namespace kiln
