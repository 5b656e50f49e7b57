#include "render/shapes/shape.h"

#include <tiny_obj_loader.h>

#include <filesystem>

#include "render/core/error.h"
#include "render/core/warp.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/alpha_test.h"
#include "render/shapes/ply_reader.h"

namespace kiln {

namespace {

// The solid-angle density at `ref` of a point p (normal n) chosen uniformly
// on a surface of this area: dist^2 / (|cos| area), or 0 seen edge-on.
float solidAngleDensity(const Vec3& ref, const Vec3& p, const Vec3& n, float area) {
  const Vec3 d = p - ref;
  const float dist2 = lengthSquared(d);
  const float cosL = std::abs(dot(n, d)) / std::sqrt(dist2);
  return cosL > 0 && dist2 > 0 ? dist2 / (cosL * area) : 0;
}

// Tangents where a shape's uv parametrisation degenerates: any frame
// around the normal.
void frameTangents(const Vec3& n, Vec3& dpdu, Vec3& dpdv) {
  const Frame f(n);
  dpdu = f.s;
  dpdv = f.t;
}

// A normal to the world by T, unit length (0 where T collapses it).
Vec3 worldNormal(const Transform& T, const Vec3& n) {
  const Vec3 w = T.normal(n);
  const float l = length(w);
  return l > 0 ? w / l : Vec3(0);
}

}  // namespace

void hitTangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv) {
  if (hit.hasTangents) {
    dpdu = hit.dpdu;
    dpdv = hit.dpdv;
  } else {
    hit.shape->tangents(hit, dpdu, dpdv);
  }
}

Frame shadingFrame(const Hit& hit) {
  if (!hit.shape->anisotropic) return Frame(hit.ns);
  Vec3 dpdu, dpdv;
  hitTangents(hit, dpdu, dpdv);
  return Frame(hit.ns, dpdu);
}

unsigned Shape::commitAndAttach(RTCGeometry g, RTCScene scene) const {
  if (opacity) installAlphaTest(g, *this);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  return id;
}

// ---------------------------------------------------------------- TriangleMesh

TriangleMesh::TriangleMesh(std::vector<Vec3> positions, std::vector<Vec3> normals,
                           std::vector<Vec2> uvs, std::vector<uint32_t> indices, bool flipNormals,
                           bool faceNormals)
    : p_(std::move(positions)),
      n_(std::move(normals)),
      uv_(std::move(uvs)),
      flip_(flipNormals),
      faceNormals_(faceNormals || n_.empty()) {
  for (size_t i = 0; i + 2 < indices.size(); i += 3) {
    const Vec3& a = p_[indices[i]];
    const Vec3 e1 = p_[indices[i + 1]] - a, e2 = p_[indices[i + 2]] - a;
    const float area = 0.5f * length(cross(e1, e2));
    if (!(area > 0) || !std::isfinite(area)) {
      ++skipped;
      continue;
    }
    indices_.insert(indices_.end(), {indices[i], indices[i + 1], indices[i + 2]});
    totalArea_ += area;
    areaCdf_.push_back(totalArea_);
    bounds_.extend(a);
    bounds_.extend(p_[indices[i + 1]]);
    bounds_.extend(p_[indices[i + 2]]);
  }
}

unsigned TriangleMesh::attach(RTCDevice device, RTCScene scene) const {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), p_.size()));
  for (size_t i = 0; i < p_.size(); ++i) {
    v[3 * i] = p_[i].x, v[3 * i + 1] = p_[i].y, v[3 * i + 2] = p_[i].z;
  }
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangleCount()));
  std::copy(indices_.begin(), indices_.end(), idx);
  return commitAndAttach(g, scene);
}

