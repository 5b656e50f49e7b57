#include "render/scene/scene.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "render/core/error.h"
#include "render/core/warp.h"
#include "render/lights/emitter.h"
#include "render/samplers/sampler.h"

namespace kiln {

Vec3 offsetRayOrigin(const Vec3& p, const Vec3& pError, const Vec3& n) {
  // Past the bound on p's own error (x4), and past the rounding Embree makes
  // when it translates the primitive to the ray origin, which is a few ulps
  // of p's largest coordinate whatever p's error along the normal (a point on
  // the plane z = 0 has none).
  const float maxAbs = std::max(std::abs(p.x), std::max(std::abs(p.y), std::abs(p.z)));
  const float d =
      4 * (std::abs(n.x) * pError.x + std::abs(n.y) * pError.y + std::abs(n.z) * pError.z) +
      16 * 0x1p-24f * maxAbs;
  const Vec3 offset = n * d;
  Vec3 po = p + offset;
  for (int i = 0; i < 3; ++i) {
    if (offset[i] > 0)
      po[i] = nextFloatUp(po[i]);
    else if (offset[i] < 0)
      po[i] = nextFloatDown(po[i]);
  }
  return po;
}

Ray spawnRay(const Hit& hit, const Vec3& d) {
  Ray r;
  r.o = offsetRayOrigin(hit.p, hit.pError, dot(hit.ng, d) >= 0 ? hit.ng : -hit.ng);
  r.d = d;
  r.tmax = INFINITY;
  return r;
}

namespace {
// Embree calls this from C code, so it must not throw; its errors are fatal
// (out of memory, or a bug in how Kiln calls it).
void embreeError(void*, RTCError code, const char* str) {
  std::fprintf(stderr, "kiln: error: Embree error %d: %s\n", int(code), str ? str : "");
  std::abort();
}
}  // namespace

Scene::~Scene() {
  if (rtcScene_) rtcReleaseScene(rtcScene_);
  for (auto& g : groups_)
    if (g->scene) rtcReleaseScene(g->scene);
  if (device_) rtcReleaseDevice(device_);
}

std::unique_ptr<Scene> Scene::load(const std::string& file, const SceneOverrides& ov) {
  SceneDescription d = parseSceneFile(file, ov.defines);
  std::unique_ptr<Scene> s(new Scene());
  s->file_ = file;
  s->build(d, ov);
  return s;
}

std::unique_ptr<Scene> Scene::fromString(const std::string& xml, const std::string& directory,
                                         const SceneOverrides& ov) {
  SceneDescription d = parseSceneString(xml, "<string>", directory, ov.defines);
  std::unique_ptr<Scene> s(new Scene());
  s->file_ = "<string>";
  s->build(d, ov);
  return s;
}

void Scene::build(const SceneDescription& d, const SceneOverrides& ov) {
  const PluginNode& sensor = readTopLevel(d, ov);
  if (sensor.type != "perspective")
    sensor.fail("unknown sensor type \"" + sensor.type + "\"; Kiln supports perspective");
  std::shared_ptr<PluginNode> filmNode, samplerNode;
  for (auto& c : sensor.children) {
    if (c->tag == "film") {
      if (filmNode) c->fail("a sensor takes one film");
      filmNode = c;
    } else if (c->tag == "sampler") {
      if (samplerNode) c->fail("a sensor takes one sampler");
      samplerNode = c;
    } else {
      c->fail("<" + c->tag + "> cannot be nested in a sensor");
    }
  }
  readFilm(filmNode.get(), d.file);
  if (!ov.rfilter.empty()) filter_ = pixelFilterByName(ov.rfilter);
  if (samplerNode) readSampler(*samplerNode);
  if (ov.spp != 0) spp_ = ov.spp;
  readCamera(sensor);
  buildEmbree();
  chooseLightsByPower();
}

// Shapes, BSDFs, the environment and the integrator; returns the sensor.
const PluginNode& Scene::readTopLevel(const SceneDescription& d, const SceneOverrides& ov) {
  const PluginNode& root = *d.root;
  for (auto& c : root.children)
    if (c->tag == "sensor") {
      const Transform toWorld = c->getTransform("to_world");
      worldShift_ = Transform::translate(-toWorld.m[0][3], -toWorld.m[1][3], -toWorld.m[2][3]);
      break;
    }
  std::shared_ptr<PluginNode> sensorNode;
  for (auto& c : root.children) {
    // A top-level light or texture that a <ref> names is a declaration: it
    // belongs to the objects that refer to it, which build it.
    if ((c->tag == "emitter" || c->tag == "texture") && !c->id.empty() && d.referenced.count(c->id))
      continue;
    if (c->tag == "shape" && c->type == "shapegroup") {
      readShapeGroup(*c, d);
    } else if (c->tag == "shape" && c->type == "instance") {
      readInstance(*c, d);
    } else if (c->tag == "shape") {
      auto shape = createShape(*c, d.directory, stats_, worldShift_);
      if (shape->area() > 0) shapes_.push_back(std::move(shape));
    } else if (c->tag == "sensor") {
      if (sensorNode) c->fail("Kiln renders one sensor; remove the others");
      sensorNode = c;
    } else if (c->tag == "integrator") {
      if (integratorNode_) c->fail("the scene declares a second integrator");
      integratorNode_ = c;
      // Mitsuba's moment integrator renders its nested one and adds the
      // moments as AOVs: Kiln's EXR always carries them (the variances).
      if (c->type == "moment") {
        auto nested = c->childrenWithTag("integrator");
        if (nested.size() != 1 || c->children.size() != 1)
          c->fail("moment needs exactly one nested <integrator> (Kiln renders one)");
        integratorNode_ = nested[0];
      }
    } else if (c->tag == "bsdf") {
      // Validates definitions that are only referenced later, and keeps them
      // alive so that what they decoded (textures) is shared, not redone.
      definitions_.push_back(createBSDF(*c));
    } else if (c->tag == "emitter") {
      std::unique_ptr<Light> light = createEmitter(*c, EmitterContext{d.directory, worldShift_});
      if (!light->isInfinite() || light->isDelta()) {
        deltaLights_.push_back(std::move(light));
      } else {
        if (env_) c->fail("the scene already has an environment emitter; Kiln takes one");
        env_.reset(static_cast<Environment*>(light.release()));
      }
    } else {
      c->fail("<" + c->tag + "> is not supported at the top level of a scene");
    }
  }
  if (stats_.emptyShapes > 0)
    warnings_.push_back(Error::where(d.file, 0) + "left out " + std::to_string(stats_.emptyShapes) +
                        " shape(s) whose triangles are all degenerate (the first at " +
                        stats_.firstEmpty + ")");
  if (!sensorNode) root.fail("the scene has no <sensor>; add a perspective sensor");
  if (!integratorNode_) {
    integratorNode_ = std::make_shared<PluginNode>();
    integratorNode_->tag = "integrator";
    integratorNode_->type = "path";
    integratorNode_->file = d.file;
  }
  integratorType_ = ov.integrator.empty() ? integratorNode_->type : ov.integrator;
  return *sensorNode;
}

void Scene::readShapeGroup(const PluginNode& node, const SceneDescription& d) {
  auto group = std::make_unique<ShapeGroup>();
  for (auto& c : node.children) {
    if (c->tag != "shape") c->fail("a shapegroup holds only shapes");
    // In the group's own space: each instance places it.
    auto shape = createShape(*c, d.directory, stats_, Transform());
    if (shape->isEmitter())
      c->fail(
          "an instanced shape cannot emit (Kiln, as Mitsuba, samples lights in the world); "
          "give the light its own shape outside the shapegroup");
    if (shape->area() > 0) group->shapes.push_back(std::move(shape));
  }
  if (node.children.empty()) node.fail("a shapegroup needs at least one nested shape");
  node.checkAllRead();
  groupOfNode_[&node] = group.get();
  groups_.push_back(std::move(group));
}

void Scene::readInstance(const PluginNode& node, const SceneDescription& d) {
  if (node.children.size() != 1 || node.children[0]->type != "shapegroup")
    node.fail("an instance takes exactly one <ref> to a shapegroup");
  const PluginNode& groupNode = *node.children[0];
  if (!groupOfNode_.count(&groupNode)) readShapeGroup(groupNode, d);
  instances_.push_back({groupOfNode_.at(&groupNode), worldShift_ * node.getTransform("to_world")});
  node.checkAllRead();
}

// The film's size and pixel filter (Mitsuba's defaults without a film).
void Scene::readFilm(const PluginNode* filmNode, const std::string& sceneFile) {
  filter_ = pixelFilterByName("gaussian");  // Mitsuba's default rfilter
  if (filmNode) {
    const PluginNode& film = *filmNode;
    if (film.type != "hdrfilm") film.fail("unknown film \"" + film.type + "\"; use hdrfilm");
    width_ = film.getInt("width", 768);
    height_ = film.getInt("height", 576);
    const Property* ff = film.find("file_format");
    if (ff && ff->text != "openexr" && ff->text != "exr")
      warnings_.push_back(Error::where(film.file, ff->line) + "file_format \"" + ff->text +
                          "\" ignored: Kiln writes OpenEXR (and PNG with --png)");
    const Property* pf = film.find("pixel_format");
    if (pf && pf->text != "rgb")
      warnings_.push_back(Error::where(film.file, pf->line) + "pixel_format \"" + pf->text +
                          "\" ignored: Kiln writes RGB plus its statistics channels");
    const Property* cf = film.find("component_format");
    if (cf && cf->text != "float32")
      warnings_.push_back(Error::where(film.file, cf->line) + "component_format \"" + cf->text +
                          "\" ignored: Kiln writes float32");
    for (auto& c : film.children) {
      if (c->tag != "rfilter") c->fail("<" + c->tag + "> cannot be nested in a film");
      filter_ = createPixelFilter(*c);
    }
    film.checkAllRead();
  }
  if (width_ <= 0 || height_ <= 0 || width_ > 32768 || height_ > 32768 ||
      int64_t(width_) * height_ > (int64_t(1) << 28))
    throw Error(filmNode ? filmNode->file : sceneFile, filmNode ? filmNode->line : 0,
                "film resolution " + std::to_string(width_) + "x" + std::to_string(height_) +
                    " is out of range (1..32768 per side, at most 2^28 pixels); set width/height");
}

void Scene::readSampler(const PluginNode& sn) {
  // Mitsuba's names where they mean the same pattern; Kiln's own otherwise.
  samplerName_ = sn.type == "ldsampler" ? "sobol" : sn.type;
  spp_ = sn.getInt("sample_count", 4);
  samplerSeed_ = uint64_t(sn.getInt("seed", 0));
  if (!samplerTable().lookup(samplerName_))
    sn.fail(unknownNameMessage("sampler", sn.type, samplerNames()) +
            " (and reads ldsampler as sobol)");
  if (sn.type == "stratified" && !sn.getBool("jitter", true))
    sn.fail("stratified with jitter=false is not supported");
  for (auto& c : sn.children) c->fail("a sampler takes no nested plugins");
  sn.checkAllRead();
  if (spp_ <= 0) sn.fail("sample_count must be at least 1");
}

void Scene::readCamera(const PluginNode& sensor) {
  const FieldOfView fov = readFieldOfView(sensor);
  const float nearClip = float(sensor.getFloat("near_clip", 1e-2));
  const float farClip = float(sensor.getFloat("far_clip", 1e4));
  if (!(nearClip > 0) || !(farClip > nearClip)) sensor.fail("need 0 < near_clip < far_clip");
  // Mitsuba reads it for every projective camera; a pinhole has everything
  // in focus, so it changes nothing here.
  if (!(sensor.getFloat("focus_distance", farClip) > 0)) sensor.fail("focus_distance must be > 0");
  camera_ = PerspectiveCamera(worldShift_ * sensor.getTransform("to_world"), fov.degrees, fov.axis,
                              width_, height_, nearClip, farClip);
  sensor.checkAllRead();
}

RTCScene Scene::newEmbreeScene() const {
  RTCScene scene = rtcNewScene(device_);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  return scene;
}

void Scene::attachShapes(const std::vector<std::shared_ptr<Shape>>& shapes, RTCScene scene,
                         std::vector<const Shape*>& geomToShape, Bounds& bounds) const {
  for (auto& s : shapes) {
    if (s->opacity && !rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED))
      throw Error(file_, 0,
                  "this Embree was built without filter functions, which the mask BSDF needs; "
                  "install one with EMBREE_FILTER_FUNCTION (Debian's has it)");
    const unsigned id = s->attach(device_, scene);
    if (geomToShape.size() <= id) geomToShape.resize(id + 1, nullptr);
    geomToShape[id] = s.get();
    bounds.extend(s->bounds());
  }
}

