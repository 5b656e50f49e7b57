// `kiln bench integrators`: integrators at equal wall time (each given the
// same time limit) on each scene against its reference, alone and through a
// filter; a relMSE-against-seconds plot per scene. Printed, never asserted.
#include <cstdio>
#include <filesystem>
#include <map>

#include "bench/bench.h"
#include "reconstruct/filters/filter_io.h"
#include "render/integrators/renderer.h"
#include "render/samplers/sampler.h"
#include "report/svg_plot.h"

namespace kiln::cli {

namespace {

// A shared scene as the bench renders it: by default 256 pixels wide at the
// scene's aspect, with the box pixel filter and the depth the shared
// references were rendered at (see ../shared/scenes/README.md).
std::unique_ptr<Scene> loadSharedScene(const std::string& scenePath,
                                       const std::vector<std::string>& defines) {
  SceneOverrides ov;
  ov.defines = parseDefines(defines);
  ov.rfilter = "box";
  if (!ov.defines.count("resx") && !ov.defines.count("resy")) {
    auto full = Scene::load(scenePath, ov);
    ov.defines["resx"] = "256";
    ov.defines["resy"] = std::to_string(256 * full->height() / full->width());
  }
  const std::string dir = std::filesystem::path(scenePath).parent_path().filename().string();
  static const std::map<std::string, std::string> referenceDepth = {{"veach-mis", "2"},
                                                                    {"veach-bidir", "6"}};
  const auto depth = referenceDepth.find(dir);
  if (depth != referenceDepth.end()) ov.defines.emplace("max_depth", depth->second);
  return Scene::load(scenePath, ov);
}

// One integrator's curve of relMSE against seconds, alone and filtered.
struct Curves {
  std::vector<double> secs, errs, fsecs, ferrs;
};

Curves measureIntegrator(const BenchIntegratorsArgs& a, const Scene& scene, const RGBImage& ref,
                         const std::string& name) {
  auto integrator = createIntegrator(name, scene.integratorNode());
  auto sampler = createSampler("independent", 1, 1 << 20);
  Curves c;
  for (double limit : a.seconds) {
    Film film(scene.width(), scene.height());
    RenderOptions opt;
    opt.spp = 1 << 20;
    opt.threads = a.threads;
    opt.timeLimit = limit;
    const RenderStats st = renderFilm(scene, *integrator, *sampler, film, opt);
    const double err = relMSE(filmMean(film), ref);
    const FilterResult fr = runFilter(filmToImage(film, {}), a.filter, {}, name + " render");
    const double ferr = relMSE(rgbOf(fr.color), ref);
    std::printf("%-6s %8.1f %8d %10.2f %12.4g %14.4g\n", name.c_str(), limit, st.completedSpp,
                st.seconds, err, ferr);
    std::fflush(stdout);
    c.secs.push_back(st.seconds);
    c.errs.push_back(err);
    c.fsecs.push_back(st.seconds + fr.seconds);
    c.ferrs.push_back(ferr);
  }
  return c;
}

}  // namespace

void runBenchIntegrators(const BenchIntegratorsArgs& a) {
  for (const std::string& scenePath : a.scenes) {
    auto scene = loadSharedScene(scenePath, a.defines);
    const RGBImage ref = benchReference(scenePath, "", a.referenceSpp, *scene, a.threads);
    std::printf("scene %s, %dx%d, filter %s\n", scenePath.c_str(), scene->width(), scene->height(),
                a.filter.c_str());
    std::printf("%-6s %8s %8s %10s %12s %14s\n", "", "limit s", "spp", "seconds", "relMSE",
                ("+" + a.filter + " relMSE").c_str());
    std::vector<std::string> names;
    std::vector<std::vector<double>> xs, ys;
    for (const std::string& name : a.integrators) {
      const Curves c = measureIntegrator(a, *scene, ref, name);
      names.push_back(name);
      xs.push_back(c.secs);
      ys.push_back(c.errs);
      names.push_back(name + " + " + a.filter);
      xs.push_back(c.fsecs);
      ys.push_back(c.ferrs);
    }
    if (!a.svgPrefix.empty()) {
      const std::string dir = std::filesystem::path(scenePath).parent_path().filename().string();
      const std::string svg = a.svgPrefix + "-" + dir + ".svg";
      writeTextFile(svg, logLogCurvesSVG(names, xs, ys, "seconds", "relMSE"));
      std::printf("plot -> %s\n", svg.c_str());
    }
  }
}

}  // namespace kiln::cli
