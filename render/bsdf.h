// Surface scattering models with Mitsuba 3's plugin names and parameters. All
// directions are in the local shading frame (z = shading normal) and point away
// from the surface; eval returns f(wo, wi) * |cos(theta_i)|.
#pragma once

#include <memory>
#include <string>

#include "math.h"

namespace kiln {

class PluginNode;

struct BSDFSample {
  Vec3 wi;
  Color weight;  // eval / pdf (for a delta lobe: the lobe's weight)
  float pdf = 0;
  bool delta = false;
};

class BSDF {
 public:
  virtual ~BSDF() = default;
  virtual Color eval(const Vec3& wo, const Vec3& wi) const = 0;
  virtual float pdf(const Vec3& wo, const Vec3& wi) const = 0;
  // Returns false when no direction could be sampled (the path ends).
  virtual bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out) const = 0;
  // Directional-hemispherical reflectance estimate for the albedo AOV.
  virtual Color albedo(const Vec3& wo) const = 0;
  // True when every lobe is a Dirac delta: feature AOVs look past such hits.
  virtual bool isDelta() const { return false; }
};

// Mitsuba `diffuse`: Lambertian reflection on the front side only.
class DiffuseBSDF final : public BSDF {
 public:
  explicit DiffuseBSDF(Color reflectance) : r_(reflectance) {}
  Color eval(const Vec3& wo, const Vec3& wi) const override;
  float pdf(const Vec3& wo, const Vec3& wi) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out) const override;
  Color albedo(const Vec3& wo) const override { return wo.z > 0 ? r_ : Color(0); }
  const Color& reflectance() const { return r_; }

 private:
  Color r_;
};

// Mitsuba `twosided`: the nested BSDF (or a second one for the back) seen from
// whichever side the outgoing direction lies on.
class TwoSidedBSDF final : public BSDF {
 public:
  TwoSidedBSDF(std::shared_ptr<BSDF> front, std::shared_ptr<BSDF> back)
      : front_(std::move(front)), back_(std::move(back)) {}
  Color eval(const Vec3& wo, const Vec3& wi) const override;
  float pdf(const Vec3& wo, const Vec3& wi) const override;
  bool sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out) const override;
  Color albedo(const Vec3& wo) const override;
  bool isDelta() const override { return front_->isDelta() && back_->isDelta(); }

 private:
  std::shared_ptr<BSDF> front_, back_;
};

// Builds a BSDF from its XML node (nested BSDFs included); rejects unknown types
// and unread parameters with the node's file and line.
std::shared_ptr<BSDF> createBSDF(const PluginNode& node);

}  // namespace kiln
