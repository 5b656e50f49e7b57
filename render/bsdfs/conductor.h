// Mitsuba's `conductor` (a smooth mirror with complex-IOR Fresnel) and
// `roughconductor` (Beckmann or GGX microfacets, Smith shadowing, visible
// normal sampling). Front side only; wrap in `twosided` for both.
#pragma once

#include "render/bsdfs/bsdf.h"
#include "render/bsdfs/microfacet.h"

namespace kiln {

class SmoothConductorBSDF final : public DeltaBSDF {
 public:
  SmoothConductorBSDF(Color eta, Color k, std::shared_ptr<Texture> specular)
      : eta_(eta), k_(k), spec_(std::move(specular)) {}
  SmoothConductorBSDF(Color eta, Color k, Color specular)
      : SmoothConductorBSDF(eta, k, std::make_shared<ConstantTexture>(specular)) {}
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3& wo, Vec2 uv) const override;

 private:
  Color eta_, k_;
  std::shared_ptr<Texture> spec_;
};

class RoughConductorBSDF final : public BSDF {
 public:
  RoughConductorBSDF(Microfacet dist, Color eta, Color k, std::shared_ptr<Texture> specular)
      : dist_(dist), eta_(eta), k_(k), spec_(std::move(specular)) {}
  RoughConductorBSDF(Microfacet dist, Color eta, Color k, Color specular)
      : RoughConductorBSDF(dist, eta, k, std::make_shared<ConstantTexture>(specular)) {}
  Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3& wo, Vec2 uv) const override;
  bool isNearSpecular() const override { return dist_.alpha() < kNearSpecularAlpha; }

 private:
  Microfacet dist_;
  Color eta_, k_;
  std::shared_ptr<Texture> spec_;
};

std::shared_ptr<BSDF> createConductor(const PluginNode& node, bool rough);

}  // namespace kiln
