#include "cache/irradiance_cache.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace kiln {

namespace {
// sqrt(1 - cos 10deg): Tabellion & Lamorlette's normalisation of the angle term.
const float kAngleNorm = std::sqrt(1 - std::cos(10 * kPi / 180));
}  // namespace

IrradianceCache::IrradianceCache(const CacheSettings& settings, const Vec3& lo, const Vec3& hi)
    : settings_(settings), lo_(lo), hi_(hi), octree_(lo, hi) {}

float IrradianceCache::weight(const IrradianceRecord& r, const Vec3& p, const Vec3& n) const {
  const float cosN = dot(n, r.n);
  if (cosN <= 0) return 0;
  const Vec3 d = p - r.p;
  // Ward 1988: a record whose point lies in front of p sees a different
  // hemisphere (it would leak light around a corner).
  if (dot(d, (n + r.n) * 0.5f) < -0.05f * r.R) return 0;
  const float dist = length(d) / r.R;
  const float angle = std::sqrt(std::max(0.0f, 1 - cosN)) / kAngleNorm;
  return 1 - settings_.kappa * std::max(dist, angle);
}

CacheLookup IrradianceCache::lookup(const Vec3& p, const Vec3& n) const {
  CacheLookup out;
  Color sum(0);
  octree_.forEachNear(p, [&](uint32_t id) {
    const IrradianceRecord& r = records_[id];
    const float w = weight(r, p, n);
    if (!(w > 0)) return;
    // Ward & Heckbert: first-order change by rotation (n_i x n) and by
    // translation (p - p_i); clamped at zero per channel, as a large step
    // along a steep gradient could go negative.
    const Vec3 rot = cross(r.n, n), d = p - r.p;
    Color e;
    for (int c = 0; c < 3; ++c)
      e[c] = std::max(0.0f, r.E[c] + dot(rot, r.gradR[c]) + dot(d, r.gradT[c]));
    sum += e * w;
    out.weightSum += w;
  });
  out.ok = out.weightSum >= settings_.minWeight && out.weightSum > 0;
  if (out.weightSum > 0) out.E = sum / out.weightSum;
  return out;
}

void IrradianceCache::clampToPixels(IrradianceRecord& r) const {
  const float lo = settings_.minRadiusPixels * r.pixelSize;
  const float hi = settings_.maxRadiusPixels * r.pixelSize;
  r.R = std::clamp(r.R, std::min(lo, hi), hi);
  // Where the minimum clamp made R larger than the gradient limit E/|grad E|,
  // the first-order term could reach many times E within the record (at a
  // corner, hit distances near 0 give huge gradients); scale it back to the
  // limit, so the extrapolated change stays at most E over the radius.
  const float g = length(luminanceGradient(r)), e = luminance(r.E);
  if (g * r.R > e && g > 0) {
    const float scale = e / (g * r.R);
    for (Vec3& v : r.gradT) v *= scale;
  }
}

void IrradianceCache::add(const std::vector<IrradianceRecord>& batch) {
  for (IrradianceRecord rec : batch) {
    clampToPixels(rec);
    // Křivánek et al. 2006, neighbour clamping: radii may not differ by more
    // than the records' distance, so a record next to a small one (near
    // geometry it did not see) cannot reach over it.
    octree_.forEachWithin(rec.p, rec.R, [&](uint32_t id) {
      IrradianceRecord& o = records_[id];
      const float d = length(o.p - rec.p);
      rec.R = std::min(rec.R, o.R + d);
      o.R = std::min(o.R, rec.R + d);
    });
    records_.push_back(rec);
    // Indexed at once, so the next record of the batch clamps against it.
    octree_.insert(uint32_t(records_.size() - 1), rec.p, reach(rec));
  }
}

void IrradianceCache::restore(std::vector<IrradianceRecord> records) {
  records_ = std::move(records);
  octree_ = RecordOctree(lo_, hi_);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(records_.size())),
                    [&](const tbb::blocked_range<uint32_t>& r) {
                      for (uint32_t id = r.begin(); id != r.end(); ++id)
                        octree_.insert(id, records_[id].p, reach(records_[id]));
                    });
  // Whatever order the threads inserted in, lookups see each node's records
  // by id, so they add up bitwise the same.
  octree_.canonicalize();
}

CacheSettings scheduleFor(int spp, const CacheSettings& base) {
  CacheSettings s = base;
  const double ratio = double(spp) / kScheduleBase;
  s.kappa = float(base.kappa * std::pow(ratio, 0.25));
  s.maxRadiusPixels = float(base.maxRadiusPixels * std::pow(ratio, -0.25));
  s.minRadiusPixels = std::min(s.minRadiusPixels, s.maxRadiusPixels);
  s.hemisphereRays = int(std::clamp(std::round(base.hemisphereRays * std::sqrt(ratio)), 16.0, 1e6));
  return s;
}

}  // namespace kiln
