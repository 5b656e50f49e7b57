// The light interface every integrator and the irradiance cache sample
// through (by way of the Scene, which chooses a light by power): sampling
// toward a point for next event estimation, sampling light leaving the
// light for light subpaths, and the light's power for the choice. Each
// light knows its choice probability `pmf`, so every density it returns
// includes the choice. Area lights (area.h) sit on shapes; the environment
// (environment.h) is at infinity; point and spot lights (point_light.h,
// spot_light.h) sit at a point and the directional light
// (directional_light.h) shines from one direction. Those three are delta
// lights: no ray can hit them, so only light sampling and light subpaths
// find them, and their densities are the choice probability alone (the
// Dirac factor every strategy that can make the path shares cancels).
#pragma once

#include "render/core/math.h"

namespace kiln {

class Shape;
class Light;

// A point on a light seen from a reference point (next event estimation).
struct LightSample {
  Vec3 p, n;              // point on the light and its normal
  Vec3 pError;            // float error bound of p
  bool infinite = false;  // the environment: p is unused, dir points toward it
  Vec3 dir;
  Color Le;                       // emitted radiance toward the reference point
  float pdf = 0;                  // solid angle density, light choice included
  const Shape* light = nullptr;   // the shape an area light sits on
  const Light* source = nullptr;  // the light sampled (set by the Scene)
  bool delta = false;             // a delta light: BSDF sampling cannot find it
};

// A point and direction that light leaves by: the start of a light subpath.
// For an area light: p on it by area (pdfPos, light choice included), dir
// cosine-weighted about n (pdfDir). For the environment (infinite): dir = -w
// for a direction w toward it (pdfDir: its density, choice included) and p on
// the disk of the scene's bounding sphere facing w (pdfPos = 1 / (pi R^2)).
struct EmissionSample {
  Vec3 p, n, pError;
  Vec3 dir;
  Color Le;  // radiance along dir
  double pdfPos = 0, pdfDir = 0;
  const Shape* light = nullptr;
  const Light* source = nullptr;  // the light sampled (set by the Scene)
  bool infinite = false;
  // A delta light: p is the point light's position (pdfPos its choice
  // alone, no cosine at p) or, for the directional light, dir is its only
  // direction (pdfDir its choice alone).
  bool delta = false;
};

class Light {
 public:
  virtual ~Light() = default;
  // A point on the light (for a light at infinity, a direction toward it) as
  // seen from `ref`.
  virtual bool sampleLi(const Vec3& ref, float uSelect, Vec2 u, LightSample& out) const = 0;
  // A point and direction light leaves by.
  virtual bool sampleLe(float uSelect, Vec2 uPos, Vec2 uDir, EmissionSample& out) const = 0;
  // The power light sampling chooses by (in one unit for every light).
  virtual float power() const = 0;
  virtual bool isInfinite() const = 0;
  // Point, spot and directional lights (see the top of this file).
  virtual bool isDelta() const { return false; }
  // Solid-angle density that sampleLe leaves a point or spot light along w.
  virtual double pdfEmitDir(const Vec3& /*w*/) const { return 0; }
  // The scene's bounding sphere, for the lights at infinity (their light
  // subpaths start on its disk); called once the scene is built.
  virtual void setSceneSphere(const Vec3& /*centre*/, float /*radius*/) {}

  float pmf = 0;  // probability that light sampling picks this light (set by the Scene)
};

}  // namespace kiln
