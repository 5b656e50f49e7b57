// The cache: records, their octree, Tabellion & Lamorlette's (2004) weights
// and Ward & Heckbert's gradient-corrected interpolation, neighbour clamping
// (Křivánek et al. 2006), and the schedule that makes it consistent.
#pragma once

#include <cstdint>
#include <vector>

#include "cache/irradiance_record.h"
#include "cache/record_octree.h"

namespace kiln {

struct CacheLookup {
  Color E{0};
  float weightSum = 0;
  bool ok = false;  // weightSum reached settings.minWeight
};

class IrradianceCache {
 public:
  // `lo`/`hi`: the scene's bounds, for the octree.
  IrradianceCache(const CacheSettings& settings, const Vec3& lo, const Vec3& hi);

  const CacheSettings& settings() const { return settings_; }
  const std::vector<IrradianceRecord>& records() const { return records_; }
  Vec3 boundsLo() const { return lo_; }
  Vec3 boundsHi() const { return hi_; }

  // Tabellion & Lamorlette's weight, 0 for records in front of p (Ward's
  // test) or facing away; w = 1 - kappa max(d/R, sqrt(1 - n.n_i)/sqrt(1 - cos 10deg)).
  float weight(const IrradianceRecord& r, const Vec3& p, const Vec3& n) const;
  CacheLookup lookup(const Vec3& p, const Vec3& n) const;

  // Adds records in order: each radius is clamped against its neighbours
  // (R_i <= R_j + |p_i - p_j| both ways) and then to [min, max] pixels.
  // Not thread-safe; the priming pass calls it from one thread.
  void add(const std::vector<IrradianceRecord>& batch);
  // After priming or loading: lookups stop taking the octree's lock.
  void freeze() { octree_.freeze(); }
  // Records as they are (a loaded cache file): no clamping; indexed by
  // concurrent insertion.
  void restore(std::vector<IrradianceRecord> records);

 private:
  float reach(const IrradianceRecord& r) const { return r.R / settings_.kappa; }
  void clampToPixels(IrradianceRecord& r) const;

  CacheSettings settings_;
  Vec3 lo_, hi_;
  std::vector<IrradianceRecord> records_;
  RecordOctree octree_;
};

// The consistency schedule, for a render of `spp` samples per pixel, from the
// settings given for kScheduleBase spp. With s = spp / base:
//   kappa * s^(1/4), maxRadiusPixels * s^(-1/4), hemisphereRays * s^(1/2)
// (rays at least 16). The reach R/kappa then shrinks at least as s^(-1/2)
// pixels, so the interpolation bias goes to 0 as records cover ever smaller
// areas (where lookups fail the render path-traces, which is unbiased), and
// each record's noise falls as s^(-1/2). Below the base, fewer rays and wider
// records keep the priming pass cheap next to a render of 1 or 2 spp.
inline constexpr int kScheduleBase = 4;
CacheSettings scheduleFor(int spp, const CacheSettings& base);

}  // namespace kiln
