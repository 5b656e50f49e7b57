#include "render/lights/area.h"

#include <algorithm>

#include "render/core/warp.h"
#include "render/shapes/shape.h"

namespace kiln {

AreaLight::AreaLight(const Shape& shape, std::shared_ptr<const Texture> radiance)
    : shape_(shape), radiance_(radiance->meanValue()), texture_(std::move(radiance)) {}

Color AreaLight::radianceAt(const ShapeSample& ss) const {
  return texture_ ? texture_->eval(shape_.uvAt(ss)) : radiance_;
}

float AreaLight::power() const {
  return kPi * shape_.area() * std::max(luminance(radiance_), 1e-6f);
}

bool AreaLight::sampleLi(const Vec3& ref, float uSelect, Vec2 u, LightSample& out) const {
  out.infinite = false;
  ShapeSample ss;
  if (!shape_.sampleToward(ref, uSelect, u, ss)) return false;
  const Vec3 wo = ref - ss.p;  // from the light toward the reference point
  out.p = ss.p;
  out.n = ss.n;
  out.pError = ss.pError;
  out.light = &shape_;
  out.Le = dot(ss.n, wo) > 0 ? radianceAt(ss) : Color(0);
  out.pdf = ss.pdf * pmf;
  return out.pdf > 0;
}

bool AreaLight::sampleLe(float uSelect, Vec2 uPos, Vec2 uDir, EmissionSample& out) const {
  ShapeSample ss;
  if (!shape_.sampleArea(uSelect, uPos, ss)) return false;
  const Vec3 local = squareToCosineHemisphere(uDir);
  out.p = ss.p;
  out.n = ss.n;
  out.pError = ss.pError;
  out.dir = Frame(ss.n).toWorld(local);
  out.Le = radianceAt(ss);
  out.pdfPos = double(pmf) * double(ss.pdf);
  out.pdfDir = double(local.z) * kInvPi;
  out.light = &shape_;
  out.infinite = false;
  return out.pdfPos > 0 && out.pdfDir > 0;
}

Color AreaLight::L(const Hit& onLight, const Vec3& wo) const {
  return dot(onLight.ng, wo) <= 0 ? Color(0) : radiance(onLight.uv);
}

float AreaLight::pdfLi(const Vec3& ref, const Hit& onLight) const {
  if (pmf == 0) return 0;
  return pmf * shape_.pdfToward(ref, onLight);
}

}  // namespace kiln