void TriangleMesh::completeHit(const Ray& ray, const RTCHit& rh, Hit& hit) const {
  (void)ray;
  const uint32_t i0 = indices_[3 * rh.primID], i1 = indices_[3 * rh.primID + 1],
                 i2 = indices_[3 * rh.primID + 2];
  const float b1 = rh.u, b2 = rh.v, b0 = 1 - b1 - b2;
  // From the barycentrics rather than o + t*d: the point lies on the triangle
  // to within float rounding, wherever the ray started.
  hit.p = p_[i0] * b0 + p_[i1] * b1 + p_[i2] * b2;
  hit.pError = barycentricError(p_[i0], p_[i1], p_[i2], b0, b1, b2);
  // Embree's unnormalised geometric normal is the same edge cross product.
  Vec3 ng = normalize(Vec3(rh.Ng_x, rh.Ng_y, rh.Ng_z));
  if (faceNormals_) {
    if (flip_) ng = -ng;
    hit.ng = hit.ns = ng;
  } else {
    Vec3 ns = n_[i0] * b0 + n_[i1] * b1 + n_[i2] * b2;
    const float len = length(ns);
    ns = len > 0 ? ns / len : ng;
    if (flip_) ns = -ns;
    // The authored normals define the front; keep the geometric normal with it.
    if (dot(ng, ns) < 0) ng = -ng;
    hit.ng = ng;
    hit.ns = ns;
  }
  hit.uv = interpolatedUV(rh.primID, b1, b2);
}

Vec2 TriangleMesh::interpolatedUV(uint32_t tri, float b1, float b2) const {
  if (uv_.empty()) return {b1, b2};
  const float b0 = 1 - b1 - b2;
  const Vec2 &a = uv_[indices_[3 * tri]], &b = uv_[indices_[3 * tri + 1]],
             &c = uv_[indices_[3 * tri + 2]];
  return {a.x * b0 + b.x * b1 + c.x * b2, a.y * b0 + b.y * b1 + c.y * b2};
}

Vec2 TriangleMesh::uvAt(const ShapeSample& s) const {
  return interpolatedUV(s.prim, s.bary.x, s.bary.y);
}

void TriangleMesh::tangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv) const {
  const uint32_t i0 = indices_[3 * hit.prim], i1 = indices_[3 * hit.prim + 1],
                 i2 = indices_[3 * hit.prim + 2];
  // Without uvs the parametrisation is the barycentric one completeHit uses.
  const Vec2 t0 = uv_.empty() ? Vec2{0, 0} : uv_[i0], t1 = uv_.empty() ? Vec2{1, 0} : uv_[i1],
             t2 = uv_.empty() ? Vec2{0, 1} : uv_[i2];
  const Vec2 d02{t0.x - t2.x, t0.y - t2.y}, d12{t1.x - t2.x, t1.y - t2.y};
  const Vec3 p02 = p_[i0] - p_[i2], p12 = p_[i1] - p_[i2];
  const float det = d02.x * d12.y - d02.y * d12.x;
  if (std::abs(det) > 1e-20f) {
    dpdu = (p02 * d12.y - p12 * d02.y) / det;
    dpdv = (p12 * d02.x - p02 * d12.x) / det;
    if (isFinite(dpdu) && isFinite(dpdv) && length(cross(dpdu, dpdv)) > 0) return;
  }
  frameTangents(hit.ns, dpdu, dpdv);
}

void TriangleMesh::markParallelograms() {
  parallelograms_ = skipped == 0 && triangleCount() % 2 == 0;
  for (size_t t = 0; parallelograms_ && t < triangleCount(); t += 2)
    parallelograms_ =
        indices_[3 * t] == indices_[3 * t + 3] && indices_[3 * t + 2] == indices_[3 * t + 4];
}