void Scene::buildEmbree() {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw Error("cannot create the Embree device");
  rtcSetDeviceErrorFunction(device_, embreeError, nullptr);
  rtcScene_ = newEmbreeScene();
  attachShapes(shapes_, rtcScene_, geomToShape_, bounds_);
  for (auto& group : groups_) {
    group->scene = newEmbreeScene();
    attachShapes(group->shapes, group->scene, group->geomToShape, group->bounds);
    rtcCommitScene(group->scene);
  }
  for (size_t i = 0; i < instances_.size(); ++i) {
    const Instance& in = instances_[i];
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, in.group->scene);
    float m[12];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) m[r * 4 + k] = float(in.toWorld.m[r][k]);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, m);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rtcScene_, g);
    rtcReleaseGeometry(g);
    if (geomToShape_.size() <= id) geomToShape_.resize(id + 1, nullptr);
    if (geomToInstance_.size() <= id) geomToInstance_.resize(id + 1, -1);
    geomToInstance_[id] = int(i);
    const Bounds& b = in.group->bounds;
    if (b.valid())
      for (int corner = 0; corner < 8; ++corner)
        bounds_.extend(
            in.toWorld.point(Vec3(corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y,
                                  corner & 4 ? b.hi.z : b.lo.z)));
  }
  const auto bvhStart = std::chrono::steady_clock::now();
  rtcCommitScene(rtcScene_);
  bvhSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - bvhStart).count();
}

