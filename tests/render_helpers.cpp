#include "render_helpers.h"

#include <sstream>

#include "sampler.h"

namespace kiln::test {

std::unique_ptr<Scene> sceneFromString(const std::string& xml, const SceneOverrides& ov) {
  return Scene::fromString(xml, ".", ov);
}

Film renderScene(const Scene& scene, const std::string& integrator, int spp, int threads,
                 uint64_t seed, const std::string& samplerName) {
  auto it = createIntegrator(integrator, scene.integratorNode());
  auto sampler = createSampler(samplerName, seed, spp);
  Film film(scene.width(), scene.height());
  RenderOptions opt;
  opt.spp = spp;
  opt.threads = threads;
  renderFilm(scene, *it, *sampler, film, opt);
  return film;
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
    <boolean name="flip_normals" value="true"/>
    <bsdf type="diffuse"><rgb name="reflectance" value=")"
    << albedo << R"("/></bsdf>
    <emitter type="area"><rgb name="radiance" value=")"
    << emit << R"("/></emitter>
  </shape>
</scene>)";
  return s.str();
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

}  // namespace kiln::test
