// Mitsuba 3's `roughplastic`: a rough dielectric coating (Beckmann or GGX
// microfacets, Smith shadowing) over a diffuse base, front side only. The
// specular lobe is the coating's microfacet reflection; the diffuse lobe is
//   d / (1 - R_int) / pi * T(cos_i) T(cos_o) / eta^2 * cos_o
// (d / (1 - d R_int) with `nonlinear`), where T(mu) is the coating's rough
// transmittance from outside and R_int its hemispherically averaged rough
// reflectance from inside, both integrated over visible normals by
// Gauss-Legendre quadrature once per (distribution, alpha, eta) and tabulated
// at 64 cosines, as Mitsuba does. The lobe is chosen with probability
// proportional to (1 - T(cos_i)) times the specular weight s / (s + d) of
// the parameters' means.
#pragma once

#include <memory>
#include <vector>

#include "render/bsdfs/bsdf.h"
#include "render/bsdfs/microfacet.h"

namespace kiln {

// The coating's integrals for one (distribution, alpha, eta).
struct RoughCoating {
  std::vector<float> transmittance;  // T at mu = i / (n - 1), from outside
  float internalReflectance = 0;     // R_int
  float transmittanceAt(float mu) const;
};
// Computed once per parameter set and shared.
std::shared_ptr<const RoughCoating> roughCoating(const Microfacet& dist, float eta);

class RoughPlasticBSDF final : public BSDF {
 public:
  RoughPlasticBSDF(Microfacet dist, float eta, std::shared_ptr<Texture> diffuse,
                   std::shared_ptr<Texture> specular, bool nonlinear);
  Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3& wo, Vec2 uv) const override;

 private:
  float specularProbability(float cosO) const;
  Microfacet dist_;
  float eta_, invEta2_, specularWeight_;
  std::shared_ptr<Texture> diffuse_, specular_;
  std::shared_ptr<const RoughCoating> coating_;
  bool nonlinear_;
};

std::shared_ptr<BSDF> createRoughPlastic(const PluginNode& node);

}  // namespace kiln
