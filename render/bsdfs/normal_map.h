// Mitsuba 3's `normalmap`: the nested BSDF shaded with the normal an RGB
// texture holds in tangent space, n = 2 rgb - 1 along (s, t, n), where n is
// the shading normal, s the part of dp/du orthogonal to it and t = n x s
// (Mitsuba's shading frame). Give the bitmap raw="true": a normal map's
// values are not sRGB-encoded colours. The normal replaces the shading
// normal for every integrator (perturbed_normal.h).
#pragma once

#include "render/bsdfs/perturbed_normal.h"

namespace kiln {

class NormalMapBSDF final : public PerturbedNormalBSDF {
 public:
  NormalMapBSDF(std::shared_ptr<BSDF> nested, std::shared_ptr<Texture> normals, bool shadowing)
      : PerturbedNormalBSDF(std::move(nested), shadowing), normals_(std::move(normals)) {}
  void perturbNormal(Hit& hit, const Vec3& wo) const override;

 private:
  std::shared_ptr<Texture> normals_;
};

std::shared_ptr<BSDF> createNormalMap(const PluginNode& node);

}  // namespace kiln
