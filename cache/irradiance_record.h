// One irradiance cache record and the settings that govern where records go
// and how far each reaches. Notation follows Křivánek et al. 2006/2008:
// a record i holds position p_i, normal n_i, irradiance E_i, validity radius
// R_i and the translational and rotational gradients of Ward & Heckbert 1992.
#pragma once

#include <array>
#include <cstdint>

#include "render/core/math.h"

namespace kiln {

struct IrradianceRecord {
  Vec3 p;  // where the hemisphere was sampled
  Vec3 n;  // unit normal on the side the hemisphere faces
  Color E{0};
  float R = 0;                  // validity radius, world units, after every clamp
  float pixelSize = 0;          // world width of one pixel at p (for the min/max clamp)
  std::array<Vec3, 3> gradT{};  // translational gradient, per colour channel
  std::array<Vec3, 3> gradR{};  // rotational gradient, per colour channel
  uint32_t pixel = 0;           // the priming pixel that created it (its random key)
};

// The translational gradient of the record's luminance (Rec. 709 weights, as
// luminance()): what the gradient limit on the radius measures.
inline Vec3 luminanceGradient(const IrradianceRecord& r) {
  return r.gradT[0] * 0.2126f + r.gradT[1] * 0.7152f + r.gradT[2] * 0.0722f;
}

struct CacheSettings {
  // Tabellion & Lamorlette's error knob: a record's weight reaches zero at
  // distance R / kappa or at an angle of about 10 degrees / kappa^2.
  float kappa = 1.0f;
  // A lookup whose weight sum is below this fails: the priming pass adds a
  // record there and the render falls back to path tracing.
  float minWeight = 0.5f;
  // Record radii are clamped to this many pixels at the record (Tabellion &
  // Lamorlette's screen-space clamp, from the pinhole's ray differential).
  float minRadiusPixels = 1.5f, maxRadiusPixels = 24.0f;
  int hemisphereRays = 256;  // stratified M x N, N about pi M (Ward & Heckbert)
  enum class Radius { Harmonic, Minimum } radius = Radius::Harmonic;
  bool operator==(const CacheSettings&) const = default;
};

}  // namespace kiln
