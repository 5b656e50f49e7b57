// Geometry: Mitsuba's `rectangle`, `cube`, `obj` and `ply` become triangle meshes
// (exact: they are flat-faced), `sphere` and `disk` are analytic. Each shape can carry an
// area light (lights/area.h), so it also knows how to sample points on itself
// as seen from a point.
#pragma once

#include <embree3/rtcore.h>

#include <memory>
#include <string>
#include <vector>

#include "render/bsdfs/bsdf.h"
#include "render/core/math.h"
#include "render/core/plugin_table.h"
#include "render/core/transform.h"

namespace kiln {

class AreaLight;
class PluginNode;
class Shape;

struct Bounds {
  Vec3 lo{INFINITY}, hi{-INFINITY};
  void extend(const Vec3& p) { lo = vmin(lo, p), hi = vmax(hi, p); }
  void extend(const Bounds& b) { lo = vmin(lo, b.lo), hi = vmax(hi, b.hi); }
  bool valid() const { return lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z; }
};

// A surface point found by tracing.
struct Hit {
  float t = INFINITY;
  Vec3 p;
  Vec3 ng;      // unit geometric normal, on the shape's front (after flip_normals)
  Vec3 ns;      // unit shading normal, same hemisphere as ng
  Vec3 pError;  // bound on the absolute float error of p, per component
  Vec2 uv;
  const Shape* shape = nullptr;
  uint32_t prim = 0;
  // dp/du and dp/dv in the world, filled in for instanced hits on shapes
  // that perturb normals (the shape itself knows only its group's space).
  bool hasTangents = false;
  Vec3 dpdu, dpdv;
  // Where a bump or normal map replaced ns and softens its shadow terminator
  // (shadow_terminator.h): the shading normal before, and the term's alpha^2
  // (0: no term).
  Vec3 nsBase;
  float terminatorAlpha2 = 0;
};

// dp/du and dp/dv at a hit (Shape::tangents, or the instanced hit's own).
void hitTangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv);
// The shading frame at a hit: about ns, its x axis along dp/du where the
// shape's BSDF is anisotropic (Mitsuba's sh_frame), any axis otherwise.
Frame shadingFrame(const Hit& hit);

// A point on a shape sampled from a reference point, density per solid angle.
struct ShapeSample {
  Vec3 p, n, pError;
  float pdf = 0;
  // Where on a mesh (the triangle and the barycentrics of its second and
  // third vertex), for Shape::uvAt.
  uint32_t prim = 0;
  Vec2 bary;
};

// Error bound of a point computed as b0 p0 + b1 p1 + b2 p2 in float.
inline Vec3 barycentricError(const Vec3& p0, const Vec3& p1, const Vec3& p2, float b0, float b1,
                             float b2) {
  constexpr float kGamma = 7 * 0x1p-24f / (1 - 7 * 0x1p-24f);
  auto a = [](const Vec3& v) { return Vec3(std::abs(v.x), std::abs(v.y), std::abs(v.z)); };
  return (a(p0 * b0) + a(p1 * b1) + a(p2 * b2)) * kGamma;
}

