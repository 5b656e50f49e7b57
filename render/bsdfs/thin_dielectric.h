// Mitsuba 3's `thindielectric`: a dielectric sheet too thin to displace or
// bend light. Internal reflections are summed in closed form, so with F the
// interface's Fresnel reflectance at |cos theta| the sheet reflects
// R = F + (1 - F)^2 F / (1 - F^2) (= 2F / (1 + F)) and passes the rest
// straight through (wi = -wo), from either side, with no radiance scaling.
#pragma once

#include "render/bsdfs/bsdf.h"
#include "render/bsdfs/dielectric.h"

namespace kiln {

class ThinDielectricBSDF final : public DeltaBSDF {
 public:
  ThinDielectricBSDF(float eta, DielectricTints tints) : eta_(eta), tints_(std::move(tints)) {}
  ThinDielectricBSDF(float eta, Color reflect, Color transmit)
      : ThinDielectricBSDF(eta, DielectricTints(reflect, transmit)) {}
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3&, Vec2) const override { return Color(1); }
  // The sheet's total reflectance at |cos theta| = cosTheta.
  float reflectance(float cosTheta) const;

 private:
  float eta_;  // interior over exterior
  DielectricTints tints_;
};

std::shared_ptr<BSDF> createThinDielectric(const PluginNode& node);

}  // namespace kiln