bool TriangleMesh::sampleArea(float uSelect, Vec2 u, ShapeSample& out) const {
  if (areaCdf_.empty()) return false;
  out.pdf = 1 / totalArea_;
  if (parallelograms_) {
    // Choose a parallelogram by area (its two triangles' running sum), then
    // place u on it: a + (b - a) u.x + (d - a) u.y.
    const size_t quads = triangleCount() / 2;
    const float target = uSelect * totalArea_;
    size_t q = 0;
    while (q + 1 < quads && areaCdf_[2 * q + 1] <= target) ++q;
    const uint32_t* t = &indices_[6 * q];
    const Vec3 &a = p_[t[0]], &b = p_[t[1]], &d = p_[t[5]];
    out.p = a * (1 - u.x - u.y) + b * u.x + d * u.y;
    out.pError = barycentricError(a, b, d, 1 - u.x - u.y, u.x, u.y);
    // The point's triangle: (a, b, c) below the diagonal a-c, else (a, c, d).
    out.prim = uint32_t(2 * q + (u.x >= u.y ? 0 : 1));
    out.bary = u.x >= u.y ? Vec2{u.x - u.y, u.y} : Vec2{u.x, u.y - u.x};
    Vec3 n = normalize(cross(b - a, d - a));
    out.n = flip_ ? -n : n;
    return true;
  }
  const float target = uSelect * totalArea_;
  size_t t = std::upper_bound(areaCdf_.begin(), areaCdf_.end(), target) - areaCdf_.begin();
  t = std::min(t, areaCdf_.size() - 1);
  const Vec3 &a = p_[indices_[3 * t]], &b = p_[indices_[3 * t + 1]], &c = p_[indices_[3 * t + 2]];
  const Vec2 bc = squareToUniformTriangle(u);
  out.p = a * (1 - bc.x - bc.y) + b * bc.x + c * bc.y;
  out.pError = barycentricError(a, b, c, 1 - bc.x - bc.y, bc.x, bc.y);
  out.prim = uint32_t(t);
  out.bary = bc;
  Vec3 n = normalize(cross(b - a, c - a));
  if (!faceNormals_) {
    const Vec3 ns = n_[indices_[3 * t]] * (1 - bc.x - bc.y) + n_[indices_[3 * t + 1]] * bc.x +
                    n_[indices_[3 * t + 2]] * bc.y;
    if (dot(n, ns) < 0) n = -n;
    if (flip_) n = -n;
  } else if (flip_) {
    n = -n;
  }
  out.n = n;
  return true;
}

bool TriangleMesh::sampleToward(const Vec3& ref, float uSelect, Vec2 u, ShapeSample& out) const {
  if (!sampleArea(uSelect, u, out)) return false;
  out.pdf = solidAngleDensity(ref, out.p, out.n, totalArea_);
  return out.pdf > 0 && std::isfinite(out.pdf);
}

float TriangleMesh::pdfToward(const Vec3& ref, const Hit& onShape) const {
  return solidAngleDensity(ref, onShape.p, onShape.ng, totalArea_);
}

// ---------------------------------------------------------------- Sphere

namespace {
// The cone of directions from a point outside a sphere that see it, in
// double and as 1 - cos(theta_max) = sin^2 / (1 + cos): exact for any r/d,
// where cos(theta_max) in float is 1 below r/d = 1.7e-4 (an infinite pdf)
// and keeps few digits above it.
struct SphereCone {
  double sinMax, oneMinusCosMax;
  SphereCone(const Vec3& toCentre, float r) {
    const double d2 = double(toCentre.x) * toCentre.x + double(toCentre.y) * toCentre.y +
                      double(toCentre.z) * toCentre.z;
    const double sin2 = std::min(1.0, double(r) * r / d2);
    sinMax = std::sqrt(sin2);
    oneMinusCosMax = sin2 / (1 + std::sqrt(1 - sin2));
  }
};

// A point re-projected onto the sphere as c + r n is within a few ulps of |p|
// (pbrt's gamma(5) bound).
Vec3 sphereError(const Vec3& p) {
  constexpr float kGamma = 5 * 0x1p-24f / (1 - 5 * 0x1p-24f);
  return Vec3(std::abs(p.x), std::abs(p.y), std::abs(p.z)) * kGamma;
}
}  // namespace

unsigned Sphere::attach(RTCDevice device, RTCScene scene) const {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
  v[0] = c_.x, v[1] = c_.y, v[2] = c_.z, v[3] = r_;
  return commitAndAttach(g, scene);
}

