// Isotropic microfacet distributions (Beckmann, GGX) with Smith shadowing and
// sampling of the distribution of visible normals (Heitz 2014/2018; Jakob 2014
// for Beckmann). Local frame: z is the macro-surface normal.
#pragma once

#include <algorithm>
#include <memory>

#include "render/core/math.h"
#include "render/textures/texture.h"

namespace kiln {

class PluginNode;

class Microfacet {
 public:
  enum class Type { Beckmann, GGX };
  Microfacet(Type type, float alpha) : type_(type), alpha_(alpha) {}

  float D(const Vec3& m) const;
  // Exact Smith masking for this distribution (so that sampling and pdf agree).
  float G1(const Vec3& v, const Vec3& m) const;
  float G(const Vec3& wo, const Vec3& wi, const Vec3& m) const { return G1(wo, m) * G1(wi, m); }
  // A visible normal for direction wo (wo.z > 0), and its density
  // G1(wo) max(0, wo.m) D(m) / wo.z.
  Vec3 sampleVisible(const Vec3& wo, Vec2 u) const;
  float pdfVisible(const Vec3& wo, const Vec3& m) const;

  Type type() const { return type_; }
  float alpha() const { return alpha_; }

 private:
  Vec2 sampleVisible11(float cosThetaI, Vec2 u) const;  // Beckmann, alpha = 1
  Type type_;
  float alpha_;
};

// A distribution whose alpha may vary over the surface: Mitsuba's alpha
// texture on roughconductor and roughdielectric (its luminance, clamped to
// [1e-4, 4]). A constant alpha is kept as one distribution.
class MicrofacetMap {
 public:
  MicrofacetMap(Microfacet constant)  // NOLINT: a constant is a map
      : type_(constant.type()), constant_(constant), maxAlpha_(constant.alpha()) {}
  MicrofacetMap(Microfacet::Type type, std::shared_ptr<Texture> alpha);
  Microfacet at(Vec2 uv) const {
    return alpha_ ? Microfacet(type_, clampAlpha(luminance(alpha_->eval(uv)))) : constant_;
  }
  // The widest lobe anywhere (a BSDF is near-specular only if it is narrow
  // everywhere).
  float maxAlpha() const { return maxAlpha_; }
  static float clampAlpha(float a) { return std::min(4.0f, std::max(a, 1e-4f)); }

 private:
  Microfacet::Type type_;
  Microfacet constant_{Microfacet::Type::Beckmann, 0.1f};
  std::shared_ptr<Texture> alpha_;
  float maxAlpha_;
};

// The distribution a rough BSDF's node names: `distribution` (beckmann, the
// default, or ggx), isotropic `alpha` (or equal alpha_u and alpha_v) in
// (0, 4], `sample_visible` true. Rejects anything else with the node's line.
Microfacet readMicrofacet(const PluginNode& node);
// The same, where `alpha` may also be a nested texture (values in [0, 4]).
MicrofacetMap readMicrofacetMap(const PluginNode& node);

}  // namespace kiln
