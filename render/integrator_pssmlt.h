// Primary-sample-space Metropolis light transport (Kelemen et al. 2002) over
// the bdpt estimator: a state is the vector of uniform numbers one bdpt sample
// consumes (its first two place it on the film, uniformly); its target is the
// luminance of everything that sample adds to the image (its own pixel and its
// light-tracing splats). Mutations are large steps (a fresh vector, with
// probability `large_step`) or small ones (every number moved by a normal of
// width `sigma`, wrapped, evaluated lazily as pbrt-v3's MLTSampler does); each
// proposal and the current state are splatted with the expected-value weights
// (1 - a) and a. The normalisation b (the image's mean luminance) comes from
// `bootstrap` independent bdpt samples, which also choose the chains' starting
// states in proportion to their luminance.
//
// The Film: a pass is W x H mutations spread over `chains` chains. The chains
// are split into two disjoint halves, and each pass adds two samples to every
// pixel, one per half's normalised image, so the half buffers are independent
// estimates. The variance of the mean is computed over passes that are not
// independent (the chains continue, and all share b), so it understates the
// error; the halves' difference does not (see README).
#pragma once

#include "integrator_bdpt.h"
#include "renderer.h"

namespace kiln {

class PssmltIntegrator final : public Integrator {
 public:
  std::string name() const override { return "pssmlt"; }
  // Throws: pssmlt renders the whole film (renderFilm calls render).
  PathSample sample(const Scene& scene, const Ray& cameraRay, Sampler& sampler,
                    uint64_t& rays) const override;
  // Adds passes (two film samples each) to `film`; opt.spp film samples per
  // pixel, rounded up to even.
  RenderStats render(const Scene& scene, uint64_t seed, Film& film, const RenderOptions& opt) const;
  // The normalisation: the mean luminance of `count` independent bdpt
  // samples placed uniformly on the film, and its standard error.
  double bootstrap(const Scene& scene, uint64_t seed, int count, double* stdError = nullptr,
                   int threads = 0) const;

  int bootstrapSamples = 0;  // 0: one per pixel
  int chains = 64;
  float largeStep = 0.3f, sigma = 0.01f;
};

}  // namespace kiln
