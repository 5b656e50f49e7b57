#include "render/lights/spot_light.h"

#include <cmath>

#include "render/core/warp.h"
#include "render/lights/emitter.h"
#include "render/scene/scene_xml.h"

namespace kiln {

SpotLight::SpotLight(const Vec3& position, const Vec3& axis, const Color& intensity,
                     double cutoffDegrees, double beamWidthDegrees)
    : PointLight(position, intensity), frame_(axis) {
  cutoff_ = cutoffDegrees * kPi / 180;
  beam_ = beamWidthDegrees * kPi / 180;
  cosCutoff_ = std::cos(cutoff_);
  cosBeam_ = std::cos(beam_);
  const double s = std::sin(0.5 * cutoff_);
  oneMinusCosCutoff_ = 2 * s * s;
}

float SpotLight::falloff(const Vec3& w) const {
  const double c = dot(w, frame_.n);
  if (!(c > cosCutoff_)) return 0;
  if (c >= cosBeam_) return 1;
  return float((cutoff_ - std::acos(std::min(1.0, c))) / (cutoff_ - beam_));
}

Vec3 SpotLight::sampleDirection(Vec2 u, double& pdf) const {
  pdf = uniformConePdf(oneMinusCosCutoff_);
  return frame_.toWorld(squareToUniformCone(u, oneMinusCosCutoff_));
}

double SpotLight::pdfEmitDir(const Vec3& w) const {
  return dot(w, frame_.n) > cosCutoff_ ? double(uniformConePdf(oneMinusCosCutoff_)) : 0.0;
}

double SpotLight::weightedSolidAngle() const {
  // Full within the beam, the linear ramp's mean (about half) beyond it.
  return 2 * kPi * ((1 - cosBeam_) + 0.5 * (cosBeam_ - cosCutoff_));
}

std::unique_ptr<Light> createSpotLight(const PluginNode& node, const EmitterContext& ctx) {
  // Placed and aimed by to_world alone, as Mitsuba's is.
  const Transform toWorld = node.getTransform("to_world");
  const Vec3 p = ctx.worldShift.point(toWorld.point(Vec3(0)));
  const Vec3 axis = toWorld.vector(Vec3(0, 0, 1));
  if (!(length(axis) > 0)) node.fail("to_world collapses the spot light's axis");
  const double cutoff = node.getFloat("cutoff_angle", 20.0);
  if (!(cutoff > 0 && cutoff < 180))
    node.fail("cutoff_angle must lie strictly between 0 and 180 degrees");
  const double beam = node.getFloat("beam_width", cutoff * 0.75);
  if (!(beam > 0 && beam <= cutoff)) node.fail("beam_width must lie in (0, cutoff_angle]");
  return std::make_unique<SpotLight>(p, normalize(axis), readEmission(node, "intensity"), cutoff,
                                     beam);
}

}  // namespace kiln