void Scene::chooseLightsByPower() {
  // Lights chosen in proportion to emitted power (Light::power).
  std::vector<Light*> lights;
  for (const auto& s : shapes_)
    if (s->isEmitter()) lights.push_back(s->areaLight.get());
  for (const auto& l : deltaLights_) lights.push_back(l.get());
  if (env_) lights.push_back(env_.get());
  for (Light* l : lights)
    l->setSceneSphere(bounds_.valid() ? (bounds_.lo + bounds_.hi) * 0.5f : Vec3(0),
                      bounds_.valid() ? 0.5f * length(bounds_.hi - bounds_.lo) : 1.0f);
  float total = 0;
  for (const Light* l : lights) {
    total += l->power();
    lightCdf_.push_back(total);
  }
  for (size_t i = 0; i < lights.size(); ++i) {
    const float prev = i == 0 ? 0 : lightCdf_[i - 1];
    lights[i]->pmf = (lightCdf_[i] - prev) / total;
  }
  lights_.assign(lights.begin(), lights.end());
}

bool Scene::intersect(const Ray& ray, Hit& hit) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = ray.o.x, rh.ray.org_y = ray.o.y, rh.ray.org_z = ray.o.z;
  rh.ray.dir_x = ray.d.x, rh.ray.dir_y = ray.d.y, rh.ray.dir_z = ray.d.z;
  rh.ray.tnear = 0;
  rh.ray.tfar = ray.tmax;
  rh.ray.mask = 0xffffffff;
  rh.ray.flags = 0;
  rh.ray.time = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(rtcScene_, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.hasTangents = false;  // callers reuse one Hit along a path
  hit.terminatorAlpha2 = 0;
  if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {
    completeInstancedHit(instances_[size_t(geomToInstance_[rh.hit.instID[0]])], ray, rh.hit, hit);
    return true;
  }
  hit.shape = geomToShape_[rh.hit.geomID];
  hit.prim = rh.hit.primID;
  hit.shape->completeHit(ray, rh.hit, hit);
  if (hit.shape->perturbsNormal) hit.shape->bsdf->perturbNormal(hit, -ray.d);
  return true;
}

