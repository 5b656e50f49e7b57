// A loaded scene: shapes and lights in an Embree BVH, the camera, and the
// render settings the XML gives (film size, spp, pixel filter, integrator).
#pragma once

#include <embree3/rtcore.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "render/film/rfilter.h"
#include "render/lights/area.h"
#include "render/lights/environment.h"
#include "render/lights/light.h"
#include "render/scene/camera.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"

namespace kiln {

// What the command line may override in the scene's own settings.
struct SceneOverrides {
  std::map<std::string, std::string> defines;  // -D name=value
  int spp = 0;                                 // 0: keep the scene's
  std::string rfilter;                         // empty: keep the scene's
  std::string integrator;                      // empty: keep the scene's
};

class Scene {
 public:
  static std::unique_ptr<Scene> load(const std::string& file, const SceneOverrides& ov = {});
  static std::unique_ptr<Scene> fromString(const std::string& xml, const std::string& directory,
                                           const SceneOverrides& ov = {});
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  bool intersect(const Ray& ray, Hit& hit) const;
  // True when something blocks the open segment between two surface points
  // (each with its normal and float error bound).
  bool occluded(const Vec3& from, const Vec3& fromNormal, const Vec3& fromError, const Vec3& to,
                const Vec3& toNormal, const Vec3& toError) const;

  // Light sampling: a light chosen by power (the environment included), then
  // Light::sampleLi from `ref`.
  bool sampleLight(const Vec3& ref, float uLight, float uSelect, Vec2 u, LightSample& out) const;
  // A light chosen by power (the environment included), then Light::sampleLe.
  bool sampleEmission(float uLight, float uSelect, Vec2 uPos, Vec2 uDir, EmissionSample& out) const;
  // Density (solid angle, choice included) that sampleLight picks `onLight`.
  float lightPdf(const Vec3& ref, const Hit& onLight) const;
  // Emitted radiance leaving a hit on an emitter toward wo (front side only).
  static Color emitted(const Hit& hit, const Vec3& wo);
  // Radiance from the environment seen along dir (0 without one), and the
  // density (solid angle, choice included) that sampleLight picks dir.
  Color environmentLe(const Vec3& dir) const { return env_ ? env_->Le(dir) : Color(0); }
  float environmentPdf(const Vec3& dir) const { return env_ ? env_->pmf * env_->pdf(dir) : 0; }
  bool hasEnvironment() const { return env_ != nullptr; }
  // Point, spot or directional lights: only light sampling finds them.
  bool hasDeltaLights() const { return !deltaLights_.empty(); }
  // The bounding sphere's radius (at least 1e-3): light from the environment
  // enters the scene through its disks.
  float boundingRadius() const;
  // True when something blocks the ray from a surface point toward infinity.
  bool occludedToward(const Vec3& from, const Vec3& fromNormal, const Vec3& fromError,
                      const Vec3& dir) const;

