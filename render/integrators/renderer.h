// Rendering a film: whatever the integrator, one call (its own render loop
// does the work; see integrator.h).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "render/film/film.h"
#include "render/integrators/integrator.h"
#include "render/samplers/sampler.h"
#include "render/scene/scene.h"

namespace kiln {

RenderStats renderFilm(const Scene& scene, const Integrator& integrator, const Sampler& sampler,
                       Film& film, const RenderOptions& options);

// The common case: `spp` samples per pixel with the named integrator (taking
// the scene's integrator parameters) and sampler, no progress, no time limit.
Film renderWith(const Scene& scene, const std::string& integrator, const std::string& sampler,
                int spp, uint64_t seed, int threads = 0);
// The same with an integrator already made (e.g. one holding a cache).
Film renderWith(const Scene& scene, const Integrator& integrator, const std::string& sampler,
                int spp, uint64_t seed, int threads = 0);

}  // namespace kiln
