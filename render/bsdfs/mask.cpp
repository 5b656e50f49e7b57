#include "render/bsdfs/mask.h"

#include "render/scene/scene_xml.h"

namespace kiln {

std::shared_ptr<BSDF> createMask(const PluginNode& node) {
  auto bsdfs = node.childrenWithTag("bsdf");
  if (bsdfs.size() != 1) node.fail("mask needs exactly one nested <bsdf>");
  for (auto& c : node.children)
    if (c->tag != "bsdf" && !(c->tag == "texture" && c->name == "opacity"))
      c->fail("mask takes one nested <bsdf> and an opacity texture");
  auto opacity = readReflectanceTexture(node, "opacity", Color(0.5f));
  auto nested = createBSDF(*bsdfs[0]);
  if (nested->opacity()) bsdfs[0]->fail("a mask inside a mask: use one mask");
  return std::make_shared<MaskBSDF>(nested, opacity);
}

}  // namespace kiln
