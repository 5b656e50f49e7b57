// Mitsuba 3's smooth `plastic`: a dielectric coating (Fresnel-weighted delta
// reflection) over a diffuse base. Light entering the coating is scaled by
// (1 - F_i)(1 - F_o) / eta^2 and by 1 / (1 - F_dr) for the internal
// reflections at the coating's underside, F_dr being the coating's diffuse
// Fresnel reflectance from inside (d'Eon & Irving's fit), or
// 1 / (1 - diffuse F_dr) with `nonlinear`. The specular lobe is chosen with
// probability proportional to F_i times the specular weight, as Mitsuba does.
#pragma once

#include "render/bsdfs/bsdf.h"

namespace kiln {

class PlasticBSDF final : public BSDF {
 public:
  PlasticBSDF(std::shared_ptr<Texture> diffuse, std::shared_ptr<Texture> specular, float eta,
              bool nonlinear);
  PlasticBSDF(std::shared_ptr<Texture> diffuse, Color specular, float eta, bool nonlinear)
      : PlasticBSDF(std::move(diffuse), std::make_shared<ConstantTexture>(specular), eta,
                    nonlinear) {}
  Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3& wo, Vec2 uv) const override;

 private:
  float specularProbability(float cosO) const;
  std::shared_ptr<Texture> diffuse_;
  std::shared_ptr<Texture> specular_;
  float eta_, invEta2_, fdrInt_, specularWeight_;
  bool nonlinear_;
};

// Hemispherically averaged Fresnel reflectance of a dielectric interface with
// relative IOR eta (d'Eon & Irving 2011's polynomial fit, as Mitsuba uses).
float fresnelDiffuseReflectance(float eta);

std::shared_ptr<BSDF> createPlastic(const PluginNode& node);

}  // namespace kiln
