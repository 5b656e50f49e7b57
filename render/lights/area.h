// Mitsuba's `area` emitter: radiance from the front of a shape, one colour
// or a texture over the shape's uv. Points are sampled by the shape as seen
// from the reference point (a sphere's visible cone, a mesh by area), light
// subpaths start on it by area with cosine-weighted directions; a texture
// weights each point (it is not importance-sampled).
#pragma once

#include <memory>

#include "render/lights/light.h"
#include "render/textures/texture.h"

namespace kiln {

struct Hit;
struct ShapeSample;

class AreaLight final : public Light {
 public:
  AreaLight(const Shape& shape, Color radiance) : shape_(shape), radiance_(radiance) {}
  // Textured: radiance_ is then the texture's mean, for power().
  AreaLight(const Shape& shape, std::shared_ptr<const Texture> radiance);
  bool sampleLi(const Vec3& ref, float uSelect, Vec2 u, LightSample& out) const override;
  bool sampleLe(float uSelect, Vec2 uPos, Vec2 uDir, EmissionSample& out) const override;
  // pi x area x luminance (of the texture's mean).
  float power() const override;
  bool isInfinite() const override { return false; }

  // Radiance leaving a point of the shape toward wo (front side only).
  Color L(const Hit& onLight, const Vec3& wo) const;
  // Solid-angle density (choice included) that sampleLi from ref picks onLight.
  float pdfLi(const Vec3& ref, const Hit& onLight) const;
  // The radiance at a uv of the shape.
  Color radiance(Vec2 uv = {}) const { return texture_ ? texture_->eval(uv) : radiance_; }
  const Shape& shape() const { return shape_; }

 private:
  // The radiance at a sampled point (its uv asked only when textured).
  Color radianceAt(const ShapeSample& ss) const;
  const Shape& shape_;
  Color radiance_;
  std::shared_ptr<const Texture> texture_;  // null: radiance_ everywhere
};

}  // namespace kiln