class Shape {
 public:
  virtual ~Shape() = default;
  virtual unsigned attach(RTCDevice device, RTCScene scene) const = 0;
  // Fills p, normals and uv from Embree's hit record.
  virtual void completeHit(const Ray& ray, const RTCHit& rh, Hit& hit) const = 0;
  // dp/du and dp/dv at a completed hit (for bump mapping); where the uv
  // parametrisation degenerates, any two vectors spanning the tangent plane.
  virtual void tangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv) const = 0;
  virtual float area() const = 0;
  virtual Bounds bounds() const = 0;
  virtual bool sampleToward(const Vec3& ref, float uSelect, Vec2 u, ShapeSample& out) const = 0;
  // A point uniformly by area: pdf is 1 / area (light subpaths start here).
  virtual bool sampleArea(float uSelect, Vec2 u, ShapeSample& out) const = 0;
  // Solid-angle density of sampleToward(ref) producing the point `onShape`.
  virtual float pdfToward(const Vec3& ref, const Hit& onShape) const = 0;
  // The texture coordinate of a sampled point, as a hit there would have it
  // (a textured emitter asks; other lights never do).
  virtual Vec2 uvAt(const ShapeSample& s) const = 0;

  std::shared_ptr<BSDF> bsdf;
  // The area emitter on this shape; null when it emits nothing.
  std::shared_ptr<AreaLight> areaLight;
  bool isEmitter() const { return areaLight != nullptr; }
  // bsdf->perturbsNormal(), asked once when the shape is made.
  bool perturbsNormal = false;
  // bsdf->isAnisotropic(), asked once too: hits then need dp/du.
  bool anisotropic = false;
  // bsdf->opacity() (Mitsuba's mask), asked once: every ray is alpha-tested
  // against it by an Embree filter; null for an opaque shape.
  const Texture* opacity = nullptr;
  std::string id;  // for messages

 protected:
  // Commits g, installs the alpha test when the shape has an opacity, and
  // attaches g to the scene (the id Embree gives it).
  unsigned commitAndAttach(RTCGeometry g, RTCScene scene) const;
};

class TriangleMesh final : public Shape {
 public:
  // Takes world-space data; drops degenerate triangles (counted in `skipped`).
  TriangleMesh(std::vector<Vec3> positions, std::vector<Vec3> normals, std::vector<Vec2> uvs,
               std::vector<uint32_t> indices, bool flipNormals, bool faceNormals);
  unsigned attach(RTCDevice device, RTCScene scene) const override;
  void completeHit(const Ray& ray, const RTCHit& rh, Hit& hit) const override;
  void tangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv) const override;
  float area() const override { return totalArea_; }
  Bounds bounds() const override { return bounds_; }
  bool sampleToward(const Vec3& ref, float uSelect, Vec2 u, ShapeSample& out) const override;
  bool sampleArea(float uSelect, Vec2 u, ShapeSample& out) const override;
  float pdfToward(const Vec3& ref, const Hit& onShape) const override;
  Vec2 uvAt(const ShapeSample& s) const override;
  size_t triangleCount() const { return indices_.size() / 3; }
  size_t skipped = 0;
  // Declares that triangles 2k and 2k+1 are (a,b,c) and (a,c,d) of a
  // parallelogram (rectangles and cube faces): light samples then map the 2-D
  // sample onto the parallelogram directly, which keeps a stratified or QMC
  // pattern stratified over the light instead of splitting it by triangle.
  void markParallelograms();
  // Only textures read uvs: a mesh whose materials have none frees them
  // (its hits then carry barycentrics as uv, as a mesh without uvs does).
  void dropUVs() { std::vector<Vec2>().swap(uv_); }
  bool hasUVs() const { return !uv_.empty(); }

 private:
  // uv at barycentrics (b1, b2) of triangle `tri` (the barycentrics
  // themselves without uvs, as completeHit).
  Vec2 interpolatedUV(uint32_t tri, float b1, float b2) const;
  std::vector<Vec3> p_, n_;
  std::vector<Vec2> uv_;
  std::vector<uint32_t> indices_;
  std::vector<float> areaCdf_;  // running sum of triangle areas
  float totalArea_ = 0;
  bool flip_, faceNormals_;
  bool parallelograms_ = false;
  Bounds bounds_;
};

class Sphere final : public Shape {
 public:
  // `axes`: the world directions of the sphere's own x, y and z (its
  // to_world's rotation), which its uv parametrisation follows.
  Sphere(Vec3 center, float radius, bool flipNormals,
         const Frame& axes = Frame(Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)))
      : c_(center), r_(radius), flip_(flipNormals), axes_(axes) {}
  unsigned attach(RTCDevice device, RTCScene scene) const override;
  void completeHit(const Ray& ray, const RTCHit& rh, Hit& hit) const override;
  void tangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv) const override;
  float area() const override { return 4 * kPi * r_ * r_; }
  Bounds bounds() const override;
  bool sampleToward(const Vec3& ref, float uSelect, Vec2 u, ShapeSample& out) const override;
  bool sampleArea(float uSelect, Vec2 u, ShapeSample& out) const override;
  float pdfToward(const Vec3& ref, const Hit& onShape) const override;
  Vec2 uvAt(const ShapeSample& s) const override;

 private:
  Vec2 uvOf(const Vec3& n) const;  // of the unit outward normal
  Vec3 c_;
  float r_;
  bool flip_;
  Frame axes_;  // s, t, n: the sphere's x, y, z
};

