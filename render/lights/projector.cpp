#include "render/lights/projector.h"

#include <cmath>

#include "render/lights/emitter.h"
#include "render/scene/camera.h"
#include "render/scene/scene_xml.h"

namespace kiln {

ProjectorLight::ProjectorLight(const Vec3& position, const Frame& axes, float tanX, float tanY,
                               std::shared_ptr<const Texture> irradiance, float scale)
    : PointLight(position, Color(1)),
      axes_(axes),
      tanX_(tanX),
      tanY_(tanY),
      irradiance_(std::move(irradiance)),
      scale_(scale) {}

bool ProjectorLight::onImagePlane(const Vec3& w, float& px, float& py, float& cosTheta) const {
  const Vec3 l = axes_.toLocal(w);
  if (!(l.z > 0)) return false;
  px = l.x / l.z;
  py = l.y / l.z;
  cosTheta = l.z / length(l);
  return std::abs(px) <= tanX_ && std::abs(py) <= tanY_;
}

Color ProjectorLight::falloff(const Vec3& w) const {
  float px, py, c;
  if (!onImagePlane(w, px, py, c)) return Color(0);
  const Vec2 uv{0.5f - 0.5f * px / tanX_, 0.5f - 0.5f * py / tanY_};
  return irradiance_->eval(uv) * (kPi * scale_ / (c * c * c));
}

Vec3 ProjectorLight::sampleDirection(Vec2 u, double& pdf) const {
  const Vec3 onPlane(tanX_ * (1 - 2 * u.x), tanY_ * (1 - 2 * u.y), 1);
  const Vec3 w = normalize(axes_.toWorld(onPlane));
  // Uniform over the rectangle's area A = 4 tanX tanY on z = 1, where
  // dA = dw / cos^3.
  const double c = 1 / double(length(onPlane));
  pdf = 1 / (4.0 * tanX_ * tanY_ * c * c * c);
  return w;
}

double ProjectorLight::pdfEmitDir(const Vec3& w) const {
  float px, py, c;
  if (!onImagePlane(w, px, py, c)) return 0;
  return 1 / (4.0 * tanX_ * tanY_ * double(c) * c * c);
}

double ProjectorLight::weightedSolidAngle() const {
  // The integral of the falloff over the directions: pi scale times the
  // image's integral over the rectangle (this weighs the light's choice only).
  return kPi * scale_ * 4.0 * tanX_ * tanY_ * std::max(double(irradiance_->meanValue()), 1e-6);
}

std::unique_ptr<Light> createProjector(const PluginNode& node, const EmitterContext& ctx) {
  const Transform toWorld = node.getTransform("to_world");
  const Vec3 axis[3] = {toWorld.vector(Vec3(1, 0, 0)), toWorld.vector(Vec3(0, 1, 0)),
                        toWorld.vector(Vec3(0, 0, 1))};
  // Light subpaths sample the image rectangle's directions by their density
  // in the local frame: a scale or shear would change it.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::abs(dot(axis[i], axis[j]) - (i == j ? 1.0f : 0.0f)) > 1e-4f)
        node.fail("a projector's to_world must be a rotation and a translation (e.g. a lookat)");
  const float scale = float(node.getFloat("scale", 1.0));
  if (!(scale >= 0) || !std::isfinite(scale)) node.fail("scale must be finite and non-negative");
  std::shared_ptr<const Texture> irradiance = readEmissionTexture(node, "irradiance");
  if (!irradiance) irradiance = std::make_shared<ConstantTexture>(readEmission(node, "irradiance"));
  const auto [w, h] = irradiance->resolution();
  float tanX, tanY;
  fieldOfViewTangents(readFieldOfView(node), w, h, tanX, tanY);
  return std::make_unique<ProjectorLight>(ctx.worldShift.point(toWorld.point(Vec3(0))),
                                          Frame(axis[0], axis[1], axis[2]), tanX, tanY,
                                          std::move(irradiance), scale);
}

}  // namespace kiln
