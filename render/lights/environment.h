// Emitters at infinity: Mitsuba's `constant` (uniform radiance from every
// direction) and `envmap` (a latitude-longitude image, importance-sampled by
// luminance x sin(theta), Mitsuba 3's orientation: +y up, the image's
// u = atan2(d.x, -d.z) / 2pi, v = acos(d.y) / pi in to_world's frame).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/core/math.h"
#include "render/core/transform.h"
#include "render/lights/light.h"

namespace kiln {

class PluginNode;

// A light at infinity. As a Light, its light subpaths start on the disk of
// the scene's bounding sphere facing the sampled direction (pbrt-v3 sec.
// 16.1.5), and its power is what it pours onto that disk.
class Environment : public Light {
 public:
  // Radiance arriving along -dir, i.e. seen when looking in direction dir.
  virtual Color Le(const Vec3& dir) const = 0;
  // A direction toward the environment and its solid-angle density (without
  // the light choice).
  virtual bool sample(Vec2 u, Vec3& dir, float& pdf) const = 0;
  virtual float pdf(const Vec3& dir) const = 0;
  // Mean luminance over the sphere, for choosing between lights.
  virtual float meanLuminance() const = 0;

  // The scene's bounding sphere (radius: half the bounds' diagonal, 1 for an
  // empty scene), set once the scene is built.
  void setSceneSphere(const Vec3& centre, float radius) override {
    centre_ = centre;
    radius_ = radius;
  }
  bool sampleLi(const Vec3& ref, float uSelect, Vec2 u, LightSample& out) const override;
  bool sampleLe(float uSelect, Vec2 uPos, Vec2 uDir, EmissionSample& out) const override;
  // pi R^2 x pi x mean luminance.
  float power() const override;
  bool isInfinite() const override { return true; }

 private:
  Vec3 centre_{0};
  float radius_ = 1;
};

class ConstantEnvironment final : public Environment {
 public:
  explicit ConstantEnvironment(Color radiance) : L_(radiance) {}
  Color Le(const Vec3&) const override { return L_; }
  bool sample(Vec2 u, Vec3& dir, float& pdf) const override;
  float pdf(const Vec3&) const override { return kInv4Pi; }
  float meanLuminance() const override { return luminance(L_); }

 private:
  Color L_;
};

class EnvironmentMap final : public Environment {
 public:
  // rgb: width x height pixels, row-major, already scaled.
  EnvironmentMap(std::vector<float> rgb, int width, int height, const Transform& toWorld);
  Color Le(const Vec3& dir) const override;
  bool sample(Vec2 u, Vec3& dir, float& pdf) const override;
  float pdf(const Vec3& dir) const override;
  Color texel(int x, int y) const;  // wrapped in x, clamped in y
  float meanLuminance() const override { return meanLum_; }

  // The map's (u, v) of a world direction and back.
  Vec2 directionToUV(const Vec3& dir) const;
  Vec3 uvToDirection(Vec2 uv) const;

 private:
  std::vector<float> rgb_;
  int w_, h_;
  Transform toWorld_;
  std::vector<float> rowCdf_;    // h_ entries, normalised
  std::vector<float> colCdf_;    // h_ x w_ entries, each row normalised
  std::vector<float> pixelPdf_;  // density in (u, v) per pixel
  float meanLum_ = 0;
};

}  // namespace kiln
