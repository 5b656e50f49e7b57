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
  tanCutoff_ = std::tan(cutoff_);
  const double s = std::sin(0.5 * cutoff_);
  oneMinusCosCutoff_ = 2 * s * s;
}

void SpotLight::project(std::shared_ptr<const Texture> texture, const Transform& toWorld) {
  texture_ = std::move(texture);
  toWorld_ = toWorld;
}

Color SpotLight::falloff(const Vec3& w) const {
  const double c = dot(w, frame_.n);
  if (!(c > cosCutoff_)) return Color(0);
  const float f =
      c >= cosBeam_ ? 1.0f : float((cutoff_ - std::acos(std::min(1.0, c))) / (cutoff_ - beam_));
  if (!texture_) return Color(f);
  const Vec3 local = toWorld_.inverseVector(w);
  const double scale = 0.5 / (double(local.z) * tanCutoff_);
  const Vec2 uv(float(0.5 + double(local.x) * scale), float(0.5 + double(local.y) * scale));
  return texture_->eval(uv) * f;
}

Vec3 SpotLight::sampleDirection(Vec2 u, double& pdf) const {
  pdf = uniformConePdf(oneMinusCosCutoff_);
  return frame_.toWorld(squareToUniformCone(u, oneMinusCosCutoff_));
}

double SpotLight::pdfEmitDir(const Vec3& w) const {
  return dot(w, frame_.n) > cosCutoff_ ? double(uniformConePdf(oneMinusCosCutoff_)) : 0.0;
}

double SpotLight::weightedSolidAngle() const {
  // Full within the beam, the linear ramp's mean (about half) beyond it;
  // times a projected texture's mean (this weighs the light's choice only).
  const double cone = 2 * kPi * ((1 - cosBeam_) + 0.5 * (cosBeam_ - cosCutoff_));
  return texture_ ? cone * std::max(double(texture_->meanValue()), 1e-6) : cone;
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
  auto light = std::make_unique<SpotLight>(p, normalize(axis), readEmission(node, "intensity"),
                                           cutoff, beam);
  if (hasNestedTexture(node, "texture")) {
    // Mitsuba takes only a spatially varying texture here (a colour belongs
    // in `intensity`).
    auto texture = readNonNegativeTexture(node, "texture", Color(1));
    light->project(std::move(texture), toWorld);
  } else if (node.has("texture")) {
    node.fail(
        "a spot light's \"texture\" must be a nested <texture> (e.g. a bitmap); a colour "
        "belongs in \"intensity\"");
  }
  return light;
}

}  // namespace kiln
