#include "render/bsdfs/conductor.h"

#include "render/bsdfs/conductor_presets.h"
#include "render/bsdfs/fresnel.h"
#include "render/scene/scene_xml.h"

namespace kiln {

bool SmoothConductorBSDF::sample(const Vec3& wo, float, Vec2, BSDFSample& out, Vec2 uv) const {
  if (wo.z <= 0) return false;
  out.wi = Vec3(-wo.x, -wo.y, wo.z);
  out.weight = tints_.reflectance(wo.z, uv);
  out.pdf = 1;
  out.delta = true;
  return true;
}

Color SmoothConductorBSDF::albedo(const Vec3& wo, Vec2 uv) const {
  return wo.z > 0 ? tints_.reflectance(wo.z, uv) : Color(0);
}

Color RoughConductorBSDF::eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  const Microfacet d = dist_.at(uv);
  if (wo.z <= 0 || wi.z <= 0) return Color(0);
  const Vec3 m = normalize(wo + wi);
  const float D = d.D(m);
  if (D == 0) return Color(0);
  const float G = d.G(wo, wi, m);
  return tints_.reflectance(dot(wi, m), uv) * (D * G / (4 * wo.z));
}

float RoughConductorBSDF::pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  const Microfacet d = dist_.at(uv);
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const Vec3 m = normalize(wo + wi);
  // Visible-normal density of m, times the Jacobian of reflection 1/(4 wo.m).
  return d.G1(wo, m) * d.D(m) / (4 * wo.z);
}

bool RoughConductorBSDF::sample(const Vec3& wo, float, Vec2 u, BSDFSample& out, Vec2 uv) const {
  const Microfacet d = dist_.at(uv);
  if (wo.z <= 0) return false;
  const Vec3 m = d.sampleVisible(wo, u);
  const Vec3 wi = reflect(wo, m);
  if (wi.z <= 0) return false;
  out.wi = wi;
  out.pdf = d.G1(wo, m) * d.D(m) / (4 * wo.z);
  if (!(out.pdf > 0)) return false;
  // eval / pdf: F D G1(wo) G1(wi) / (4 wo.z) over G1(wo) D / (4 wo.z).
  out.weight = tints_.reflectance(dot(wi, m), uv) * d.G1(wi, m);
  out.delta = false;
  return true;
}

Color RoughConductorBSDF::albedo(const Vec3& wo, Vec2 uv) const {
  return wo.z > 0 ? tints_.reflectance(wo.z, uv) : Color(0);
}

std::shared_ptr<BSDF> createConductor(const PluginNode& node, bool rough) {
  allowOnlyTextures(node, {"specular_reflectance", "eta", "k", "alpha", "alpha_u", "alpha_v"},
                    "a conductor");
  const std::string material = node.getString("material", "none");
  // Mitsuba's "none" is a perfect mirror: eta 0, k 1 give F = 1 at every angle.
  Color eta(0), k(1);
  if (material != "none") {
    if (node.has("eta") || node.has("k"))
      node.fail("give either material=\"" + material +
                "\" or eta and k, not both (as Mitsuba requires)");
    const ConductorPreset* preset = findConductorPreset(material);
    if (!preset) {
      std::vector<std::string> names = {"none"};
      for (const std::string& n : conductorPresetNames()) names.push_back(n);
      node.fail(unknownNameMessage("conductor material", material, names) +
                " (Mitsuba's presets), or give eta and k");
    }
    eta = preset->eta;
    k = preset->k;
  }
  ConductorTints tints(readNonNegativeTexture(node, "eta", eta),
                       readNonNegativeTexture(node, "k", k),
                       readNonNegativeTexture(node, "specular_reflectance", Color(1)));
  if (!rough) return std::make_shared<SmoothConductorBSDF>(std::move(tints));
  return std::make_shared<RoughConductorBSDF>(readMicrofacetMap(node), std::move(tints));
}

}  // namespace kiln
