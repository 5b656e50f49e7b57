// Mitsuba's `area` emitter: uniform radiance from the front of a shape.
// Points are sampled by the shape as seen from the reference point (a
// sphere's visible cone, a mesh by area), light subpaths start on it by
// area with cosine-weighted directions.
#pragma once

#include "render/lights/light.h"

namespace kiln {

struct Hit;

class AreaLight final : public Light {
 public:
  AreaLight(const Shape& shape, Color radiance) : shape_(shape), radiance_(radiance) {}
  bool sampleLi(const Vec3& ref, float uSelect, Vec2 u, LightSample& out) const override;
  bool sampleLe(float uSelect, Vec2 uPos, Vec2 uDir, EmissionSample& out) const override;
  // pi x area x luminance.
  float power() const override;
  bool isInfinite() const override { return false; }

  // Radiance leaving a point of the shape toward wo (front side only).
  Color L(const Hit& onLight, const Vec3& wo) const;
  // Solid-angle density (choice included) that sampleLi from ref picks onLight.
  float pdfLi(const Vec3& ref, const Hit& onLight) const;
  const Color& radiance() const { return radiance_; }
  const Shape& shape() const { return shape_; }

 private:
  const Shape& shape_;
  Color radiance_;
};

}  // namespace kiln
