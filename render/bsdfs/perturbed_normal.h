// The base of BSDFs that only change the shading normal (bumpmap,
// normalmap): every lobe is the nested BSDF's, evaluated in the frame of the
// normal perturbNormal() put into the hit. Mitsuba's shadow-terminator
// softening (use_shadowing_function, Chiang et al. 2019) is not applied:
// Kiln's BSDFs see only local directions.
#pragma once

#include <memory>

#include "render/bsdfs/bsdf.h"

namespace kiln {

class PerturbedNormalBSDF : public BSDF {
 public:
  explicit PerturbedNormalBSDF(std::shared_ptr<BSDF> nested) : nested_(std::move(nested)) {}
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
  bool perturbsNormal() const override { return true; }
  bool isDelta() const override { return nested_->isDelta(); }
  bool isNearSpecular() const override { return nested_->isNearSpecular(); }
  // The irradiance cache's diffuse shortcut assumes the unperturbed frame.
  bool isDiffuse() const override { return false; }

 protected:
  // Puts `n` into hit.ns when it lies on the geometric normal's side (as the
  // shading normal must), mirrored about the old shading normal first when
  // the ray would see it from behind (Mitsuba's flip_invalid_normals).
  static void replaceNormal(Hit& hit, const Vec3& wo, Vec3 n);
  std::shared_ptr<BSDF> nested_;
};

// The flags both plugins take: use_shadowing_function (accepted, see above)
// and flip_invalid_normals (true only).
void readPerturbedNormalFlags(const PluginNode& node);

}  // namespace kiln