void Scene::completeInstancedHit(const Instance& in, const Ray& ray, const RTCHit& rh,
                                 Hit& hit) const {
  hit.shape = in.group->geomToShape[rh.geomID];
  hit.prim = rh.primID;
  // The ray in the group's space, its direction not renormalised, so that
  // the hit distance is the world's; Embree's hit (normal, barycentrics) is
  // in that space too.
  const Transform& T = in.toWorld;
  Ray local;
  double o[3];
  for (int i = 0; i < 3; ++i)
    o[i] = T.inv[i][0] * ray.o.x + T.inv[i][1] * ray.o.y + T.inv[i][2] * ray.o.z + T.inv[i][3];
  local.o = Vec3(float(o[0]), float(o[1]), float(o[2]));
  local.d = T.inverseVector(ray.d);
  hit.shape->completeHit(local, rh, hit);
  if (hit.shape->perturbsNormal || hit.shape->anisotropic) {
    // Bump and normal maps perturb, and anisotropic lobes orient, in the
    // world, as for a shape placed directly (a non-uniform scale does not
    // commute with them).
    Vec3 dpdu, dpdv;
    hit.shape->tangents(hit, dpdu, dpdv);
    hit.dpdu = T.vector(dpdu);
    hit.dpdv = T.vector(dpdv);
    hit.hasTangents = true;
  }
  // To the world: the point (computed in double, its error carried through
  // |M| plus the final rounding) and both normals as normals.
  const Vec3 e = hit.pError;
  Vec3 err;
  for (int i = 0; i < 3; ++i)
    err[i] =
        float(std::abs(T.m[i][0]) * e.x + std::abs(T.m[i][1]) * e.y + std::abs(T.m[i][2]) * e.z);
  hit.p = T.point(hit.p);
  hit.pError = (err + Vec3(std::abs(hit.p.x), std::abs(hit.p.y), std::abs(hit.p.z)) * 0x1p-23f) *
               (1 + 0x1p-20f);
  hit.ng = normalize(T.normal(hit.ng));
  hit.ns = normalize(T.normal(hit.ns));
  if (hit.shape->perturbsNormal) hit.shape->bsdf->perturbNormal(hit, -ray.d);
}