void Sphere::completeHit(const Ray& ray, const RTCHit&, Hit& hit) const {
  const Vec3 p = ray.o + ray.d * hit.t;
  // Project back onto the surface so the spawn offset starts from the sphere.
  const Vec3 n = normalize(p - c_);
  hit.p = c_ + n * r_;
  hit.pError = sphereError(hit.p);
  hit.ng = hit.ns = flip_ ? -n : n;
  hit.uv = uvOf(n);
}

Vec2 Sphere::uvOf(const Vec3& n) const {
  // Mitsuba's: u = phi / 2pi with phi in [0, 2pi), v = theta / pi, both in
  // the sphere's own axes.
  const Vec3 l = axes_.toLocal(n);
  float phi = std::atan2(l.y, l.x);
  if (phi < 0) phi += 2 * kPi;
  return {phi * kInv2Pi, std::acos(std::clamp(l.z, -1.0f, 1.0f)) * kInvPi};
}

Vec2 Sphere::uvAt(const ShapeSample& s) const {
  return uvOf(normalize(s.p - c_));
}

void Sphere::tangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv) const {
  // Of completeHit's mapping u = phi / 2pi, v = theta / pi in the sphere's axes.
  const Vec3 n = normalize(hit.p - c_), l = axes_.toLocal(n);
  const float sinT = std::sqrt(l.x * l.x + l.y * l.y);
  if (sinT < 1e-6f) return frameTangents(n, dpdu, dpdv);
  const float cosP = l.x / sinT, sinP = l.y / sinT;
  dpdu = axes_.toWorld(Vec3(-l.y, l.x, 0) * (2 * kPi * r_));
  dpdv = axes_.toWorld(Vec3(l.z * cosP, l.z * sinP, -sinT) * (kPi * r_));
}

Disk::Disk(Vec3 center, Vec3 axisX, Vec3 axisY, bool flipNormals)
    : c_(center), a_(axisX), b_(axisY) {
  const Vec3 axb = cross(a_, b_);
  area_ = kPi * length(axb);
  n_ = normalize(axb);
  if (flipNormals) n_ = -n_;
  const float aa = dot(a_, a_), ab = dot(a_, b_), bb = dot(b_, b_), det = aa * bb - ab * ab;
  gInv_[0] = bb / det, gInv_[1] = -ab / det, gInv_[2] = aa / det;
  const float ra = std::sqrt(aa);
  circular_ = std::abs(ra - std::sqrt(bb)) <= 1e-5f * ra && std::abs(ab) <= 1e-5f * aa;
}

Vec2 Disk::local(const Vec3& p) const {
  const Vec3 d = p - c_;
  const float da = dot(d, a_), db = dot(d, b_);
  return {gInv_[0] * da + gInv_[1] * db, gInv_[1] * da + gInv_[2] * db};
}

float Disk::intersect(const Vec3& o, const Vec3& d) const {
  const float denom = dot(n_, d);
  if (!(std::abs(denom) > 0)) return -1;
  const float t = dot(n_, c_ - o) / denom;
  if (!(t > 0) || !std::isfinite(t)) return -1;
  const Vec2 q = local(o + d * t);
  return q.x * q.x + q.y * q.y <= 1 ? t : -1;
}

