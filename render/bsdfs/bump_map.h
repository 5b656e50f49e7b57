// Mitsuba 3's `bumpmap`: the nested BSDF shaded with the normal a height
// texture implies. With g = scale * grad(luminance of the texture) in uv,
// dp/du + n (g.u - n.dp/du) and dp/dv + n (g.v - n.dp/dv) span the bumped
// surface; its normal, on the geometric normal's side, replaces the shading
// normal for every integrator (perturbed_normal.h).
#pragma once

#include "render/bsdfs/perturbed_normal.h"

namespace kiln {

class BumpMapBSDF final : public PerturbedNormalBSDF {
 public:
  BumpMapBSDF(std::shared_ptr<BSDF> nested, std::shared_ptr<Texture> height, float scale,
              bool shadowing)
      : PerturbedNormalBSDF(std::move(nested), shadowing),
        height_(std::move(height)),
        scale_(scale) {}
  void perturbNormal(Hit& hit, const Vec3& wo) const override;

 private:
  std::shared_ptr<Texture> height_;
  float scale_;
};

std::shared_ptr<BSDF> createBumpMap(const PluginNode& node);

}  // namespace kiln
