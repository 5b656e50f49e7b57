#include "render/shapes/alpha_test.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "render/core/hash.h"
#include "render/shapes/shape.h"

namespace kiln {

namespace {

uint64_t bitsOf(float a, float b) {
  uint32_t x, y;
  std::memcpy(&x, &a, 4);
  std::memcpy(&y, &b, 4);
  return (uint64_t(x) << 32) | y;
}

// The crossings the filter has rejected on the ray being traced by this
// thread. Embree may report one crossing more than once: a triangle split
// between BVH leaves, or two triangles sharing the edge a ray passes within
// rounding of. A second report must not be a second draw (the ray would
// pass with probability (1 - opacity)^2), so a candidate at a rejected
// crossing of the same shape, to within both points' float error, is
// rejected with it.
struct RejectedCrossings {
  static constexpr int kSlots = 8;
  uint64_t ray = 0;  // the ray they were found on
  int count = 0;
  Vec3 p[kSlots], error[kSlots];
  const Shape* shape[kSlots] = {};
  unsigned instance[kSlots] = {};

  bool holds(const Shape* s, unsigned inst, const Vec3& q, const Vec3& qError) const {
    for (int k = 0; k < std::min(count, kSlots); ++k) {
      if (shape[k] != s || instance[k] != inst) continue;
      const Vec3 d = q - p[k], tol = (qError + error[k]) * 2.0f;
      if (std::abs(d.x) <= tol.x && std::abs(d.y) <= tol.y && std::abs(d.z) <= tol.z) return true;
    }
    return false;
  }
  void add(const Shape* s, unsigned inst, const Vec3& q, const Vec3& qError) {
    const int k = count++ % kSlots;
    shape[k] = s;
    instance[k] = inst;
    p[k] = q;
    error[k] = qError;
  }
};
thread_local RejectedCrossings rejected;

// The filter. Each crossing's draw is a hash of the sample being traced
// (currentSampleKey), the ray and the primitive with the side it is met
// from (a sphere is crossed twice): deterministic whatever the threads,
// fresh for every sample, so in expectation a crossing passes with
// probability 1 - opacity, as Mitsuba's mask's null lobe does. A rejected
// candidate lets the ray go on.
void alphaTest(const RTCFilterFunctionNArguments* args) {
  const auto* shape = static_cast<const Shape*>(args->geometryUserPtr);
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    Ray ray;
    ray.o = Vec3(RTCRayN_org_x(args->ray, N, i), RTCRayN_org_y(args->ray, N, i),
                 RTCRayN_org_z(args->ray, N, i));
    ray.d = Vec3(RTCRayN_dir_x(args->ray, N, i), RTCRayN_dir_y(args->ray, N, i),
                 RTCRayN_dir_z(args->ray, N, i));
    RTCHit h;
    h.Ng_x = RTCHitN_Ng_x(args->hit, N, i);
    h.Ng_y = RTCHitN_Ng_y(args->hit, N, i);
    h.Ng_z = RTCHitN_Ng_z(args->hit, N, i);
    h.u = RTCHitN_u(args->hit, N, i);
    h.v = RTCHitN_v(args->hit, N, i);
    h.primID = RTCHitN_primID(args->hit, N, i);
    h.geomID = RTCHitN_geomID(args->hit, N, i);
    Hit hit;
    hit.t = RTCRayN_tfar(args->ray, N, i);  // the candidate's distance, during the filter
    shape->completeHit(ray, h, hit);
    const float a = shape->opacity->evalScalar(hit.uv);
    if (a >= 1) continue;
    const uint64_t rayKey = hash4(bitsOf(ray.o.x, ray.o.y) ^ currentSampleKey,
                                  bitsOf(ray.o.z, ray.d.x), bitsOf(ray.d.y, ray.d.z), 0x6d61736bU);
    if (rejected.ray != rayKey) {
      rejected.ray = rayKey;
      rejected.count = 0;
    }
    // Inside an instance the ray and the hit are in the shapegroup's space.
    const unsigned inst = args->context ? args->context->instID[0] : RTC_INVALID_GEOMETRY_ID;
    if (rejected.holds(shape, inst, hit.p, hit.pError)) {
      args->valid[i] = 0;
      continue;
    }
    const bool entering = h.Ng_x * ray.d.x + h.Ng_y * ray.d.y + h.Ng_z * ray.d.z < 0;
    const uint64_t key = hashCombine(rayKey, (uint64_t(h.primID) << 1) | entering);
    if (toUnitFloat(key) < a) continue;
    args->valid[i] = 0;
    rejected.add(shape, inst, hit.p, hit.pError);
  }
}

}  // namespace

void installAlphaTest(RTCGeometry g, const Shape& shape) {
  rtcSetGeometryUserData(g, const_cast<Shape*>(&shape));
  rtcSetGeometryIntersectFilterFunction(g, alphaTest);
  rtcSetGeometryOccludedFilterFunction(g, alphaTest);
}

}  // namespace kiln
