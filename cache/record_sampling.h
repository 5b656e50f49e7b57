// Computes one record: irradiance from a stratified cosine-weighted hemisphere
// of M x N rays (each ray's radiance estimated by the path integrator), the
// split-sphere radius, and Ward & Heckbert's (1992) gradients in the form of
// Křivánek et al.'s course notes (2008, ch. 2): rotational
//   grad_r E = pi/(MN) sum_k v_k sum_j tan(theta_j) L_jk
// (the sign for Kiln's use, E(n) = E_i + (n_i x n) . grad_r E, with v_k the
// tangent perpendicular to cell k's azimuth)
// and translational, from the change of each cell's solid angle as the point
// moves, with the cell walls at the nearer of the two neighbours' distances.
#pragma once

#include <cstdint>

#include "cache/irradiance_record.h"

namespace kiln {

class PathIntegrator;
class Scene;
struct Hit;

struct RecordRequest {
  const Hit* hit = nullptr;  // the surface point (for ray offsets)
  Vec3 n;                    // unit normal on the side to sample
  int depth = 1;             // the hit's path depth (the integrator's max_depth counts on)
  float pixelSize = 0;       // world width of a pixel at the hit
  uint32_t pixel = 0;        // random key: record values depend only on it and the seed
  uint64_t seed = 0;
  // When false (the cache in the integrator), radiance from emitters and the
  // environment seen directly is left out: the integrator samples direct
  // light itself. When true, E is the whole irradiance (tests).
  bool includeDirect = false;
};

// The record before its radius meets its neighbours (R: split sphere, then
// the gradient limit R <= E / |grad_t E|; not yet clamped to pixels).
IrradianceRecord sampleRecord(const Scene& scene, const PathIntegrator& path,
                              const CacheSettings& settings, const RecordRequest& req,
                              uint64_t& rays);

}  // namespace kiln
