#include "render/bsdfs/bump_map.h"

#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"

namespace kiln {

void BumpMapBSDF::perturbNormal(Hit& hit, const Vec3& wo) const {
  Vec3 dpdu, dpdv;
  hitTangents(hit, dpdu, dpdv);
  const Vec2 g = height_->gradient(hit.uv);
  const Vec3 n = hit.ns;
  const Vec3 du = dpdu + n * (g.x * scale_ - dot(n, dpdu));
  const Vec3 dv = dpdv + n * (g.y * scale_ - dot(n, dpdv));
  Vec3 nb = cross(du, dv);
  if (dot(nb, hit.ng) < 0) nb = -nb;
  replaceNormal(hit, wo, nb);
}

std::shared_ptr<BSDF> createBumpMap(const PluginNode& node) {
  auto bsdfs = node.childrenWithTag("bsdf");
  auto textures = node.childrenWithTag("texture");
  if (bsdfs.size() != 1 || textures.size() != 1 || node.children.size() != 2)
    node.fail("bumpmap needs exactly one nested <bsdf> and one nested <texture>");
  const float scale = float(node.getFloat("scale", 1));
  if (!std::isfinite(scale)) node.fail("scale must be a finite number");
  const bool shadowing = readPerturbedNormalFlags(node);
  return std::make_shared<BumpMapBSDF>(createBSDF(*bsdfs[0]), createTexture(*textures[0]), scale,
                                       shadowing);
}

}  // namespace kiln
