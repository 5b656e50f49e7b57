// Mitsuba 3's `thindielectric`: a dielectric sheet too thin to displace or
// bend light. Internal reflections are summed in closed form, so with F the
// interface's Fresnel reflectance at |cos theta| the sheet reflects
// R = F + (1 - F)^2 F / (1 - F^2) (= 2F / (1 + F)) and passes the rest
// straight through (wi = -wo), from either side, with no radiance scaling.
#pragma once

#include "render/bsdfs/bsdf.h"

namespace kiln {

class ThinDielectricBSDF final : public DeltaBSDF {
 public:
  ThinDielectricBSDF(float eta, Color reflect, Color transmit)
      : eta_(eta), r_(reflect), t_(transmit) {}
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3&, Vec2) const override { return Color(1); }
  // The sheet's total reflectance at |cos theta| = cosTheta.
  float reflectance(float cosTheta) const;

 private:
  float eta_;  // interior over exterior
  Color r_, t_;
};

std::shared_ptr<BSDF> createThinDielectric(const PluginNode& node);

}  // namespace kiln
