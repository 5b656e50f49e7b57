// The integrators' interface. A sample is the pixel's radiance plus the
// features of the first non-specular hit (albedo, shading normal, distance)
// for the Film's AOVs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/core/math.h"
#include "render/core/plugin_table.h"
#include "render/integrators/render_options.h"

namespace kiln {

class PluginNode;
class Sampler;
class Scene;
class Film;
struct Hit;

struct PathSample {
  Color L{0};
  Color albedo{0};
  Vec3 normal{0};
  float depth = 0;  // path length from the camera to the first non-specular hit; 0 on a miss
  // The part of L that came from emitters (and the environment) seen
  // directly or through (near-)specular vertices only: the lights and
  // their mirror images, which filters must not blur.
  Color emission{0};
};

// Russian roulette, in the two forms the lecture and Mitsuba use.
struct RussianRoulette {
  enum class Mode { Throughput, Threshold } mode = Mode::Throughput;
  int depth = 5;           // Throughput: applies from this many bounces on
  float threshold = 0.1f;  // Threshold: applies when max(weight) < threshold
  // Returns false when the path ends; on survival divides beta by the
  // survival probability, so the estimator stays unbiased. The weight judged
  // is beta / `reference` (a subpath's starting throughput, where it is not 1).
  bool survive(Color& beta, int bounces, float u, float reference = 1) const;
};

// Every integrator renders a whole film through render(); the three ways
// they do it are the three classes below (pbrt-v4's Integrator::Render and
// ImageTileIntegrator are the model): RayIntegrator estimates radiance along
// one camera ray at a time, PassIntegrator (pass_integrator.h) renders
// whole-image passes whose samples splat onto other pixels, and Metropolis
// (mlt.h) runs Markov chains over the film.
class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  // Adds opt.spp samples per pixel (or opt.samplesPerPixel's) to `film`.
  virtual RenderStats render(const Scene& scene, const Sampler& sampler, Film& film,
                             const RenderOptions& opt) const = 0;
  // True when render() finishes a retiring film's tiles one at a time
  // (Film::retireBlock). Another integrator given a retiring film would
  // bring every block to life and retire none, the exact film's memory
  // through a pool to no purpose: it gets the exact film.
  virtual bool retiresTiles() const { return false; }

  int maxDepth = -1;  // Mitsuba's meaning: 1 = emitters seen directly, -1 = unlimited
  RussianRoulette rr;

 protected:
  bool canBounce(int depth) const { return maxDepth < 0 || depth < maxDepth; }
};

// An integrator whose samples are independent estimates of the radiance
// along a camera ray. Its render() runs 16 x 16 tiles in parallel (TBB), in
// waves of 1, 1, 2, 4, ... samples per pixel so an early stop (time limit,
// Ctrl-C) keeps a usable image; each pixel's samples are taken in index
// order by one thread, so the Film is bitwise identical for any thread
// count.
class RayIntegrator : public Integrator {
 public:
  RenderStats render(const Scene& scene, const Sampler& sampler, Film& film,
                     const RenderOptions& opt) const override;
  bool retiresTiles() const override { return true; }
  virtual PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                            uint64_t& rays) const = 0;
  // False for the estimators that find light only by hitting emitters:
  // render() refuses scenes with point, spot or directional lights.
  virtual bool findsDeltaLights() const { return true; }
};

// The integrator table (integrators/registry.cpp).
using IntegratorFactory = std::unique_ptr<Integrator> (*)(const PluginNode& node);
const PluginTable<IntegratorFactory>& integratorTable();
std::vector<std::string> integratorNames();
// `type` may differ from node.type (the command line's --integrator wins); the
// node supplies the parameters. Unknown names and unread parameters throw.
std::unique_ptr<Integrator> createIntegrator(const std::string& type, const PluginNode& node);
// max_depth, rr_depth, rr_mode and rr_threshold, which every integrator takes.
void readSharedIntegratorParameters(Integrator& it, const PluginNode& node);

// Veach's power heuristic for two strategies with one sample each.
inline float powerHeuristic(float a, float b) {
  if (std::isinf(a)) return 1;
  const float a2 = a * a, b2 = b * b;
  return a2 + b2 > 0 ? a2 / (a2 + b2) : 0;
}

}  // namespace kiln
