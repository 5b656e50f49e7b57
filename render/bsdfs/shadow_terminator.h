// The shadowing term that softens the shadow terminator of bump and normal
// maps (Estevez et al., "A Microfacet-Based Shadowing Function to Solve the
// Bump Terminator Problem", Ray Tracing Gems 2019), as Mitsuba 3's
// use_shadowing_function defines it: the perturbed normal's tilt from the
// shading normal it replaced sets a microfacet roughness, alpha^2 =
// min(tan^2(tilt) / 8, 1), and light arriving from direction l is weighted by
// Smith's G1 = 2 / (1 + sqrt(1 + alpha^2 tan^2(l))), both angles measured
// from the replaced normal. Integrators weigh the BSDF by it for the
// direction toward the light side of the path (radiance and importance
// transport alike), so every estimator sees the same function.
#pragma once

#include <algorithm>
#include <cmath>

#include "render/core/math.h"
#include "render/shapes/shape.h"

namespace kiln {

inline float terminatorAlpha2(const Vec3& base, const Vec3& perturbed) {
  const float c = dot(base, perturbed);
  if (!(c > 0)) return 1;
  return std::min(0.125f * std::max(0.0f, 1 - c * c) / (c * c), 1.0f);
}

// The term for light arriving along world direction `toLight` at `hit`.
inline float shadowTerminator(const Hit& hit, const Vec3& toLight) {
  if (hit.terminatorAlpha2 == 0) return 1;
  const float c = dot(toLight, hit.nsBase);
  if (c == 0) return 0;
  const float tan2 = std::max(0.0f, 1 - c * c) / (c * c);
  return 2 / (1 + std::sqrt(1 + hit.terminatorAlpha2 * tan2));
}

}  // namespace kiln
