// Counter-based randomness: every random number is a pure function of
// (seed, pixel, sample index, dimension), so images do not depend on thread
// count, tile order or sharding.
#pragma once

#include <cstdint>

namespace kiln {

// SplitMix64's finaliser: a bijective 64-bit mixer with full avalanche.
inline uint64_t mix64(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

inline uint64_t hashCombine(uint64_t h, uint64_t v) {
  return mix64(h ^ (v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2)));
}

inline uint64_t hash4(uint64_t a, uint64_t b, uint64_t c, uint64_t d) {
  return hashCombine(hashCombine(hashCombine(mix64(a + 0x632be59bd9b4e019ULL), b), c), d);
}

// Top 24 bits to a float in [0, 1): exactly representable, never 1.
inline float toUnitFloat(uint64_t h) {
  return float(h >> 40) * 0x1p-24f;
}

// The sample this thread is tracing, as a hash of (seed, pixel, sample
// index); Sampler::startSample sets it. Random choices made inside the ray
// caster, where no sampler reaches (the mask's alpha test), mix it in so
// that every sample draws afresh even where rays repeat exactly (hit points
// on a large triangle are quantised, a directional light's shadow rays are
// parallel). Deterministic: one thread traces a sample from start to end.
inline thread_local uint64_t currentSampleKey = 0;

}  // namespace kiln
