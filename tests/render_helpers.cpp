#include "tests/render_helpers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <sstream>

namespace kiln::test {

std::unique_ptr<Scene> sceneFromString(const std::string& xml, const SceneOverrides& ov) {
  return Scene::fromString(xml, ".", ov);
}

Film renderScene(const Scene& scene, const std::string& integrator, int spp, int threads,
                 uint64_t seed, const std::string& samplerName) {
  return renderWith(scene, integrator, samplerName, spp, seed, threads);
}

D3 sub(D3 a, D3 b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
double dotd(D3 a, D3 b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
D3 crossd(D3 a, D3 b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
D3 unit(D3 a) {
  const double l = std::sqrt(dotd(a, a));
  return {a[0] / l, a[1] / l, a[2] / l};
}

double lambertIrradiance(D3 x, D3 n, const std::vector<D3>& verts) {
  double sum = 0;
  for (size_t i = 0; i < verts.size(); ++i) {
    const D3 a = unit(sub(verts[i], x)), b = unit(sub(verts[(i + 1) % verts.size()], x));
    const double theta = std::acos(std::clamp(dotd(a, b), -1.0, 1.0));
    sum += theta * dotd(n, unit(crossd(a, b)));
  }
  return 0.5 * std::abs(sum);
}

namespace {
// The closing part of a furnace: the enclosing shape's inward normals, its
// diffuse albedo and uniform emission.
std::string furnaceWalls(double albedo, double emit) {
  std::ostringstream s;
  s << R"(    <boolean name="flip_normals" value="true"/>
    <bsdf type="diffuse"><rgb name="reflectance" value=")"
    << albedo << R"("/></bsdf>
    <emitter type="area"><rgb name="radiance" value=")"
    << emit << R"("/></emitter>
  </shape>
</scene>)";
  return s.str();
}
}  // namespace

std::string insideSphereScene(double albedo, double emit, int size) {
  std::ostringstream s;
  s << R"(<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="100"/>
    <transform name="to_world"><lookat origin="0.3, -0.2, 0.1" target="1, 1, 1"/></transform>
    <film type="hdrfilm"><integer name="width" value=")"
    << size << R"("/><integer name="height" value=")" << size << R"("/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="sphere">
    <point name="center" x="0.1" y="0.2" z="-0.3"/>
    <float name="radius" value="2"/>
)" << furnaceWalls(albedo, emit);
  return s.str();
}

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string emittingSphereAt(double offset, double scale, double Le, int size) {
  auto at = [&](double x, double y, double z) {
    return num(offset + x * scale) + "," + num(offset + y * scale) + "," + num(offset + z * scale);
  };
  return R"(<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="100"/>
<float name="near_clip" value=")" +
         num(1e-3 * scale) + R"("/><float name="far_clip" value=")" + num(1e3 * scale) + R"("/>
<transform name="to_world"><lookat origin=")" +
         at(0.3, -0.2, 0.1) + R"(" target=")" + at(1, 1, 1) + R"("/></transform>
<film type="hdrfilm"><integer name="width" value=")" +
         std::to_string(size) + R"("/><integer name="height" value=")" + std::to_string(size) +
         R"("/>
<rfilter type="box"/></film></sensor>
<shape type="sphere"><point name="center" x=")" +
         num(offset) + R"(" y=")" + num(offset) + R"(" z=")" + num(offset) +
         R"("/><float name="radius" value=")" + num(2 * scale) + R"("/>
<boolean name="flip_normals" value="true"/>
<bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
<emitter type="area"><rgb name="radiance" value=")" +
         num(Le) + R"("/></emitter></shape></scene>)";
}

std::string furnaceScene(double albedo, double emit, int maxDepth,
                         const std::string& integratorExtra) {
  std::ostringstream s;
  s << R"(<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value=")"
    << maxDepth << R"("/>)" << integratorExtra << R"(</integrator>
  <sensor type="perspective">
    <float name="fov" value="90"/>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="cube">
    <transform name="to_world"><scale value="2"/><rotate x="1" y="1" z="0" angle="30"/></transform>
)" << furnaceWalls(albedo, emit);
  return s.str();
}

double referenceBlockVariance(const RGBImage& full, int f, int x, int y, int c) {
  double d2 = 0;
  int nd = 0;
  for (int j = 0; j < f; ++j)
    for (int i = 0; i + 1 < f; ++i) {
      const double d = full.at(x * f + i + 1, y * f + j, c) - full.at(x * f + i, y * f + j, c);
      d2 += d * d;
      ++nd;
    }
  return 0.5 * d2 / nd / (f * f);
}

bool brightPixel(const RGBImage& full, int x, int y, double threshold) {
  return 0.2126 * full.at(x, y, 0) + 0.7152 * full.at(x, y, 1) + 0.0722 * full.at(x, y, 2) >
         threshold;
}

std::vector<unsigned char> maskBlocksNear(const RGBImage& full, int f, int ring,
                                          const std::function<bool(int, int, int, int)>& hit) {
  const int w = full.width / f;
  std::vector<unsigned char> mask(size_t(w) * size_t(full.height / f), 1);
  for (int y = 0; y < full.height; ++y)
    for (int x = 0; x < full.width; ++x) {
      bool found = false;
      for (int dy = -ring; dy <= ring && !found; ++dy)
        for (int dx = -ring; dx <= ring && !found; ++dx) {
          const int u = x + dx, v = y + dy;
          found = u >= 0 && v >= 0 && u < full.width && v < full.height && hit(x, y, u, v);
        }
      if (found) mask[size_t(y / f) * w + size_t(x / f)] = 0;
    }
  return mask;
}

std::string integratorParamName(const testing::TestParamInfo<std::string>& info) {
  std::string n = info.param;
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

std::string sharedPath(const std::string& rel) {
  return std::string(KILN_SHARED_DIR) + "/" + rel;
}

RGBImage constantImage(int w, int h, float v) {
  RGBImage img;
  img.width = w;
  img.height = h;
  img.rgb.assign(size_t(w) * h * 3, v);
  return img;
}

std::string sharedMissing(const std::string& path) {
  return path +
         " is missing: the tests read the shared scenes and references from ../shared "
         "beside the checkout; put that folder (or a link to it) there";
}

std::string polygonLightScene(const std::string& head) {
  return R"(<scene version="3.0.0">
)" + head +
         R"(
  <shape type="rectangle">
    <transform name="to_world"><scale x="10" y="10"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world">
      <scale x="0.8" y="0.5"/><rotate x="1" angle="180"/><translate x="0.3" z="1"/>
    </transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter>
  </shape>
</scene>)";
}

std::vector<D3> polygonLightCorners() {
  return {{-0.5, -0.5, 1}, {1.1, -0.5, 1}, {1.1, 0.5, 1}, {-0.5, 0.5, 1}};
}

}  // namespace kiln::test
