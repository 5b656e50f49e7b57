#include "render/bsdfs/rough_plastic.h"

#include <cmath>
#include <map>
#include <mutex>
#include <tuple>

#include "render/bsdfs/dielectric.h"
#include "render/bsdfs/fresnel.h"
#include "render/core/warp.h"
#include "render/scene/scene_xml.h"

namespace kiln {

namespace {

constexpr int kTableSize = 64;

// The n-point Gauss-Legendre rule on [-1, 1]: nodes and weights (Newton on
// P_n).
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n);
};

GaussLegendre::GaussLegendre(int n) : x(size_t(n)), w(size_t(n)) {
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double step = p1 / dp;
      z -= step;
      if (std::abs(step) < 1e-15) break;
    }
    x[size_t(i)] = z;
    w[size_t(i)] = 2 / ((1 - z * z) * dp * dp);
  }
}

// The coating's reflectance (reflect) or transmittance (!reflect) for light
// arriving along wi, over the visible normals: E[F G1(wr)] or
// E[(1 - F) G1(wt)], by an n x n Gauss-Legendre rule over the sample square.
double coatingIntegral(const Microfacet& dist, const Vec3& wi, float eta, bool reflect) {
  static const GaussLegendre coarse(32), fine(128);
  const GaussLegendre& rule = eta > 1 ? coarse : fine;
  const std::vector<double>&x = rule.x, &w = rule.w;
  const int n = int(x.size());
  double sum = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const Vec2 u{float(0.5 * x[size_t(a)] + 0.5), float(0.5 * x[size_t(b)] + 0.5)};
      const Vec3 m = dist.sampleVisible(wi, u);
      const DielectricFresnel fr = fresnelDielectric(dot(wi, m), eta);
      float value;
      if (reflect) {
        const Vec3 wr = kiln::reflect(wi, m);
        value = wr.z > 0 ? fr.F * dist.G1(wr, m) : 0;
      } else {
        const Vec3 wt = m * (dot(wi, m) * fr.etaTI + fr.cosThetaT) - wi * fr.etaTI;
        value = wt.z * wi.z < 0 ? (1 - fr.F) * dist.G1(wt, m) : 0;
      }
      sum += value * w[size_t(a)] * w[size_t(b)] * 0.25;
    }
  return sum;
}

RoughCoating computeCoating(const Microfacet& dist, float eta) {
  RoughCoating c;
  c.transmittance.resize(kTableSize);
  double reflectance = 0;
  for (int i = 0; i < kTableSize; ++i) {
    const float mu = std::max(1e-6f, float(i) / (kTableSize - 1));
    const Vec3 wi(std::sqrt(1 - mu * mu), 0, mu);
    c.transmittance[size_t(i)] = float(coatingIntegral(dist, wi, eta, false));
    reflectance += coatingIntegral(dist, wi, 1 / eta, true) * mu;
  }
  // Mitsuba's hemispherical average: 2 x the mean of R(mu) mu over the table.
  c.internalReflectance = float(2 * reflectance / kTableSize);
  return c;
}

}  // namespace

float RoughCoating::transmittanceAt(float mu) const {
  const float x = std::clamp(mu, 0.0f, 1.0f) * float(transmittance.size() - 1);
  const size_t i = std::min(size_t(x), transmittance.size() - 2);
  const float f = x - float(i);
  return transmittance[i] * (1 - f) + transmittance[i + 1] * f;
}

std::shared_ptr<const RoughCoating> roughCoating(const Microfacet& dist, float eta) {
  static std::mutex mutex;
  static std::map<std::tuple<int, float, float>, std::shared_ptr<const RoughCoating>> cache;
  const auto key = std::make_tuple(int(dist.type()), dist.alphaU(), eta);
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[key];
  if (!slot) slot = std::make_shared<RoughCoating>(computeCoating(dist, eta));
  return slot;
}

RoughPlasticBSDF::RoughPlasticBSDF(Microfacet dist, float eta, std::shared_ptr<Texture> diffuse,
                                   std::shared_ptr<Texture> specular, bool nonlinear)
    : dist_(dist),
      eta_(eta),
      invEta2_(1 / (eta * eta)),
      diffuse_(std::move(diffuse)),
      specular_(std::move(specular)),
      coating_(roughCoating(dist, eta)),
      nonlinear_(nonlinear) {
  const float d = diffuse_->meanValue(), s = specular_->meanValue();
  specularWeight_ = s + d > 0 ? s / (s + d) : 0.5f;
}

float RoughPlasticBSDF::specularProbability(float cosO) const {
  const float t = coating_->transmittanceAt(cosO);
  const float a = (1 - t) * specularWeight_, b = t * (1 - specularWeight_);
  return a + b > 0 ? a / (a + b) : 0;
}

Color RoughPlasticBSDF::eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  if (wo.z <= 0 || wi.z <= 0) return Color(0);
  const Vec3 m = normalize(wo + wi);
  Color value(0);
  const float D = dist_.D(m);
  if (D > 0) {
    const float F = fresnelDielectric(dot(wo, m), eta_).F;
    value = specular_->eval(uv) * (F * D * dist_.G(wo, wi, m) / (4 * wo.z));
  }
  Color d = diffuse_->eval(uv);
  const float rInt = coating_->internalReflectance;
  for (int c = 0; c < 3; ++c) d[c] /= 1 - (nonlinear_ ? d[c] * rInt : rInt);
  const float t = coating_->transmittanceAt(wo.z) * coating_->transmittanceAt(wi.z);
  return value + d * (kInvPi * invEta2_ * wi.z * t);
}

float RoughPlasticBSDF::pdf(const Vec3& wo, const Vec3& wi, Vec2) const {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const float ps = specularProbability(wo.z);
  const Vec3 m = normalize(wo + wi);
  return ps * dist_.D(m) * dist_.G1(wo, m) / (4 * wo.z) + (1 - ps) * cosineHemispherePdf(wi);
}

bool RoughPlasticBSDF::sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const {
  if (wo.z <= 0) return false;
  if (uLobe < specularProbability(wo.z)) {
    out.wi = reflect(wo, dist_.sampleVisible(wo, u));
    if (out.wi.z <= 0) return false;
  } else {
    out.wi = squareToCosineHemisphere(u);
  }
  out.pdf = pdf(wo, out.wi, uv);
  if (!(out.pdf > 0)) return false;
  out.weight = eval(wo, out.wi, uv) / out.pdf;
  out.delta = false;
  return true;
}

Color RoughPlasticBSDF::albedo(const Vec3& wo, Vec2 uv) const {
  return wo.z > 0 ? diffuse_->eval(uv) : Color(0);
}

std::shared_ptr<BSDF> createRoughPlastic(const PluginNode& node) {
  const float in = readIOR(node, "int_ior", "polypropylene"), ext = readIOR(node, "ext_ior", "air");
  if (in == ext) node.fail("int_ior and ext_ior must differ (the coating would be invisible)");
  allowOnlyTextures(node, {"diffuse_reflectance", "specular_reflectance"}, "roughplastic");
  auto d = readReflectanceTexture(node, "diffuse_reflectance", Color(0.5f));
  // Absent, 1: Mitsuba's null texture, which reflects as the coating does.
  auto s = readNonNegativeTexture(node, "specular_reflectance", Color(1));
  return std::make_shared<RoughPlasticBSDF>(readMicrofacet(node), in / ext, d, s,
                                            node.getBool("nonlinear", false));
}

}  // namespace kiln
