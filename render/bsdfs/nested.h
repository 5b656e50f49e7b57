// The base of BSDFs that wrap one nested BSDF and change something around
// it (bumpmap and normalmap the shading normal, mask the surface's presence):
// every lobe and property is the nested BSDF's unless a wrapper overrides it.
#pragma once

#include <memory>
#include <utility>

#include "render/bsdfs/bsdf.h"

namespace kiln {

class NestedBSDF : public BSDF {
 public:
  explicit NestedBSDF(std::shared_ptr<BSDF> nested) : nested_(std::move(nested)) {}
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
  void perturbNormal(Hit& hit, const Vec3& wo) const override { nested_->perturbNormal(hit, wo); }
  bool perturbsNormal() const override { return nested_->perturbsNormal(); }
  const Texture* opacity() const override { return nested_->opacity(); }
  bool isDelta() const override { return nested_->isDelta(); }
  bool isNearSpecular() const override { return nested_->isNearSpecular(); }
  bool isDiffuse() const override { return nested_->isDiffuse(); }
  bool isAnisotropic() const override { return nested_->isAnisotropic(); }

 protected:
  std::shared_ptr<BSDF> nested_;
};

}  // namespace kiln
