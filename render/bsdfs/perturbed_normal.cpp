#include "render/bsdfs/perturbed_normal.h"

#include "render/bsdfs/shadow_terminator.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"

namespace kiln {

void PerturbedNormalBSDF::replaceNormal(Hit& hit, const Vec3& wo, Vec3 n) const {
  const float len = length(n);
  if (!(len > 0) || !isFinite(n)) return;
  n = n / len;
  const Vec3 ns = hit.ns;
  if (dot(wo, ns) * dot(wo, n) <= 0) n = ns * (2 * dot(n, ns)) - n;
  if (dot(n, hit.ng) * dot(ns, hit.ng) <= 0) return;
  hit.ns = normalize(n);
  if (shadowing_) {
    hit.nsBase = ns;
    hit.terminatorAlpha2 = terminatorAlpha2(ns, hit.ns);
  }
}

bool readPerturbedNormalFlags(const PluginNode& node) {
  const bool shadowing = node.getBool("use_shadowing_function", true);
  if (!node.getBool("flip_invalid_normals", true))
    node.fail("flip_invalid_normals=false is not supported");
  return shadowing;
}

}  // namespace kiln
