#include "render/bsdfs/plastic.h"

#include "render/bsdfs/dielectric.h"
#include "render/bsdfs/fresnel.h"
#include "render/core/warp.h"
#include "render/scene/scene_xml.h"

namespace kiln {

float fresnelDiffuseReflectance(float eta) {
  if (eta < 1) return -1.4399f * eta * eta + 0.7099f * eta + 0.6681f + 0.0636f / eta;
  const float i = 1 / eta, i2 = i * i, i3 = i2 * i, i4 = i3 * i, i5 = i4 * i;
  return 0.919317f - 3.4793f * i + 6.75335f * i2 - 7.80989f * i3 + 4.98554f * i4 - 1.36881f * i5;
}

PlasticBSDF::PlasticBSDF(std::shared_ptr<Texture> diffuse, std::shared_ptr<Texture> specular,
                         float eta, bool nonlinear)
    : diffuse_(std::move(diffuse)),
      specular_(std::move(specular)),
      eta_(eta),
      invEta2_(1 / (eta * eta)),
      fdrInt_(fresnelDiffuseReflectance(1 / eta)),
      nonlinear_(nonlinear) {
  const float s = specular_->meanValue();
  const float d = 0.5f * (diffuse_->minValue() + diffuse_->maxValue());
  specularWeight_ = s + d > 0 ? s / (s + d) : 0.5f;
}

float PlasticBSDF::specularProbability(float cosO) const {
  const float Fi = fresnelDielectric(cosO, eta_).F;
  const float a = Fi * specularWeight_, b = (1 - Fi) * (1 - specularWeight_);
  return a + b > 0 ? a / (a + b) : 0;
}

Color PlasticBSDF::eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  if (wo.z <= 0 || wi.z <= 0) return Color(0);
  const float Fi = fresnelDielectric(wo.z, eta_).F, Fo = fresnelDielectric(wi.z, eta_).F;
  Color d = diffuse_->eval(uv);
  for (int c = 0; c < 3; ++c) d[c] /= 1 - (nonlinear_ ? d[c] * fdrInt_ : fdrInt_);
  return d * (cosineHemispherePdf(wi) * invEta2_ * (1 - Fi) * (1 - Fo));
}

float PlasticBSDF::pdf(const Vec3& wo, const Vec3& wi, Vec2) const {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  return (1 - specularProbability(wo.z)) * cosineHemispherePdf(wi);
}

bool PlasticBSDF::sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const {
  if (wo.z <= 0) return false;
  const float ps = specularProbability(wo.z);
  if (uLobe < ps) {
    out.wi = Vec3(-wo.x, -wo.y, wo.z);
    out.weight = specular_->eval(uv) * (fresnelDielectric(wo.z, eta_).F / ps);
    out.pdf = ps;
    out.delta = true;
    return true;
  }
  out.wi = squareToCosineHemisphere(u);
  out.pdf = (1 - ps) * cosineHemispherePdf(out.wi);
  if (!(out.pdf > 0)) return false;
  out.weight = eval(wo, out.wi, uv) / out.pdf;
  out.delta = false;
  return true;
}

Color PlasticBSDF::albedo(const Vec3& wo, Vec2 uv) const {
  return wo.z > 0 ? diffuse_->eval(uv) : Color(0);
}

std::shared_ptr<BSDF> createPlastic(const PluginNode& node) {
  const float in = readIOR(node, "int_ior", "polypropylene"), ext = readIOR(node, "ext_ior", "air");
  auto d = readReflectanceTexture(node, "diffuse_reflectance", Color(0.5f));
  const auto s = readNonNegativeTexture(node, "specular_reflectance", Color(1));
  allowOnlyTextures(node, {"diffuse_reflectance", "specular_reflectance"}, "plastic");
  return std::make_shared<PlasticBSDF>(d, s, in / ext, node.getBool("nonlinear", false));
}

}  // namespace kiln
