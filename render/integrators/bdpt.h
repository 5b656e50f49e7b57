// Veach's bidirectional path tracer (Veach 1997, ch. 10; Veach & Guibas 1995):
// per pixel sample one camera subpath and one light subpath, every connection
// strategy (s, t) between them -- the camera path hitting a light (s = 0), next
// event estimation (s = 1), inner connections, and light tracing onto the film
// (t = 1) -- each weighted by the power heuristic over all strategies that
// could have made the same path. The weights are computed from ratios of the
// vertices' forward and reverse densities in double (pbrt-v3 sec. 16.3.4's
// scheme), so long paths do not overflow, and delta lobes are skipped as
// connection points.
//
// Light tracing adds radiance to pixels other than the one sampled, so a
// sample is a whole-image pass (pass_integrator.h).
//
// Lights: area lights (meshes, spheres) and the environment, whose light
// subpaths start on a disk of the scene's bounding sphere facing a direction
// drawn from its importance sampling (pbrt-v3 sec. 16.1.5); the pinhole
// never connects straight to it (t = 1, s = 1), the camera subpath's escape
// (s = 0) and next event estimation (s = 1) do.
#pragma once

#include <vector>

#include "render/film/rfilter.h"
#include "render/integrators/pass_integrator.h"

namespace kiln {

class BSDF;
class PerspectiveCamera;
class Shape;
struct Hit;

// Where a bdpt sample draws its numbers: the camera subpath (after the
// camera ray), the light subpath and the connections. Kiln's own bdpt passes
// one sampler for all three; Metropolis gives each its own stream, so that a
// mutation which changes one subpath's length does not shift the numbers the
// others read (pbrt-v3 sec. 16.4.3).
struct SampleStreams {
  Sampler& camera;
  Sampler& light;
  Sampler& connect;
};

class BidirectionalIntegrator final : public PassIntegrator {
 public:
  // Subpaths never grow past this many vertices, whatever max_depth says
  // (Russian roulette ends them long before); the MIS weights keep their
  // densities on the stack for paths of up to twice this.
  static constexpr size_t kMaxVertices = 256;
  std::string name() const override { return "bdpt"; }
  PathSample samplePass(const Scene& scene, const Ray& cameraRay, const FilmSample& film,
                        Sampler& sampler, std::vector<PixelSplat>& splats,
                        uint64_t& rays) const override;
  // The same with the pixel filter and streams given: Metropolis places
  // samples on the film uniformly, as a box filter does, whatever the
  // scene's filter.
  PathSample sampleWithFilter(const Scene& scene, const Ray& cameraRay, const FilmSample& film,
                              const PixelFilter& filter, const SampleStreams& streams,
                              std::vector<PixelSplat>& splats, uint64_t& rays) const;
  // One strategy alone, for multiplexed MLT (Hachisuka et al. 2014): a camera
  // subpath of exactly t vertices and a light subpath of s (next event
  // estimation when s = 1 and t >= 2), joined, MIS-weighted over every
  // strategy of their path length. Returns the radiance for the camera
  // sample's own pixel (L, and its emission part); light tracing (t = 1)
  // adds to `splats`. Zero when a subpath ends early. Russian roulette is
  // off: the path length is fixed.
  PathSample sampleStrategy(const Scene& scene, const Ray& cameraRay, const FilmSample& film,
                            const PixelFilter& filter, int s, int t, const SampleStreams& streams,
                            std::vector<PixelSplat>& splats, uint64_t& rays) const;
};

// For the test of the MIS weights: the power-heuristic weight of every
// strategy s = 0 .. n-1 (t = n - s) for one full path x_0 (on a light) ..
// x_{n-1} (the camera), computed from the path's geometry alone.
struct PathVertexInput {
  Vec3 p, ng, ns;
  const BSDF* bsdf = nullptr;    // null for the light and camera vertices
  const Shape* light = nullptr;  // the emitter x_0 lies on
  bool delta = false;            // the path scatters through a delta lobe here
};
std::vector<double> misWeightsOfPath(const Scene& scene, const std::vector<PathVertexInput>& path,
                                     const FilmSample& film);
// The weight BidirectionalIntegrator gives strategy s of the same path, from
// subpaths built as its random walks build them.
double misWeightAsIntegrated(const Scene& scene, const std::vector<PathVertexInput>& path, int s,
                             const FilmSample& film);

}  // namespace kiln