namespace {

// The ellipse's callbacks for Embree's user geometry.
void diskBounds(const RTCBoundsFunctionArguments* args) {
  const Bounds b = static_cast<const Disk*>(args->geometryUserPtr)->bounds();
  *args->bounds_o = {b.lo.x, b.lo.y, b.lo.z, 0, b.hi.x, b.hi.y, b.hi.z, 0};
}

// Whether the disk is hit by the single ray r of a callback's `args` within
// (tnear, tfar) and the shape's filter (a mask's alpha test) keeps the hit,
// as for built-in geometry; `filter` is rtcFilterIntersection or
// rtcFilterOcclusion. A kept hit leaves r.tfar at its distance.
template <class Args, class Filter>
bool keptHit(const Args* args, RTCRay& r, Filter filter, RTCHit& hit) {
  if (args->N != 1 || !args->valid[0]) return false;
  const auto* disk = static_cast<const Disk*>(args->geometryUserPtr);
  const float t = disk->intersect(Vec3(r.org_x, r.org_y, r.org_z), Vec3(r.dir_x, r.dir_y, r.dir_z));
  if (!(t >= r.tnear) || !(t < r.tfar)) return false;
  hit = RTCHit{};
  hit.primID = args->primID;
  hit.geomID = args->geomID;
  for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l)
    hit.instID[l] = args->context->instID[l];
  int valid = -1;
  RTCFilterFunctionNArguments f;
  f.valid = &valid;
  f.geometryUserPtr = args->geometryUserPtr;
  f.context = args->context;
  f.ray = reinterpret_cast<RTCRayN*>(&r);
  f.hit = reinterpret_cast<RTCHitN*>(&hit);
  f.N = 1;
  const float old = r.tfar;
  r.tfar = t;
  filter(args, &f);
  if (valid == -1) return true;
  r.tfar = old;
  return false;
}

void diskIntersect(const RTCIntersectFunctionNArguments* args) {
  auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
  RTCHit hit;
  if (keptHit(args, rh->ray, rtcFilterIntersection, hit)) rh->hit = hit;
}

void diskOccluded(const RTCOccludedFunctionNArguments* args) {
  auto* r = reinterpret_cast<RTCRay*>(args->ray);
  RTCHit hit;
  if (keptHit(args, *r, rtcFilterOcclusion, hit)) r->tfar = -INFINITY;
}

}  // namespace

unsigned Disk::attach(RTCDevice device, RTCScene scene) const {
  if (!circular_) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, 1);
    rtcSetGeometryUserData(g, const_cast<Disk*>(this));
    rtcSetGeometryBoundsFunction(g, diskBounds, nullptr);
    rtcSetGeometryIntersectFunction(g, diskIntersect);
    rtcSetGeometryOccludedFunction(g, diskOccluded);
    return commitAndAttach(g, scene);
  }
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
  v[0] = c_.x, v[1] = c_.y, v[2] = c_.z, v[3] = length(a_);
  auto* n = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_NORMAL, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float), 1));
  n[0] = n_.x, n[1] = n_.y, n[2] = n_.z;
  return commitAndAttach(g, scene);
}

void Disk::completeHit(const Ray& ray, const RTCHit&, Hit& hit) const {
  Vec3 p = ray.o + ray.d * hit.t;
  // Onto the plane, so that the spawn offset starts from the surface.
  p = p - n_ * dot(p - c_, n_);
  hit.p = p;
  hit.pError = sphereError(p) + sphereError(c_);
  hit.ng = hit.ns = n_;
  hit.uv = uvOf(p);
}

Vec2 Disk::uvOf(const Vec3& p) const {
  const Vec2 q = local(p);
  float v = std::atan2(q.y, q.x) * kInv2Pi;
  if (v < 0) v += 1;
  return {std::sqrt(q.x * q.x + q.y * q.y), v};
}

Vec2 Disk::uvAt(const ShapeSample& s) const {
  return uvOf(s.p);
}

void Disk::tangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv) const {
  const Vec2 q = local(hit.p);
  const float r = std::sqrt(q.x * q.x + q.y * q.y);
  if (!(r > 0)) return frameTangents(n_, dpdu, dpdv);
  dpdu = (a_ * q.x + b_ * q.y) * (1 / r);
  dpdv = (b_ * q.x - a_ * q.y) * (2 * kPi);
}

Bounds Disk::bounds() const {
  // c + a cos(phi) + b sin(phi) reaches sqrt(a_i^2 + b_i^2) along axis i.
  const Vec3 e(std::sqrt(a_.x * a_.x + b_.x * b_.x), std::sqrt(a_.y * a_.y + b_.y * b_.y),
               std::sqrt(a_.z * a_.z + b_.z * b_.z));
  Bounds b;
  b.extend(c_ - e);
  b.extend(c_ + e);
  return b;
}

