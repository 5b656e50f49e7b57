// Microfacet distributions (Beckmann, GGX), isotropic or anisotropic, with
// Smith shadowing and sampling of the distribution of visible normals (Heitz
// 2014/2018; Jakob 2014 for Beckmann). Local frame: z is the macro-surface
// normal, x the direction alpha_u measures roughness along (dp/du, as
// Mitsuba's shading frame), y alpha_v's.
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
  Microfacet(Type type, float alpha) : Microfacet(type, alpha, alpha) {}
  Microfacet(Type type, float alphaU, float alphaV)
      : type_(type), alphaU_(alphaU), alphaV_(alphaV) {}

  float D(const Vec3& m) const;
  // Exact Smith masking for this distribution (so that sampling and pdf agree).
  float G1(const Vec3& v, const Vec3& m) const;
  float G(const Vec3& wo, const Vec3& wi, const Vec3& m) const { return G1(wo, m) * G1(wi, m); }
  // A visible normal for direction wo (wo.z > 0), and its density
  // G1(wo) max(0, wo.m) D(m) / wo.z.
  Vec3 sampleVisible(const Vec3& wo, Vec2 u) const;
  float pdfVisible(const Vec3& wo, const Vec3& m) const;

  Type type() const { return type_; }
  float alphaU() const { return alphaU_; }
  float alphaV() const { return alphaV_; }
  bool isAnisotropic() const { return alphaU_ != alphaV_; }

 private:
  Vec2 sampleVisible11(float cosThetaI, Vec2 u) const;  // Beckmann, alpha = 1
  // alpha^2 of the slope distribution in m's azimuth (for D) and of the
  // profile seen from v's azimuth (for Smith's Lambda).
  float slopeAlpha2(const Vec3& m) const;
  float profileAlpha(const Vec3& v) const;
  Type type_;
  float alphaU_, alphaV_;
};

// A distribution whose roughness may vary over the surface: Mitsuba's alpha
// (or alpha_u and alpha_v) textures on roughconductor and roughdielectric
// (their luminance, clamped to [1e-4, 4]). Constant roughness is kept as one
// distribution.
class MicrofacetMap {
 public:
  MicrofacetMap(Microfacet constant)  // NOLINT: a constant is a map
      : type_(constant.type()),
        constant_(constant),
        maxAlpha_(std::max(constant.alphaU(), constant.alphaV())),
        anisotropic_(constant.isAnisotropic()) {}
  // `alphaV` may be `alphaU` itself (isotropic).
  MicrofacetMap(Microfacet::Type type, std::shared_ptr<Texture> alphaU,
                std::shared_ptr<Texture> alphaV);
  Microfacet at(Vec2 uv) const {
    if (!alphaU_) return constant_;
    const float u = clampAlpha(alphaU_->evalScalar(uv));
    return Microfacet(type_, u, alphaV_ == alphaU_ ? u : clampAlpha(alphaV_->evalScalar(uv)));
  }
  // The widest lobe anywhere (a BSDF is near-specular only if it is narrow
  // everywhere).
  float maxAlpha() const { return maxAlpha_; }
  // True when the lobe may depend on the azimuth (its frame must then follow
  // dp/du).
  bool isAnisotropic() const { return anisotropic_; }
  static float clampAlpha(float a) { return std::min(4.0f, std::max(a, 1e-4f)); }

 private:
  Microfacet::Type type_;
  Microfacet constant_{Microfacet::Type::Beckmann, 0.1f};
  std::shared_ptr<Texture> alphaU_, alphaV_;
  float maxAlpha_;
  bool anisotropic_;
};

// The distribution a rough BSDF's node names, read as Mitsuba reads it:
// `distribution` (beckmann, the default, or ggx); either `alpha` or both
// `alpha_u` and `alpha_v`, each in (0, 4]; `sample_visible` true. Rejects
// anything else with the node's line. Isotropic only (roughplastic).
Microfacet readMicrofacet(const PluginNode& node);
// The same, where the roughness may be anisotropic and each alpha a nested
// texture (values in [0, 4]).
MicrofacetMap readMicrofacetMap(const PluginNode& node);

}  // namespace kiln
