// Mitsuba's `point` emitter: radiant intensity I (W/sr) the same in every
// direction from one position. Light sampling takes that position (the
// density is the light's choice alone; the radiance toward a point at
// distance d is I / d^2); light subpaths leave it in a uniform direction.
// The spot light (spot_light.h) is this with a falloff cone.
#pragma once

#include "render/lights/light.h"

namespace kiln {

class PointLight : public Light {
 public:
  PointLight(const Vec3& position, const Color& intensity) : p_(position), I_(intensity) {}
  bool sampleLi(const Vec3& ref, float uSelect, Vec2 u, LightSample& out) const override;
  bool sampleLe(float uSelect, Vec2 uPos, Vec2 uDir, EmissionSample& out) const override;
  // The power over the directions it shines in: 4 pi x luminance(I) for
  // the point light.
  float power() const override;
  bool isInfinite() const override { return false; }
  bool isDelta() const override { return true; }
  // Radiant intensity along unit direction w (away from the light).
  Color intensity(const Vec3& w) const { return I_ * falloff(w); }
  double pdfEmitDir(const Vec3& w) const override;

 protected:
  // The fraction of I leaving along unit direction w, per channel (1 for
  // the point light).
  virtual Color falloff(const Vec3& /*w*/) const { return Color(1); }
  // A direction light subpaths leave by and its solid-angle density.
  virtual Vec3 sampleDirection(Vec2 u, double& pdf) const;
  // The solid angle the light shines into, weighted by its falloff.
  virtual double weightedSolidAngle() const;

  Vec3 p_;
  Color I_;
};

}  // namespace kiln
