#include "render/bsdfs/normal_map.h"

#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"

namespace kiln {

void NormalMapBSDF::perturbNormal(Hit& hit, const Vec3& wo) const {
  Vec3 dpdu, dpdv;
  hitTangents(hit, dpdu, dpdv);
  const Frame f(hit.ns, dpdu);
  const Color c = normals_->eval(hit.uv);
  replaceNormal(hit, wo, f.s * (2 * c.x - 1) + f.t * (2 * c.y - 1) + f.n * (2 * c.z - 1));
}

std::shared_ptr<BSDF> createNormalMap(const PluginNode& node) {
  auto bsdfs = node.childrenWithTag("bsdf");
  std::shared_ptr<PluginNode> texture;
  for (auto& c : node.children)
    if (c->tag == "texture" && c->name == "normalmap") texture = c;
  if (bsdfs.size() != 1 || !texture || node.children.size() != 2)
    node.fail(
        "normalmap needs one nested <bsdf> and one <texture name=\"normalmap\"> (a raw bitmap)");
  const bool shadowing = readPerturbedNormalFlags(node);
  return std::make_shared<NormalMapBSDF>(createBSDF(*bsdfs[0]), createTexture(*texture), shadowing);
}

}  // namespace kiln
