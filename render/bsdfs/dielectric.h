// Mitsuba's smooth `dielectric`: Fresnel reflection and refraction between
// int_ior and ext_ior, chosen by the Fresnel reflectance. Refracted radiance is
// scaled by (eta_t / eta_i)^2 toward the camera, as radiance transport needs.
#pragma once

#include "render/bsdfs/bsdf.h"

namespace kiln {

class DielectricBSDF final : public DeltaBSDF {
 public:
  DielectricBSDF(float eta, Color reflect, Color transmit) : eta_(eta), r_(reflect), t_(transmit) {}
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3&, Vec2) const override { return Color(1); }
  float adjointScale(const Vec3& wo, const Vec3& wi) const override;
  float eta() const { return eta_; }

 private:
  float eta_;  // interior over exterior
  Color r_, t_;
};

// An IOR given as a number or by one of Mitsuba's names (vacuum, air, water,
// bk7, ...); `def` names the default.
float readIOR(const PluginNode& node, const std::string& name, const std::string& def);
std::shared_ptr<BSDF> createDielectric(const PluginNode& node);

}  // namespace kiln
