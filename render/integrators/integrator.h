// The lecture's path-tracing estimators behind one interface. Each returns one
// Monte Carlo sample of the pixel's radiance plus the features of the first
// non-specular hit (albedo, shading normal, distance) for the Film's AOVs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/core/math.h"

namespace kiln {

class PluginNode;
class Sampler;
class Scene;
struct Hit;

struct PathSample {
  Color L{0};
  Color albedo{0};
  Vec3 normal{0};
  float depth = 0;  // path length from the camera to the first non-specular hit; 0 on a miss
};

// Russian roulette, in the two forms the lecture and Mitsuba use.
struct RussianRoulette {
  enum class Mode { Throughput, Threshold } mode = Mode::Throughput;
  int depth = 5;           // Throughput: applies from this many bounces on
  float threshold = 0.1f;  // Threshold: applies when max(weight) < threshold
  // Returns false when the path ends; on survival divides beta by the
  // survival probability, so the estimator stays unbiased.
  bool survive(Color& beta, int bounces, float u) const;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  virtual PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                            uint64_t& rays) const = 0;

  int maxDepth = -1;  // Mitsuba's meaning: 1 = emitters seen directly, -1 = unlimited
  RussianRoulette rr;

 protected:
  bool canBounce(int depth) const { return maxDepth < 0 || depth < maxDepth; }
};

std::vector<std::string> integratorNames();
// `type` may differ from node.type (the command line's --integrator wins); the
// node supplies the parameters. Unknown names and unread parameters throw.
std::unique_ptr<Integrator> createIntegrator(const std::string& type, const PluginNode& node);

// Veach's power heuristic for two strategies with one sample each.
inline float powerHeuristic(float a, float b) {
  if (std::isinf(a)) return 1;
  const float a2 = a * a, b2 = b * b;
  return a2 + b2 > 0 ? a2 / (a2 + b2) : 0;
}

}  // namespace kiln
