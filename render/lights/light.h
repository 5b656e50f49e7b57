// The light interface every integrator and the irradiance cache sample
// through (by way of the Scene, which chooses a light by power): sampling
// toward a point for next event estimation, sampling light leaving the
// light for light subpaths, and the light's power for the choice. Each
// light knows its choice probability `pmf`, so every density it returns
// includes the choice. Area lights (area.h) sit on shapes; the environment
// (environment.h) is at infinity.
#pragma once

#include "render/core/math.h"

namespace kiln {

class Shape;

// A point on a light seen from a reference point (next event estimation).
struct LightSample {
  Vec3 p, n;              // point on the light and its normal
  Vec3 pError;            // float error bound of p
  bool infinite = false;  // the environment: p is unused, dir points toward it
  Vec3 dir;
  Color Le;                      // emitted radiance toward the reference point
  float pdf = 0;                 // solid angle density, light choice included
  const Shape* light = nullptr;  // the shape an area light sits on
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
  bool infinite = false;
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

  float pmf = 0;  // probability that light sampling picks this light (set by the Scene)
};

}  // namespace kiln
