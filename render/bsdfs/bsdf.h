// Surface scattering models with Mitsuba 3's plugin names and parameters. All
// directions are in the local shading frame (z = shading normal) and point away
// from the surface; eval returns f(wo, wi) * |cos(theta_i)|.
#pragma once

#include <memory>
#include <string>

#include "render/core/math.h"
#include "render/core/plugin_table.h"
#include "render/textures/texture.h"

namespace kiln {

class PluginNode;
struct Hit;

struct BSDFSample {
  Vec3 wi;
  Color weight;  // eval / pdf (for a delta lobe: the lobe's weight)
  float pdf = 0;
  bool delta = false;
};

class BSDF {
 public:
  virtual ~BSDF() = default;
  // `uv` is the surface's texture coordinate, for textured parameters.
  virtual Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv = {}) const = 0;
  virtual float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv = {}) const = 0;
  // Returns false when no direction could be sampled (the path ends).
  virtual bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv = {}) const = 0;
  // Directional-hemispherical reflectance estimate for the albedo AOV.
  virtual Color albedo(const Vec3& wo, Vec2 uv = {}) const = 0;
  // The factor turning eval's (or a sample's weight's) radiance transport
  // into importance transport for wo -> wi: refraction scales radiance by
  // eta^2, importance not (Veach 1997, sec. 5.2). 1 for reflection.
  virtual float adjointScale(const Vec3& wo, const Vec3& wi) const {
    (void)wo;
    (void)wi;
    return 1;
  }
  // Bump and normal maps replace hit.ns here, once per hit, before any
  // integrator builds its shading frame; `wo` points back along the ray.
  virtual void perturbNormal(Hit& hit, const Vec3& wo) const {
    (void)hit;
    (void)wo;
  }
  // True when perturbNormal does something (a shape asks once, at load, so
  // that other hits skip the call).
  virtual bool perturbsNormal() const { return false; }
  // Mitsuba's mask: the probability (the texture's luminance, clamped to
  // [0, 1]) that the surface is there at a uv; null when it always is. The
  // shape asks once, at load, and alpha-tests every ray against it.
  virtual const Texture* opacity() const { return nullptr; }
  // True when every lobe is a Dirac delta.
  virtual bool isDelta() const { return false; }
  // True when every lobe is a delta or so narrow (microfacet alpha below
  // kNearSpecularAlpha) that what it reflects is an image of the scene, not
  // its shading: feature AOVs look past such hits, and light reaching the
  // camera through them alone is the emission AOV, which filters leave as it is.
  virtual bool isNearSpecular() const { return isDelta(); }
  // True when reflection is Lambertian (albedo / pi) on each side that
  // reflects: the irradiance cache may shade such hits from irradiance.
  virtual bool isDiffuse() const { return false; }
  // True when a lobe depends on the azimuth about the normal (anisotropic
  // roughness): the shading frame's x axis then follows dp/du, as Mitsuba's
  // does. Isotropic BSDFs take any frame about the normal.
  virtual bool isAnisotropic() const { return false; }
};

// Microfacet lobes narrower than this count as near-specular (Cycles treats
// the denoising features' roughness alike).
inline constexpr float kNearSpecularAlpha = 0.0225f;

// A BSDF whose every lobe is a Dirac delta (smooth mirrors and glass): no
// direction has a density, so eval and pdf are zero and only sample() moves
// a path on.
class DeltaBSDF : public BSDF {
 public:
  Color eval(const Vec3&, const Vec3&, Vec2) const final { return Color(0); }
  float pdf(const Vec3&, const Vec3&, Vec2) const final { return 0; }
  bool isDelta() const final { return true; }
};

// Mitsuba `diffuse`: Lambertian reflection on the front side only.
class DiffuseBSDF final : public BSDF {
 public:
  explicit DiffuseBSDF(std::shared_ptr<Texture> reflectance) : r_(std::move(reflectance)) {}
  explicit DiffuseBSDF(Color reflectance) : r_(std::make_shared<ConstantTexture>(reflectance)) {}
  Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3& wo, Vec2 uv) const override {
    return wo.z > 0 ? r_->eval(uv) : Color(0);
  }
  bool isDiffuse() const override { return true; }

 private:
  std::shared_ptr<Texture> r_;
};

// Mitsuba `twosided`: the nested BSDF (or a second one for the back) seen from
// whichever side the outgoing direction lies on.
class TwoSidedBSDF final : public BSDF {
 public:
  TwoSidedBSDF(std::shared_ptr<BSDF> front, std::shared_ptr<BSDF> back)
      : front_(std::move(front)), back_(std::move(back)) {}
  Color eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  float pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const override;
  Color albedo(const Vec3& wo, Vec2 uv) const override;
  void perturbNormal(Hit& hit, const Vec3& wo) const override;
  bool perturbsNormal() const override {
    return front_->perturbsNormal() || back_->perturbsNormal();
  }
  // One mask for both sides (createTwoSided refuses two different ones).
  const Texture* opacity() const override { return front_->opacity(); }
  bool isDelta() const override { return front_->isDelta() && back_->isDelta(); }
  bool isDiffuse() const override { return front_->isDiffuse() && back_->isDiffuse(); }
  bool isNearSpecular() const override {
    return front_->isNearSpecular() && back_->isNearSpecular();
  }
  bool isAnisotropic() const override { return front_->isAnisotropic() || back_->isAnisotropic(); }

 private:
  std::shared_ptr<BSDF> front_, back_;
};

std::shared_ptr<BSDF> createDiffuse(const PluginNode& node);
std::shared_ptr<BSDF> createTwoSided(const PluginNode& node);

// The BSDF table (bsdfs/registry.cpp).
using BSDFFactory = std::shared_ptr<BSDF> (*)(const PluginNode& node);
const PluginTable<BSDFFactory>& bsdfTable();
// Builds a BSDF from its XML node (nested BSDFs included); rejects unknown types
// and unread parameters with the node's file and line.
std::shared_ptr<BSDF> createBSDF(const PluginNode& node);

}  // namespace kiln
