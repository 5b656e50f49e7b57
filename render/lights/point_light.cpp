#include "render/lights/point_light.h"

#include <algorithm>

#include "render/core/warp.h"
#include "render/lights/emitter.h"
#include "render/scene/scene_xml.h"

namespace kiln {

bool PointLight::sampleLi(const Vec3& ref, float, Vec2, LightSample& out) const {
  const Vec3 d = ref - p_;
  const float dist2 = lengthSquared(d);
  if (!(dist2 > 0)) return false;
  out.p = p_;
  out.n = Vec3(0);
  out.pError = Vec3(0);
  out.infinite = false;
  out.light = nullptr;
  out.delta = true;
  out.Le = intensity(d / std::sqrt(dist2)) / dist2;
  out.pdf = pmf;
  return out.pdf > 0;
}

bool PointLight::sampleLe(float, Vec2, Vec2 uDir, EmissionSample& out) const {
  double pdfDir = 0;
  out.dir = sampleDirection(uDir, pdfDir);
  out.p = p_;
  out.n = Vec3(0);
  out.pError = Vec3(0);
  out.Le = intensity(out.dir);
  out.pdfPos = pmf;
  out.pdfDir = pdfDir;
  out.light = nullptr;
  out.infinite = false;
  out.delta = true;
  return out.pdfPos > 0 && out.pdfDir > 0;
}

Vec3 PointLight::sampleDirection(Vec2 u, double& pdf) const {
  pdf = uniformSpherePdf();
  return squareToUniformSphere(u);
}

double PointLight::pdfEmitDir(const Vec3&) const {
  return uniformSpherePdf();
}

double PointLight::weightedSolidAngle() const {
  return 4 * kPi;
}

float PointLight::power() const {
  return float(weightedSolidAngle()) * std::max(luminance(I_), 1e-6f);
}

// Placed by `position` or by to_world's translation, not both (Mitsuba's rule).
std::unique_ptr<Light> createPointLight(const PluginNode& node, const EmitterContext& ctx) {
  if (node.has("position") && node.has("to_world"))
    node.fail("give the light's position or its to_world, not both");
  const Vec3 p = node.has("position") ? node.getPoint("position", Vec3(0))
                                      : node.getTransform("to_world").point(Vec3(0));
  return std::make_unique<PointLight>(ctx.worldShift.point(p), readEmission(node, "intensity"));
}

}  // namespace kiln
