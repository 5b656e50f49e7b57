// Mitsuba's `directional` emitter: irradiance E (W/m^2 on a surface facing
// it) arriving from one direction, as from a very distant sun. Light
// sampling returns that direction (density: the light's choice alone);
// light subpaths start on the disk of the scene's bounding sphere facing it,
// as the environment's do.
#pragma once

#include "render/lights/light.h"

namespace kiln {

class DirectionalLight final : public Light {
 public:
  // `direction`: the way the light travels (unit).
  DirectionalLight(const Vec3& direction, const Color& irradiance)
      : d_(direction), E_(irradiance) {}
  bool sampleLi(const Vec3& ref, float uSelect, Vec2 u, LightSample& out) const override;
  bool sampleLe(float uSelect, Vec2 uPos, Vec2 uDir, EmissionSample& out) const override;
  // pi R^2 x luminance(E): what falls on the bounding sphere's disk.
  float power() const override;
  bool isInfinite() const override { return true; }
  bool isDelta() const override { return true; }
  void setSceneSphere(const Vec3& centre, float radius) override {
    centre_ = centre;
    radius_ = radius;
  }

 private:
  Vec3 d_;
  Color E_;
  Vec3 centre_{0};
  float radius_ = 1;
};

}  // namespace kiln
