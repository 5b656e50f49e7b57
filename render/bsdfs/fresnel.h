// Fresnel reflectance for dielectrics (real IOR) and conductors (complex IOR),
// unpolarised, as Mitsuba 3 defines them.
#pragma once

#include "render/core/math.h"

namespace kiln {

struct DielectricFresnel {
  float F;          // reflectance
  float cosThetaT;  // signed cosine of the refracted direction (opposite side)
  float etaIT;      // relative IOR across the interface, incident over transmitted side
  float etaTI;      // its inverse
};

// cosThetaI is signed: positive on the exterior side. eta = interior / exterior.
DielectricFresnel fresnelDielectric(float cosThetaI, float eta);

// Per channel, for eta + i k relative to the exterior; cosThetaI in [0, 1].
Color fresnelConductor(float cosThetaI, const Color& eta, const Color& k);

// Mirror direction about the normal m (both unit; directions point away).
inline Vec3 reflect(const Vec3& wi, const Vec3& m) {
  return m * (2 * dot(wi, m)) - wi;
}

}  // namespace kiln