bool Scene::occluded(const Vec3& from, const Vec3& fromNormal, const Vec3& fromError,
                     const Vec3& to, const Vec3& toNormal, const Vec3& toError) const {
  const Vec3 dir0 = to - from;
  const Vec3 o =
      offsetRayOrigin(from, fromError, dot(fromNormal, dir0) >= 0 ? fromNormal : -fromNormal);
  const Vec3 t = offsetRayOrigin(to, toError, dot(toNormal, dir0) <= 0 ? toNormal : -toNormal);
  const Vec3 d = t - o;
  const float dist = length(d);
  if (!(dist > 0)) return false;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
  r.dir_x = d.x / dist, r.dir_y = d.y / dist, r.dir_z = d.z / dist;
  r.tnear = 0;
  r.tfar = dist * (1 - 1e-4f);
  r.mask = 0xffffffff;
  r.flags = 0;
  r.time = 0;
  rtcOccluded1(rtcScene_, &ctx, &r);
  return r.tfar < 0;  // Embree sets tfar to -inf on a hit
}

bool Scene::occludedToward(const Vec3& from, const Vec3& fromNormal, const Vec3& fromError,
                           const Vec3& dir) const {
  const Vec3 o =
      offsetRayOrigin(from, fromError, dot(fromNormal, dir) >= 0 ? fromNormal : -fromNormal);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
  r.dir_x = dir.x, r.dir_y = dir.y, r.dir_z = dir.z;
  r.tnear = 0;
  r.tfar = INFINITY;
  r.mask = 0xffffffff;
  r.flags = 0;
  r.time = 0;
  rtcOccluded1(rtcScene_, &ctx, &r);
  return r.tfar < 0;
}

namespace {

// The index u picks from a running sum of weights (area lights, then the
// environment): the choice by power of light sampling and of light subpaths.
size_t chooseByCdf(const std::vector<float>& cdf, float u) {
  const size_t i = std::upper_bound(cdf.begin(), cdf.end(), u * cdf.back()) - cdf.begin();
  return std::min(i, cdf.size() - 1);
}

}  // namespace

bool Scene::sampleLight(const Vec3& ref, float uLight, float uSelect, Vec2 u,
                        LightSample& out) const {
  if (lightCdf_.empty()) return false;
  const Light* light = lights_[chooseByCdf(lightCdf_, uLight)];
  out.source = light;
  return light->sampleLi(ref, uSelect, u, out);
}

float Scene::boundingRadius() const {
  return bounds_.valid() ? std::max(1e-3f, 0.5f * length(bounds_.hi - bounds_.lo)) : 1.0f;
}

bool Scene::sampleEmission(float uLight, float uSelect, Vec2 uPos, Vec2 uDir,
                           EmissionSample& out) const {
  if (lightCdf_.empty()) return false;
  const Light* light = lights_[chooseByCdf(lightCdf_, uLight)];
  out.source = light;
  return light->sampleLe(uSelect, uPos, uDir, out);
}

float Scene::lightPdf(const Vec3& ref, const Hit& onLight) const {
  const AreaLight* light = onLight.shape->areaLight.get();
  return light ? light->pdfLi(ref, onLight) : 0;
}

Color Scene::emitted(const Hit& hit, const Vec3& wo) {
  const AreaLight* light = hit.shape->areaLight.get();
  return light ? light->L(hit, wo) : Color(0);
}

}  // namespace kiln
