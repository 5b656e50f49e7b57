// Isotropic microfacet distributions (Beckmann, GGX) with Smith shadowing and
// sampling of the distribution of visible normals (Heitz 2014/2018; Jakob 2014
// for Beckmann). Local frame: z is the macro-surface normal.
#pragma once

#include "render/core/math.h"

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

// The distribution a rough BSDF's node names: `distribution` (beckmann, the
// default, or ggx), isotropic `alpha` (or equal alpha_u and alpha_v) in
// (0, 4], `sample_visible` true. Rejects anything else with the node's line.
Microfacet readMicrofacet(const PluginNode& node);

}  // namespace kiln