bool Disk::sampleArea(float, Vec2 u, ShapeSample& out) const {
  const Vec2 q = squareToUniformDiskConcentric(u);
  out.p = c_ + a_ * q.x + b_ * q.y;
  out.pError = sphereError(out.p) + sphereError(c_);
  out.n = n_;
  out.pdf = 1 / area();
  return true;
}

bool Disk::sampleToward(const Vec3& ref, float uSelect, Vec2 u, ShapeSample& out) const {
  if (!sampleArea(uSelect, u, out)) return false;
  out.pdf = solidAngleDensity(ref, out.p, n_, area());
  return out.pdf > 0 && std::isfinite(out.pdf);
}

float Disk::pdfToward(const Vec3& ref, const Hit& onShape) const {
  return solidAngleDensity(ref, onShape.p, n_, area());
}

Bounds Sphere::bounds() const {
  Bounds b;
  b.extend(c_ - Vec3(r_));
  b.extend(c_ + Vec3(r_));
  return b;
}

bool Sphere::sampleArea(float, Vec2 u, ShapeSample& out) const {
  const Vec3 n = squareToUniformSphere(u);
  out.p = c_ + n * r_;
  out.pError = sphereError(out.p);
  out.n = flip_ ? -n : n;
  out.pdf = 1 / area();
  return true;
}

bool Sphere::sampleToward(const Vec3& ref, float, Vec2 u, ShapeSample& out) const {
  const Vec3 toC = c_ - ref;
  const float d2 = lengthSquared(toC);
  if (d2 <= r_ * r_ * 1.0001f) {
    // Inside (or on) the sphere every point is visible: sample by area.
    const Vec3 n = squareToUniformSphere(u);
    out.p = c_ + n * r_;
    out.pError = sphereError(out.p);
    out.n = flip_ ? -n : n;
    out.pdf = solidAngleDensity(ref, out.p, n, area());
    return out.pdf > 0 && std::isfinite(out.pdf);
  }
  // Outside: uniform over the cone of directions that see the sphere.
  const SphereCone cone(toC, r_);
  const double omc = double(u.x) * cone.oneMinusCosMax;  // 1 - cos(theta), uniform
  const double cosT = 1 - omc, sin2T = omc * (2 - omc);
  // The angle at the centre between the direction to ref and the point seen
  // at angle theta from ref, from the law of sines (the point on the near
  // side): stable for any r/d, where intersecting the ray loses r^2 next to d^2.
  const double cosA = sin2T / cone.sinMax +
                      cosT * std::sqrt(std::max(0.0, 1 - sin2T / (cone.sinMax * cone.sinMax)));
  const double sinA = std::sqrt(std::max(0.0, 1 - cosA * cosA));
  const double phi = 2 * kPi * double(u.y);
  const Frame frame(-toC / std::sqrt(d2));
  const Vec3 n = normalize(
      frame.toWorld(Vec3(float(sinA * std::cos(phi)), float(sinA * std::sin(phi)), float(cosA))));
  out.p = c_ + n * r_;
  out.pError = sphereError(out.p);
  out.n = flip_ ? -n : n;
  out.pdf = uniformConePdf(cone.oneMinusCosMax);
  return std::isfinite(out.pdf) && out.pdf > 0;
}

float Sphere::pdfToward(const Vec3& ref, const Hit& onShape) const {
  const Vec3 toC = c_ - ref;
  const float d2 = lengthSquared(toC);
  if (d2 <= r_ * r_ * 1.0001f) return solidAngleDensity(ref, onShape.p, onShape.ng, area());
  return uniformConePdf(SphereCone(toC, r_).oneMinusCosMax);
}

// ---------------------------------------------------------------- factory

