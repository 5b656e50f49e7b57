#include "render/bsdfs/microfacet.h"

#include <cmath>

#include "render/scene/scene_xml.h"

namespace kiln {

namespace {

constexpr double kSqrtPi = 1.7724538509055160273;

// Inverse error function: Giles' approximation, then two Newton steps on erf.
double erfinv(double x) {
  x = std::clamp(x, -1 + 1e-15, 1 - 1e-15);
  double w = -std::log((1 - x) * (1 + x)), p;
  if (w < 5) {
    w -= 2.5;
    p = 2.81022636e-08;
    p = 3.43273939e-07 + p * w;
    p = -3.5233877e-06 + p * w;
    p = -4.39150654e-06 + p * w;
    p = 0.00021858087 + p * w;
    p = -0.00125372503 + p * w;
    p = -0.00417768164 + p * w;
    p = 0.246640727 + p * w;
    p = 1.50140941 + p * w;
  } else {
    w = std::sqrt(w) - 3;
    p = -0.000200214257;
    p = 0.000100950558 + p * w;
    p = 0.00134934322 + p * w;
    p = -0.00367342844 + p * w;
    p = 0.00573950773 + p * w;
    p = -0.0076224613 + p * w;
    p = 0.00943887047 + p * w;
    p = 1.00167406 + p * w;
    p = 2.83297682 + p * w;
  }
  double y = p * x;
  for (int i = 0; i < 2; ++i) y -= (std::erf(y) - x) / (2 / kSqrtPi * std::exp(-y * y));
  return y;
}

float tanTheta(const Vec3& v) {
  const float s2 = std::max(0.0f, 1 - v.z * v.z);
  return std::sqrt(s2) / v.z;
}

}  // namespace

float Microfacet::slopeAlpha2(const Vec3& m) const {
  if (alphaU_ == alphaV_) return alphaU_ * alphaU_;
  const float x2 = m.x * m.x, y2 = m.y * m.y;
  if (x2 + y2 == 0) return alphaU_ * alphaV_;
  return (x2 + y2) / (x2 / (alphaU_ * alphaU_) + y2 / (alphaV_ * alphaV_));
}

float Microfacet::profileAlpha(const Vec3& v) const {
  if (alphaU_ == alphaV_) return alphaU_;
  const float x2 = v.x * v.x, y2 = v.y * v.y;
  if (x2 + y2 == 0) return alphaU_;
  return std::sqrt((x2 * alphaU_ * alphaU_ + y2 * alphaV_ * alphaV_) / (x2 + y2));
}

float Microfacet::D(const Vec3& m) const {
  if (m.z <= 0) return 0;
  const float c2 = m.z * m.z, t2 = std::max(0.0f, 1 - c2) / c2, a2 = slopeAlpha2(m),
              area = alphaU_ * alphaV_;
  if (type_ == Type::Beckmann) return std::exp(-t2 / a2) / (kPi * area * c2 * c2);
  const float d = 1 + t2 / a2;
  return 1 / (kPi * area * c2 * c2 * d * d);
}

float Microfacet::G1(const Vec3& v, const Vec3& m) const {
  if (dot(v, m) * v.z <= 0) return 0;
  const float t = std::abs(tanTheta(v));
  if (t == 0) return 1;
  const float alpha = profileAlpha(v);
  if (type_ == Type::Beckmann) {
    const double a = 1.0 / (alpha * t);
    if (a > 6) return 1;  // Lambda < 1e-17
    const double lambda = 0.5 * (std::erf(a) - 1) + std::exp(-a * a) / (2 * a * kSqrtPi);
    return float(1 / (1 + lambda));
  }
  const float at = alpha * t;
  return 2 / (1 + std::sqrt(1 + at * at));
}

// Jakob 2014, "An Improved Visible Normal Sampling Routine for the Beckmann
// Distribution": invert the slope CDF by a safeguarded Newton iteration.
Vec2 Microfacet::sampleVisible11(float cosThetaI, Vec2 u) const {
  if (cosThetaI > 0.9999f) {
    const double r = std::sqrt(-std::log(std::max(1e-12, 1.0 - u.x)));
    const double phi = 2 * M_PI * u.y;
    return {float(r * std::cos(phi)), float(r * std::sin(phi))};
  }
  const double cosI = cosThetaI, sinI = std::sqrt(std::max(0.0, 1 - cosI * cosI));
  const double tanI = sinI / cosI, cotI = 1 / tanI;
  double a = -1, c = std::erf(cotI);
  const double sx = std::max(double(u.x), 1e-6);
  const double thetaI = std::acos(cosI);
  const double fit = 1 + thetaI * (-0.876 + thetaI * (0.4265 - 0.0594 * thetaI));
  double b = c - (1 + c) * std::pow(1 - sx, fit);
  const double norm = 1 / (1 + c + tanI * std::exp(-cotI * cotI) / kSqrtPi);
  for (int it = 0; it < 20; ++it) {
    if (!(b >= a && b <= c)) b = 0.5 * (a + c);
    const double ie = erfinv(b);
    const double value = norm * (1 + b + tanI * std::exp(-ie * ie) / kSqrtPi) - sx;
    const double deriv = norm * (1 - ie * tanI);
    if (std::abs(value) < 1e-7) break;
    (value > 0 ? c : a) = b;
    b -= value / deriv;
  }
  return {float(erfinv(b)), float(erfinv(2 * std::max(double(u.y), 1e-6) - 1))};
}

Vec3 Microfacet::sampleVisible(const Vec3& wo, Vec2 u) const {
  if (type_ == Type::GGX) {
    // Heitz 2018: a point on the hemisphere's projected half-disk.
    const Vec3 vh = normalize(Vec3(alphaU_ * wo.x, alphaV_ * wo.y, wo.z));
    const float lensq = vh.x * vh.x + vh.y * vh.y;
    const Vec3 t1 = lensq > 0 ? Vec3(-vh.y, vh.x, 0) / std::sqrt(lensq) : Vec3(1, 0, 0);
    const Vec3 t2 = cross(vh, t1);
    const float r = std::sqrt(u.x), phi = 2 * kPi * u.y;
    const float p1 = r * std::cos(phi);
    float p2 = r * std::sin(phi);
    const float s = 0.5f * (1 + vh.z);
    p2 = (1 - s) * std::sqrt(std::max(0.0f, 1 - p1 * p1)) + s * p2;
    const Vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1 - p1 * p1 - p2 * p2));
    return normalize(Vec3(alphaU_ * nh.x, alphaV_ * nh.y, std::max(1e-6f, nh.z)));
  }
  // Beckmann: stretch to alpha = 1, sample slopes, rotate back and unstretch.
  const Vec3 wi = normalize(Vec3(alphaU_ * wo.x, alphaV_ * wo.y, wo.z));
  const float sinT = std::sqrt(std::max(0.0f, 1 - wi.z * wi.z));
  const float cosP = sinT > 0 ? wi.x / sinT : 1, sinP = sinT > 0 ? wi.y / sinT : 0;
  Vec2 sl = sampleVisible11(wi.z, u);
  const float sx = (cosP * sl.x - sinP * sl.y) * alphaU_;
  const float sy = (sinP * sl.x + cosP * sl.y) * alphaV_;
  return normalize(Vec3(-sx, -sy, 1));
}

