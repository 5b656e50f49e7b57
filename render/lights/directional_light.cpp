#include "render/lights/directional_light.h"

#include <algorithm>

#include "render/core/warp.h"
#include "render/lights/emitter.h"
#include "render/scene/scene_xml.h"

namespace kiln {

bool DirectionalLight::sampleLi(const Vec3&, float, Vec2, LightSample& out) const {
  out.infinite = true;
  out.delta = true;
  out.light = nullptr;
  out.dir = -d_;
  out.Le = E_;
  out.pdf = pmf;
  return out.pdf > 0;
}

bool DirectionalLight::sampleLe(float, Vec2 uPos, Vec2, EmissionSample& out) const {
  const float R = std::max(1e-3f, radius_);
  const Vec2 q = squareToUniformDiskConcentric(uPos);
  out.p = centre_ - d_ * R + Frame(d_).toWorld(Vec3(q.x * R, q.y * R, 0));
  out.n = d_;
  out.pError = Vec3(0);
  out.dir = d_;
  out.Le = E_;
  out.pdfPos = 1 / (double(kPi) * R * R);
  out.pdfDir = pmf;
  out.light = nullptr;
  out.infinite = true;
  out.delta = true;
  return out.pdfDir > 0;
}

float DirectionalLight::power() const {
  const float R = std::max(1e-3f, radius_);
  return kPi * R * R * std::max(luminance(E_), 1e-6f);
}

std::unique_ptr<Light> createDirectionalLight(const PluginNode& node, const EmitterContext&) {
  if (node.has("direction") && node.has("to_world"))
    node.fail("give the light's direction or its to_world, not both");
  const Vec3 d = node.has("direction") ? node.getVector("direction", Vec3(0, 0, 1))
                                       : node.getTransform("to_world").vector(Vec3(0, 0, 1));
  if (!(length(d) > 0) || !std::isfinite(length(d)))
    node.fail("the light's direction must be a finite, non-zero vector");
  return std::make_unique<DirectionalLight>(normalize(d), readEmission(node, "irradiance"));
}

}  // namespace kiln
