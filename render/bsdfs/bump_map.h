// Mitsuba 3's `bumpmap`: the nested BSDF shaded with the normal a height
// texture implies. With g = scale * grad(luminance of the texture) in uv,
// dp/du + n (g.u - n.dp/du) and dp/dv + n (g.v - n.dp/dv) span the bumped
// surface; its normal (on the geometric normal's side, mirrored about the
// shading normal where the ray would see it from behind, as Mitsuba's
// flip_invalid_normals does) replaces the shading normal for every
// integrator. Mitsuba's shadow-terminator softening (use_shadowing_function,
// Chiang et al. 2019) is not applied: Kiln's BSDFs see only local directions.
#pragma once

#include <memory>

#include "render/bsdfs/bsdf.h"

namespace kiln {

class BumpMapBSDF final : public BSDF {
 public:
  BumpMapBSDF(std::shared_ptr<BSDF> nested, std::shared_ptr<Texture> height, float scale)
      : nested_(std::move(nested)), height_(std::move(height)), scale_(scale) {}
  Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const override {
    return nested_->eval(wo, wi, uv);
  }
  float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const override {
    return nested_->pdf(wo, wi, uv);
  }
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override {
    return nested_->sample(wo, uLobe, u, out, uv);
  }
  Color albedo(const Vec3& wo, Vec2 uv) const override { return nested_->albedo(wo, uv); }
  float adjointScale(const Vec3& wo, const Vec3& wi) const override {
    return nested_->adjointScale(wo, wi);
  }
  void perturbNormal(Hit& hit, const Vec3& wo) const override;
  bool isDelta() const override { return nested_->isDelta(); }
  bool isNearSpecular() const override { return nested_->isNearSpecular(); }
  // The irradiance cache's diffuse shortcut assumes the geometric frame.
  bool isDiffuse() const override { return false; }

 private:
  std::shared_ptr<BSDF> nested_;
  std::shared_ptr<Texture> height_;
  float scale_;
};

std::shared_ptr<BSDF> createBumpMap(const PluginNode& node);

}  // namespace kiln
