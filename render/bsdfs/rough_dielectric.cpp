#include "render/bsdfs/rough_dielectric.h"

#include <cmath>

#include "render/bsdfs/dielectric.h"
#include "render/bsdfs/fresnel.h"
#include "render/scene/scene_xml.h"

namespace kiln {

namespace {

Vec3 toUpper(const Vec3& v) {
  return v.z < 0 ? -v : v;
}

}  // namespace

bool RoughDielectricBSDF::halfVector(const Vec3& wo, const Vec3& wi, Vec3& m, float& eta) const {
  if (wo.z == 0 || wi.z == 0) return false;
  eta = wo.z > 0 ? eta_ : 1 / eta_;
  const bool reflect = wo.z * wi.z > 0;
  const Vec3 h = wo + wi * (reflect ? 1 : eta);
  const float len = length(h);
  if (!(len > 0)) return false;
  m = toUpper(h / len);
  // Micro- and macro-surface must agree on each direction's side.
  return dot(wo, m) * wo.z > 0 && dot(wi, m) * wi.z > 0;
}

Color RoughDielectricBSDF::eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  const Microfacet d = dist_.at(uv);
  Vec3 m;
  float eta;
  if (!halfVector(wo, wi, m, eta)) return Color(0);
  const float D = d.D(m);
  if (D == 0) return Color(0);
  const float F = fresnelDielectric(dot(wo, m), eta_).F, G = d.G(wo, wi, m);
  if (wo.z * wi.z > 0) return tints_.reflect->eval(uv) * (F * D * G / (4 * std::abs(wo.z)));
  // Radiance's (1/eta)^2 cancels the Jacobian's eta^2.
  const float om = dot(wo, m), im = dot(wi, m), denom = om + eta * im;
  return tints_.transmit->eval(uv) * std::abs((1 - F) * D * G * om * im / (wo.z * denom * denom));
}

float RoughDielectricBSDF::pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  const Microfacet d = dist_.at(uv);
  Vec3 m;
  float eta;
  if (!halfVector(wo, wi, m, eta)) return 0;
  const bool reflect = wo.z * wi.z > 0;
  const float om = dot(wo, m), im = dot(wi, m), denom = om + eta * im;
  const float jacobian = reflect ? 1 / (4 * im) : eta * eta * im / (denom * denom);
  const float F = fresnelDielectric(om, eta_).F;
  return d.pdfVisible(toUpper(wo), m) * (reflect ? F : 1 - F) * std::abs(jacobian);
}

bool RoughDielectricBSDF::sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out,
                                 Vec2 uv) const {
  const Microfacet d = dist_.at(uv);
  if (wo.z == 0) return false;
  const Vec3 m = d.sampleVisible(toUpper(wo), u);
  float pdf = d.pdfVisible(toUpper(wo), m);
  if (!(pdf > 0)) return false;
  const DielectricFresnel fr = fresnelDielectric(dot(wo, m), eta_);
  const float om = dot(wo, m);
  float jacobian;
  if (uLobe <= fr.F) {
    out.wi = reflect(wo, m);
    out.weight = tints_.reflect->eval(uv);
    pdf *= fr.F;
    jacobian = 1 / (4 * dot(out.wi, m));
  } else {
    out.wi = m * (om * fr.etaTI + fr.cosThetaT) - wo * fr.etaTI;
    out.weight = tints_.transmit->eval(uv) * (fr.etaTI * fr.etaTI);
    pdf *= 1 - fr.F;
    const float im = dot(out.wi, m), denom = om + fr.etaIT * im;
    jacobian = fr.etaIT * fr.etaIT * im / (denom * denom);
  }
  out.weight = out.weight * d.G1(out.wi, m);
  out.pdf = pdf * std::abs(jacobian);
  out.delta = false;
  return out.pdf > 0 && std::isfinite(out.pdf) && !isBlack(out.weight);
}

float RoughDielectricBSDF::adjointScale(const Vec3& wo, const Vec3& wi) const {
  if (wo.z * wi.z >= 0) return 1;
  const float eta = wo.z > 0 ? eta_ : 1 / eta_;
  return eta * eta;
}

std::shared_ptr<BSDF> createRoughDielectric(const PluginNode& node) {
  const float in = readIOR(node, "int_ior", "bk7"), ext = readIOR(node, "ext_ior", "air");
  if (in == ext)
    node.fail("int_ior and ext_ior must differ (Mitsuba refuses an invisible interface)");
  return std::make_shared<RoughDielectricBSDF>(
      readMicrofacetMap(node), in / ext, readDielectricTints(node, "a roughdielectric", true));
}

}  // namespace kiln