  const PerspectiveCamera& camera() const { return camera_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int spp() const { return spp_; }
  uint64_t samplerSeed() const { return samplerSeed_; }
  const std::string& samplerName() const { return samplerName_; }
  const PixelFilter& pixelFilter() const { return filter_; }
  const PluginNode& integratorNode() const { return *integratorNode_; }
  const std::string& integratorType() const { return integratorType_; }
  const std::vector<std::shared_ptr<Shape>>& shapes() const { return shapes_; }
  // Every light: area lights in shape order, the delta lights in file order,
  // then the environment.
  const std::vector<const Light*>& lights() const { return lights_; }
  size_t lightCount() const { return lights_.size(); }
  Bounds bounds() const { return bounds_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  // Wall time of Embree's BVH build (rtcCommitScene) at load.
  double bvhSeconds() const { return bvhSeconds_; }
  size_t degenerateTriangles() const { return stats_.degenerateTriangles; }
  const std::string& file() const { return file_; }
  // Every position the scene gives (camera, shapes, hits) is the world's
  // moved by this (camera-relative rendering; see worldShift_).
  const Transform& worldShift() const { return worldShift_; }
  RTCScene embreeScene() const { return rtcScene_; }

 private:
  Scene() = default;
  void build(const SceneDescription& d, const SceneOverrides& ov);
  const PluginNode& readTopLevel(const SceneDescription& d, const SceneOverrides& ov);
  void readFilm(const PluginNode* filmNode, const std::string& sceneFile);
  void readSampler(const PluginNode& samplerNode);
  void readCamera(const PluginNode& sensor);
  void buildEmbree();
  RTCScene newEmbreeScene() const;  // robust, high-quality BVH
  // Attaches each shape to `scene`, recording it by geometry id and
  // extending `bounds` (the top level's or a shapegroup's).
  void attachShapes(const std::vector<std::shared_ptr<Shape>>& shapes, RTCScene scene,
                    std::vector<const Shape*>& geomToShape, Bounds& bounds) const;
  void chooseLightsByPower();

  RTCDevice device_ = nullptr;
  RTCScene rtcScene_ = nullptr;
  std::vector<std::shared_ptr<Shape>> shapes_;
  std::vector<std::shared_ptr<BSDF>> definitions_;  // top-level <bsdf> elements
  double bvhSeconds_ = 0;
  std::vector<const Shape*> geomToShape_;
  // Mitsuba's shapegroup (its shapes in an Embree scene of their own) and
  // instance (a group placed by a transform, already shifted with the world).
  struct ShapeGroup {
    std::vector<std::shared_ptr<Shape>> shapes;
    std::vector<const Shape*> geomToShape;
    RTCScene scene = nullptr;
    Bounds bounds;
  };
  struct Instance {
    const ShapeGroup* group;
    Transform toWorld;
  };
  void readShapeGroup(const PluginNode& node, const SceneDescription& d);
  void readInstance(const PluginNode& node, const SceneDescription& d);
  // A hit on an instance, completed in the group's space and moved to the world's.
  void completeInstancedHit(const Instance& in, const Ray& ray, const RTCHit& rh, Hit& hit) const;
  std::vector<std::unique_ptr<ShapeGroup>> groups_;
  std::map<const PluginNode*, const ShapeGroup*> groupOfNode_;
  std::vector<Instance> instances_;
  std::vector<int> geomToInstance_;  // top-level geometry id -> instances_ index, or -1
  std::vector<const Light*> lights_;
  std::vector<float> lightCdf_;  // running sum of the lights' power
  std::unique_ptr<Environment> env_;
  std::vector<std::unique_ptr<Light>> deltaLights_;  // point, spot, directional
  PerspectiveCamera camera_;
  // Camera-relative rendering: the world is moved (in double, before any
  // position is rounded to float) so the camera sits at the origin, where
  // float positions are finest; a scene 1e5 from the origin then renders as
  // exactly as one at it. Every stage sees only the moved world.
  Transform worldShift_;
  PixelFilter filter_;
  int width_ = 768, height_ = 576, spp_ = 4;
  uint64_t samplerSeed_ = 0;
  std::string samplerName_ = "independent";
  std::shared_ptr<PluginNode> integratorNode_;
  std::string integratorType_ = "path";
  Bounds bounds_;
  ShapeStats stats_;
  std::vector<std::string> warnings_;
  std::string file_;
};

// Moves a ray origin off a surface along its unit normal n (facing the side
// the ray leaves by) just past the bound on p's float error and Embree's
// rounding, then rounds away
// from the surface, so the ray cannot re-hit the surface it leaves at any
// distance from the origin (pbrt-v4's scheme). Unlike a fixed ULP step, the
// move is along the normal, so near an edge it does not cross the adjacent face.
Vec3 offsetRayOrigin(const Vec3& p, const Vec3& pError, const Vec3& n);
// A ray leaving the hit in direction d.
Ray spawnRay(const Hit& hit, const Vec3& d);

}  // namespace kiln