namespace {

std::shared_ptr<TriangleMesh> makeRectangle(const Transform& T, bool flip) {
  std::vector<Vec3> p = {T.point({-1, -1, 0}), T.point({1, -1, 0}), T.point({1, 1, 0}),
                         T.point({-1, 1, 0})};
  std::vector<Vec2> uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return std::make_shared<TriangleMesh>(std::move(p), std::vector<Vec3>{}, std::move(uv),
                                        std::vector<uint32_t>{0, 1, 2, 0, 2, 3}, flip, true);
}

std::shared_ptr<TriangleMesh> makeCube(const Transform& T, bool flip) {
  std::vector<Vec3> p;
  std::vector<Vec2> uv;
  std::vector<uint32_t> idx;
  // Each face: a normal axis and sign; corners listed counter-clockwise seen
  // from outside so the winding gives an outward normal.
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      const uint32_t base = uint32_t(p.size());
      const float s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (int k = 0; k < 4; ++k) {
        Vec3 v;
        v[axis] = float(sign);
        v[a1] = s[k][0];
        v[a2] = s[k][1] * float(sign);
        p.push_back(T.point(v));
        uv.push_back({(s[k][0] + 1) / 2, (s[k][1] + 1) / 2});
      }
      idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
  return std::make_shared<TriangleMesh>(std::move(p), std::vector<Vec3>{}, std::move(uv),
                                        std::move(idx), flip, true);
}

std::shared_ptr<TriangleMesh> loadObj(const PluginNode& node, const std::string& directory,
                                      const Transform& T, bool flip) {
  namespace fs = std::filesystem;
  const fs::path path = node.filePath("filename", "mesh file", directory);
  const Property* fp = node.find("filename");
  const bool faceNormals = node.getBool("face_normals", false);
  const bool flipTex = node.getBool("flip_tex_coords", true);

  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.vertex_color = false;
  // Any .mtl is parsed by the library but unused: materials come from the scene.
  cfg.mtl_search_path = path.parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path.string(), cfg)) {
    node.fail(*fp, "cannot read OBJ " + path.string() + ": " + reader.Error());
  }
  const auto& attrib = reader.GetAttrib();
  std::vector<Vec3> pos, nrm;
  std::vector<Vec2> uv;
  std::vector<uint32_t> idx;
  bool hasN = !attrib.normals.empty() && !faceNormals;
  bool hasUV = !attrib.texcoords.empty();
  // Vertices are expanded per corner: OBJ indexes position, normal and uv
  // separately, Embree wants one index.
  for (const auto& sh : reader.GetShapes()) {
    for (const auto& ix : sh.mesh.indices) {
      if (ix.vertex_index < 0 || size_t(ix.vertex_index) * 3 + 2 >= attrib.vertices.size())
        node.fail(*fp, path.string() + ": a face refers to a vertex that does not exist");
      const float* v = &attrib.vertices[size_t(ix.vertex_index) * 3];
      pos.push_back(T.point(Vec3(v[0], v[1], v[2])));
      if (hasN) {
        if (ix.normal_index < 0) {
          hasN = false;
        } else {
          const float* n = &attrib.normals[size_t(ix.normal_index) * 3];
          nrm.push_back(worldNormal(T, Vec3(n[0], n[1], n[2])));
        }
      }
      if (hasUV) {
        if (ix.texcoord_index < 0) {
          hasUV = false;
        } else {
          const float* t = &attrib.texcoords[size_t(ix.texcoord_index) * 2];
          uv.push_back({t[0], flipTex ? 1 - t[1] : t[1]});
        }
      }
      idx.push_back(uint32_t(idx.size()));
    }
  }
  if (!hasN) nrm.clear();
  if (!hasUV) uv.clear();
  if (idx.empty()) node.fail(*fp, path.string() + " holds no faces");
  return std::make_shared<TriangleMesh>(std::move(pos), std::move(nrm), std::move(uv),
                                        std::move(idx), flip, faceNormals || !hasN);
}

// The checks every triangle mesh gets, whatever made it.
std::shared_ptr<Shape> finishMesh(const PluginNode& node, std::shared_ptr<TriangleMesh> mesh,
                                  const ShapeContext& ctx) {
  ctx.stats.degenerateTriangles += mesh->skipped;
  if (mesh->triangleCount() == 0 && ctx.stats.emptyShapes++ == 0)
    ctx.stats.firstEmpty = node.file + ":" + std::to_string(node.line);
  return mesh;
}

}  // namespace