// Mitsuba's `disk`: the unit disk in z = 0 facing +z, placed by to_world,
// which may make it an ellipse (any x and y axes that span a plane). A
// circle goes through Embree's oriented discs; an ellipse through a user
// geometry whose callbacks intersect the plane (Kiln casts single rays, so
// they take N = 1). uv = (r, phi / 2pi) in the unit disk's coordinates, as
// Mitsuba's; area sampling maps a concentric disk sample through the axes,
// which keeps it uniform in area.
class Disk final : public Shape {
 public:
  // `axisX` and `axisY` are the images of the unit disk's x and y axes.
  Disk(Vec3 center, Vec3 axisX, Vec3 axisY, bool flipNormals);
  unsigned attach(RTCDevice device, RTCScene scene) const override;
  void completeHit(const Ray& ray, const RTCHit& rh, Hit& hit) const override;
  void tangents(const Hit& hit, Vec3& dpdu, Vec3& dpdv) const override;
  float area() const override { return area_; }
  Bounds bounds() const override;
  bool sampleToward(const Vec3& ref, float uSelect, Vec2 u, ShapeSample& out) const override;
  bool sampleArea(float uSelect, Vec2 u, ShapeSample& out) const override;
  float pdfToward(const Vec3& ref, const Hit& onShape) const override;
  Vec2 uvAt(const ShapeSample& s) const override;
  // The ray parameter where o + t d meets the disk, or a negative value.
  float intersect(const Vec3& o, const Vec3& d) const;

 private:
  Vec2 uvOf(const Vec3& p) const;  // of a point on the disk
  // The unit disk coordinates of a point in the disk's plane.
  Vec2 local(const Vec3& p) const;
  Vec3 c_, a_, b_, n_;  // centre, the axes' images, unit normal (flip applied)
  float gInv_[3];       // the inverse Gram matrix of a_, b_: xx, xy, yy
  float area_;
  bool circular_;
};

struct ShapeStats {
  size_t degenerateTriangles = 0;
  // Meshes whose every triangle is degenerate: loaded (Mitsuba renders such
  // files as nothing) but left out of the scene.
  size_t emptyShapes = 0;
  std::string firstEmpty;  // "FILE:LINE" of the first
};

// What every shape's factory is given beside its node.
struct ShapeContext {
  const std::string& directory;  // relative file names resolve against it
  Transform toWorld;
  bool flip = false;  // flip_normals
  ShapeStats& stats;
};
std::shared_ptr<Shape> createRectangle(const PluginNode& node, const ShapeContext& ctx);
std::shared_ptr<Shape> createCube(const PluginNode& node, const ShapeContext& ctx);
std::shared_ptr<Shape> createObj(const PluginNode& node, const ShapeContext& ctx);
std::shared_ptr<Shape> createSphere(const PluginNode& node, const ShapeContext& ctx);
std::shared_ptr<Shape> createPly(const PluginNode& node, const ShapeContext& ctx);
std::shared_ptr<Shape> createDisk(const PluginNode& node, const ShapeContext& ctx);

// The shape table (shapes/registry.cpp).
using ShapeFactory = std::shared_ptr<Shape> (*)(const PluginNode& node, const ShapeContext& ctx);
const PluginTable<ShapeFactory>& shapeTable();
// Builds a shape (and its BSDF and area emitter) from its XML node, its
// to_world preceded by `worldShift` (the scene's camera-relative move).
// Relative file names resolve against `directory`.
std::shared_ptr<Shape> createShape(const PluginNode& node, const std::string& directory,
                                   ShapeStats& stats, const Transform& worldShift = Transform());

}  // namespace kiln
