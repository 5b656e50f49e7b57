// Mitsuba 3's `roughdielectric`: Walter et al. 2007's microfacet model of a
// rough interface between int_ior and ext_ior (Beckmann or GGX, Smith
// shadowing), reflecting and refracting from either side. A visible normal
// is sampled for the side the outgoing direction lies on, then reflection is
// chosen with probability F; refracted radiance is scaled by (eta_t /
// eta_i)^2 toward the camera, as the smooth dielectric's is.
#pragma once

#include "render/bsdfs/bsdf.h"
#include "render/bsdfs/dielectric.h"
#include "render/bsdfs/microfacet.h"

namespace kiln {

class RoughDielectricBSDF final : public BSDF {
 public:
  RoughDielectricBSDF(MicrofacetMap dist, float eta, DielectricTints tints)
      : dist_(dist), eta_(eta), tints_(std::move(tints)) {}
  RoughDielectricBSDF(MicrofacetMap dist, float eta, Color reflect, Color transmit)
      : RoughDielectricBSDF(dist, eta, DielectricTints(reflect, transmit)) {}
  Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3&, Vec2) const override { return Color(1); }
  float adjointScale(const Vec3& wo, const Vec3& wi) const override;
  bool isNearSpecular() const override { return dist_.maxAlpha() < kNearSpecularAlpha; }
  bool isAnisotropic() const override { return dist_.isAnisotropic(); }

 private:
  // The half vector of wo and wi (on the +z side) and the relative IOR on
  // wo's side; false where the pair has no microfacet.
  bool halfVector(const Vec3& wo, const Vec3& wi, Vec3& m, float& eta) const;
  MicrofacetMap dist_;
  float eta_;  // interior over exterior
  DielectricTints tints_;
};

std::shared_ptr<BSDF> createRoughDielectric(const PluginNode& node);

}  // namespace kiln