std::shared_ptr<Shape> createRectangle(const PluginNode& node, const ShapeContext& ctx) {
  auto mesh = makeRectangle(ctx.toWorld, ctx.flip);
  mesh->markParallelograms();
  return finishMesh(node, mesh, ctx);
}

std::shared_ptr<Shape> createCube(const PluginNode& node, const ShapeContext& ctx) {
  auto mesh = makeCube(ctx.toWorld, ctx.flip);
  mesh->markParallelograms();
  return finishMesh(node, mesh, ctx);
}

std::shared_ptr<Shape> createObj(const PluginNode& node, const ShapeContext& ctx) {
  return finishMesh(node, loadObj(node, ctx.directory, ctx.toWorld, ctx.flip), ctx);
}

std::shared_ptr<Shape> createPly(const PluginNode& node, const ShapeContext& ctx) {
  const std::string path = node.filePath("filename", "mesh file", ctx.directory);
  const bool faceNormals = node.getBool("face_normals", false);
  // Mitsuba's PLY reader, unlike its OBJ reader, keeps v as it is by default.
  const bool flipTex = node.getBool("flip_tex_coords", false);
  PlyMesh ply;
  try {
    ply = readPly(path);
  } catch (const Error& e) {
    node.fail(*node.find("filename"), e.what());
  }
  for (Vec3& p : ply.positions) p = ctx.toWorld.point(p);
  for (Vec3& n : ply.normals) n = worldNormal(ctx.toWorld, n);
  if (flipTex)
    for (Vec2& t : ply.uvs) t.y = 1 - t.y;
  if (faceNormals) ply.normals.clear();
  const bool noNormals = ply.normals.empty();
  return finishMesh(node,
                    std::make_shared<TriangleMesh>(std::move(ply.positions), std::move(ply.normals),
                                                   std::move(ply.uvs), std::move(ply.triangles),
                                                   ctx.flip, noNormals),
                    ctx);
}

std::shared_ptr<Shape> createDisk(const PluginNode&, const ShapeContext& ctx) {
  // to_world is invertible (the transform parser refuses singular ones), so
  // the axes span a plane.
  return std::make_shared<Disk>(ctx.toWorld.point(Vec3(0)), ctx.toWorld.vector(Vec3(1, 0, 0)),
                                ctx.toWorld.vector(Vec3(0, 1, 0)), ctx.flip);
}

std::shared_ptr<Shape> createSphere(const PluginNode& node, const ShapeContext& ctx) {
  const Vec3 c = node.getPoint("center", Vec3(0));
  const float r = float(node.getFloat("radius", 1.0));
  if (!(r > 0)) node.fail("sphere radius must be positive");
  // Mitsuba applies to_world to the centre and scales the radius by it; it
  // takes no non-uniform scale or shear, which would make an ellipsoid.
  const Vec3 cw = ctx.toWorld.point(c);
  const float scale = std::cbrt(std::abs(float(ctx.toWorld.determinant3x3())));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double mtm = 0;  // (M^T M)_ij, s^2 on the diagonal and 0 off it for a similarity
      for (int k = 0; k < 3; ++k) mtm += ctx.toWorld.m[k][i] * ctx.toWorld.m[k][j];
      const double expected = i == j ? double(scale) * scale : 0.0;
      if (std::abs(mtm - expected) > 1e-5 * double(scale) * scale)
        node.fail(
            "a sphere's to_world must scale uniformly (Mitsuba's takes no other); for an "
            "ellipsoid, instance a sphere (shapegroup + instance) or use a mesh");
    }
  // Its axes: to_world's columns over the scale (a reflection keeps its sign).
  Vec3 axes[3];
  for (int j = 0; j < 3; ++j)
    axes[j] =
        Vec3(float(ctx.toWorld.m[0][j]), float(ctx.toWorld.m[1][j]), float(ctx.toWorld.m[2][j])) /
        scale;
  return std::make_shared<Sphere>(cw, r * scale, ctx.flip, Frame(axes[0], axes[1], axes[2]));
}

}  // namespace kiln