float Microfacet::pdfVisible(const Vec3& wo, const Vec3& m) const {
  if (wo.z <= 0) return 0;
  return G1(wo, m) * std::max(0.0f, dot(wo, m)) * D(m) / wo.z;
}

MicrofacetMap::MicrofacetMap(Microfacet::Type type, std::shared_ptr<Texture> alphaU,
                             std::shared_ptr<Texture> alphaV)
    : type_(type),
      alphaU_(std::move(alphaU)),
      alphaV_(std::move(alphaV)),
      maxAlpha_(clampAlpha(std::max(alphaU_->maxValue(), alphaV_->maxValue()))),
      anisotropic_(alphaU_ != alphaV_) {}

namespace {

Microfacet::Type readDistribution(const PluginNode& node) {
  const std::string d = node.getString("distribution", "beckmann");
  if (!node.getBool("sample_visible", true))
    node.fail("sample_visible=false is not supported: Kiln always samples visible normals");
  if (d == "ggx") return Microfacet::Type::GGX;
  if (d != "beckmann") node.fail("distribution must be beckmann or ggx, not \"" + d + "\"");
  return Microfacet::Type::Beckmann;
}

// Mitsuba's rule: `alpha` alone, or `alpha_u` and `alpha_v` together, each a
// value or a nested texture. True for the pair.
bool readsAlphaPair(const PluginNode& node) {
  const bool u = node.has("alpha_u") || hasNestedTexture(node, "alpha_u"),
             v = node.has("alpha_v") || hasNestedTexture(node, "alpha_v");
  if (!u && !v) return false;
  if (!u || !v) node.fail("give both alpha_u and alpha_v (or one alpha), as Mitsuba requires");
  if (node.has("alpha") || hasNestedTexture(node, "alpha"))
    node.fail("give either alpha or alpha_u and alpha_v, not both (as Mitsuba requires)");
  return true;
}

float readAlpha(const PluginNode& node, const std::string& name) {
  const float alpha = float(node.getFloat(name, 0.1));
  if (!(alpha > 0) || alpha > 4)
    node.fail(name + " must lie in (0, 4]; got " + std::to_string(alpha));
  // Below ~1e-4 the lobe is narrower than float directions resolve.
  return std::max(alpha, 1e-4f);
}

std::shared_ptr<Texture> readAlphaTexture(const PluginNode& node, const std::string& name) {
  if (!hasNestedTexture(node, name))
    return std::make_shared<ConstantTexture>(Color(readAlpha(node, name)));
  auto alpha = readTexture(node, name, Color(0.1f));
  if (alpha->minValue() < 0 || alpha->maxValue() > 4 || !std::isfinite(alpha->maxValue()))
    node.fail("the " + name + " texture's values must lie in [0, 4]");
  return alpha;
}

}  // namespace

MicrofacetMap readMicrofacetMap(const PluginNode& node) {
  if (readsAlphaPair(node)) {
    if (!hasNestedTexture(node, "alpha_u") && !hasNestedTexture(node, "alpha_v"))
      return Microfacet(readDistribution(node), readAlpha(node, "alpha_u"),
                        readAlpha(node, "alpha_v"));
    return MicrofacetMap(readDistribution(node), readAlphaTexture(node, "alpha_u"),
                         readAlphaTexture(node, "alpha_v"));
  }
  if (!hasNestedTexture(node, "alpha")) return readMicrofacet(node);
  auto alpha = readAlphaTexture(node, "alpha");
  return MicrofacetMap(readDistribution(node), alpha, alpha);
}

Microfacet readMicrofacet(const PluginNode& node) {
  const Microfacet::Type type = readDistribution(node);
  if (!readsAlphaPair(node)) return Microfacet(type, readAlpha(node, "alpha"));
  const float au = readAlpha(node, "alpha_u"), av = readAlpha(node, "alpha_v");
  if (au != av)
    node.fail("anisotropic roughness (alpha_u != alpha_v) is not supported here, as in Mitsuba");
  return Microfacet(type, au);
}

}  // namespace kiln
