// Maps from the unit square to directions and surfaces, with their densities.
// Each is tested by a chi-squared goodness-of-fit test (tests/test_warp.cpp).
#pragma once

#include "render/core/math.h"

namespace kiln {

Vec2 squareToUniformDiskConcentric(Vec2 u);

// Local frame: z is the normal.
Vec3 squareToCosineHemisphere(Vec2 u);
inline float cosineHemispherePdf(const Vec3& v) {
  return v.z > 0 ? v.z * kInvPi : 0.0f;
}

Vec3 squareToUniformHemisphere(Vec2 u);
inline float uniformHemispherePdf(const Vec3& v) {
  return v.z > 0 ? kInv2Pi : 0.0f;
}

Vec3 squareToUniformSphere(Vec2 u);
inline float uniformSpherePdf() {
  return kInv4Pi;
}

// Uniform over the cone of directions within theta_max of +z, given as
// 1 - cos(theta_max): in float, cos(theta_max) of a narrow cone rounds to 1.
Vec3 squareToUniformCone(Vec2 u, double oneMinusCosThetaMax);
float uniformConePdf(double oneMinusCosThetaMax);

// Barycentrics (b1, b2) uniform over a triangle.
Vec2 squareToUniformTriangle(Vec2 u);

}  // namespace kiln
