#include "render/integrators/renderer.h"

namespace kiln {

RenderStats renderFilm(const Scene& scene, const Integrator& integrator, const Sampler& sampler,
                       Film& film, const RenderOptions& opt) {
  return integrator.render(scene, sampler, film, opt);
}

Film renderWith(const Scene& scene, const std::string& integrator, const std::string& sampler,
                int spp, uint64_t seed, int threads) {
  return renderWith(scene, *createIntegrator(integrator, scene.integratorNode()), sampler, spp,
                    seed, threads);
}

Film renderWith(const Scene& scene, const Integrator& integrator, const std::string& sampler,
                int spp, uint64_t seed, int threads) {
  auto smp = createSampler(sampler, seed, spp);
  Film film(scene.width(), scene.height());
  RenderOptions opt;
  opt.spp = spp;
  opt.threads = threads;
  renderFilm(scene, integrator, *smp, film, opt);
  return film;
}

}  // namespace kiln
