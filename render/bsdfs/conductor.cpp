#include "render/bsdfs/conductor.h"

#include "render/bsdfs/fresnel.h"
#include "render/scene/scene_xml.h"

namespace kiln {

bool SmoothConductorBSDF::sample(const Vec3& wo, float, Vec2, BSDFSample& out, Vec2 uv) const {
  if (wo.z <= 0) return false;
  out.wi = Vec3(-wo.x, -wo.y, wo.z);
  out.weight = spec_->eval(uv) * fresnelConductor(wo.z, eta_, k_);
  out.pdf = 1;
  out.delta = true;
  return true;
}

Color SmoothConductorBSDF::albedo(const Vec3& wo, Vec2 uv) const {
  return wo.z > 0 ? spec_->eval(uv) * fresnelConductor(wo.z, eta_, k_) : Color(0);
}

Color RoughConductorBSDF::eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  if (wo.z <= 0 || wi.z <= 0) return Color(0);
  const Vec3 m = normalize(wo + wi);
  const float D = dist_.D(m);
  if (D == 0) return Color(0);
  const float G = dist_.G(wo, wi, m);
  return spec_->eval(uv) * fresnelConductor(dot(wi, m), eta_, k_) * (D * G / (4 * wo.z));
}

float RoughConductorBSDF::pdf(const Vec3& wo, const Vec3& wi, Vec2) const {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const Vec3 m = normalize(wo + wi);
  // Visible-normal density of m, times the Jacobian of reflection 1/(4 wo.m).
  return dist_.G1(wo, m) * dist_.D(m) / (4 * wo.z);
}

bool RoughConductorBSDF::sample(const Vec3& wo, float, Vec2 u, BSDFSample& out, Vec2 uv) const {
  if (wo.z <= 0) return false;
  const Vec3 m = dist_.sampleVisible(wo, u);
  const Vec3 wi = reflect(wo, m);
  if (wi.z <= 0) return false;
  out.wi = wi;
  out.pdf = dist_.G1(wo, m) * dist_.D(m) / (4 * wo.z);
  if (!(out.pdf > 0)) return false;
  // eval / pdf: F D G1(wo) G1(wi) / (4 wo.z) over G1(wo) D / (4 wo.z).
  out.weight = spec_->eval(uv) * fresnelConductor(dot(wi, m), eta_, k_) * dist_.G1(wi, m);
  out.delta = false;
  return true;
}

Color RoughConductorBSDF::albedo(const Vec3& wo, Vec2 uv) const {
  return wo.z > 0 ? spec_->eval(uv) * fresnelConductor(wo.z, eta_, k_) : Color(0);
}

std::shared_ptr<BSDF> createConductor(const PluginNode& node, bool rough) {
  allowOnlyTextures(node, {"specular_reflectance"}, "a conductor");
  const std::string material = node.getString("material", "none");
  // Mitsuba's "none" is a perfect mirror: eta 0, k 1 give F = 1 at every angle.
  if (material != "none" && !(node.has("eta") && node.has("k")))
    node.fail(
        "named conductor materials need spectral data Kiln does not ship; give <rgb "
        "name=\"eta\"> and <rgb name=\"k\"> instead of material=\"" +
        material + "\"");
  const Color eta = node.getRGB("eta", Color(0));
  const Color k = node.getRGB("k", Color(1));
  const auto spec = readNonNegativeTexture(node, "specular_reflectance", Color(1));
  if (minComponent(eta) < 0 || minComponent(k) < 0) node.fail("eta and k must be non-negative");
  std::shared_ptr<BSDF> result;
  if (!rough) {
    result = std::make_shared<SmoothConductorBSDF>(eta, k, spec);
  } else {
    result = std::make_shared<RoughConductorBSDF>(readMicrofacet(node), eta, k, spec);
  }
  return result;
}

}  // namespace kiln
