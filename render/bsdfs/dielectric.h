// Mitsuba's smooth `dielectric`: Fresnel reflection and refraction between
// int_ior and ext_ior, chosen by the Fresnel reflectance. Refracted radiance is
// scaled by (eta_t / eta_i)^2 toward the camera, as radiance transport needs.
#pragma once

#include "render/bsdfs/bsdf.h"

namespace kiln {

// specular_reflectance and specular_transmittance, colours or textures,
// which every dielectric takes.
struct DielectricTints {
  std::shared_ptr<Texture> reflect, transmit;
  DielectricTints(Color r, Color t)
      : reflect(std::make_shared<ConstantTexture>(r)),
        transmit(std::make_shared<ConstantTexture>(t)) {}
  DielectricTints(std::shared_ptr<Texture> r, std::shared_ptr<Texture> t)
      : reflect(std::move(r)), transmit(std::move(t)) {}
};
// Reads them, allowing no nested plugin but their textures (`what` names
// the plugin for the message).
DielectricTints readDielectricTints(const PluginNode& node, const std::string& what,
                                    bool rough = false);

class DielectricBSDF final : public DeltaBSDF {
 public:
  DielectricBSDF(float eta, DielectricTints tints) : eta_(eta), tints_(std::move(tints)) {}
  DielectricBSDF(float eta, Color reflect, Color transmit)
      : DielectricBSDF(eta, DielectricTints(reflect, transmit)) {}
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3&, Vec2) const override { return Color(1); }
  float adjointScale(const Vec3& wo, const Vec3& wi) const override;
  float eta() const { return eta_; }

 private:
  float eta_;  // interior over exterior
  DielectricTints tints_;
};

// An IOR given as a number or by one of Mitsuba's names (vacuum, air, water,
// bk7, ...); `def` names the default.
float readIOR(const PluginNode& node, const std::string& name, const std::string& def);
std::shared_ptr<BSDF> createDielectric(const PluginNode& node);

}  // namespace kiln
