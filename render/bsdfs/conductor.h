// Mitsuba's `conductor` (a smooth mirror with complex-IOR Fresnel) and
// `roughconductor` (Beckmann or GGX microfacets, Smith shadowing, visible
// normal sampling). Front side only; wrap in `twosided` for both.
#pragma once

#include <memory>
#include <utility>

#include "render/bsdfs/bsdf.h"
#include "render/bsdfs/fresnel.h"
#include "render/bsdfs/microfacet.h"

namespace kiln {

// What a conductor's reflection is made of, each a colour or a texture
// (Mitsuba's eta, k and specular_reflectance): F(cos) of the complex index
// eta + ik, scaled by the tint.
struct ConductorTints {
  std::shared_ptr<Texture> eta, k, specular;
  ConductorTints(std::shared_ptr<Texture> eta_, std::shared_ptr<Texture> k_,
                 std::shared_ptr<Texture> specular_)
      : eta(std::move(eta_)), k(std::move(k_)), specular(std::move(specular_)) {}
  ConductorTints(Color eta_, Color k_, Color specular_)
      : ConductorTints(std::make_shared<ConstantTexture>(eta_),
                       std::make_shared<ConstantTexture>(k_),
                       std::make_shared<ConstantTexture>(specular_)) {}
  Color reflectance(float cosThetaI, Vec2 uv) const {
    return specular->eval(uv) * fresnelConductor(cosThetaI, eta->eval(uv), k->eval(uv));
  }
};

class SmoothConductorBSDF final : public DeltaBSDF {
 public:
  explicit SmoothConductorBSDF(ConductorTints tints) : tints_(std::move(tints)) {}
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3& wo, Vec2 uv) const override;

 private:
  ConductorTints tints_;
};

class RoughConductorBSDF final : public BSDF {
 public:
  RoughConductorBSDF(MicrofacetMap dist, ConductorTints tints)
      : dist_(std::move(dist)), tints_(std::move(tints)) {}
  Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3& wo, Vec2 uv) const override;
  bool isNearSpecular() const override { return dist_.maxAlpha() < kNearSpecularAlpha; }
  bool isAnisotropic() const override { return dist_.isAnisotropic(); }

 private:
  MicrofacetMap dist_;
  ConductorTints tints_;
};

std::shared_ptr<BSDF> createConductor(const PluginNode& node, bool rough);

}  // namespace kiln
