#include "render/bsdfs/bump_map.h"

#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"

namespace kiln {

void BumpMapBSDF::perturbNormal(Hit& hit, const Vec3& wo) const {
  Vec3 dpdu, dpdv;
  hit.shape->tangents(hit, dpdu, dpdv);
  const Vec2 g = height_->gradient(hit.uv);
  const Vec3 n = hit.ns;
  const Vec3 du = dpdu + n * (g.x * scale_ - dot(n, dpdu));
  const Vec3 dv = dpdv + n * (g.y * scale_ - dot(n, dpdv));
  const Vec3 c = cross(du, dv);
  const float len = length(c);
  if (!(len > 0) || !isFinite(c)) return;
  Vec3 nb = c / len;
  if (dot(nb, hit.ng) < 0) nb = -nb;
  // Seen from behind the bumped normal while in front of the shading one:
  // mirror it about the shading normal.
  if (dot(wo, n) * dot(wo, nb) <= 0) nb = n * (2 * dot(nb, n)) - nb;
  if (dot(nb, hit.ng) * dot(n, hit.ng) <= 0) return;
  hit.ns = normalize(nb);
}

std::shared_ptr<BSDF> createBumpMap(const PluginNode& node) {
  auto bsdfs = node.childrenWithTag("bsdf");
  auto textures = node.childrenWithTag("texture");
  if (bsdfs.size() != 1 || textures.size() != 1 || node.children.size() != 2)
    node.fail("bumpmap needs exactly one nested <bsdf> and one nested <texture>");
  const float scale = float(node.getFloat("scale", 1));
  if (!std::isfinite(scale)) node.fail("scale must be a finite number");
  // Read so that an explicit value is accepted; see bump_map.h.
  (void)node.getBool("use_shadowing_function", true);
  if (!node.getBool("flip_invalid_normals", true))
    node.fail("flip_invalid_normals=false is not supported");
  return std::make_shared<BumpMapBSDF>(createBSDF(*bsdfs[0]), createTexture(*textures[0]), scale);
}

}  // namespace kiln
