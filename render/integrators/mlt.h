// Metropolis light transport in primary sample space, over the bdpt
// estimator: a state is the vector of uniform numbers one bdpt sample
// consumes, kept as three streams (camera subpath, light subpath,
// connections; pbrt-v3 sec. 16.4.3) so a mutation that changes one subpath's
// length leaves the others' numbers where they were. Its target is the
// luminance of everything the sample adds to the image (its own pixel and its
// light-tracing splats). Mutations are large steps (a fresh vector, with
// probability `large_step`) or small ones (every number moved by a normal of
// width `sigma`, wrapped, evaluated lazily as pbrt-v3's MLTSampler does); the
// current state and the proposal are splatted with the expected-value weights
// 1 - a and a. The normalisation b (the image's mean luminance) comes from
// `bootstrap` independent samples, which also choose the chains' starting
// states in proportion to their luminance.
//
// Two estimators:
// - pssmlt (Kelemen et al. 2002): a state is one whole bdpt sample, every
//   strategy of every path length.
// - mmlt (multiplexed MLT, Hachisuka et al. 2014, sec. 4): each chain keeps
//   one path length k (k segments, k + 1 strategies) chosen at its start in
//   proportion to the bootstrap's luminance at that length; a state's first
//   number picks one strategy (s, t) uniformly, and the state's value is that
//   strategy's MIS-weighted contribution times k + 1. A mutation evaluates
//   one connection instead of all of them, and the chain stays where that
//   strategy does well. It needs a finite max_depth.
//
// The Film: a pass is W x H mutations spread over `chains` chains. The chains
// are split into two disjoint halves, and each pass adds two samples to every
// pixel, one per half's normalised image, so the half buffers are independent
// estimates. The variance of the mean is computed over passes that are not
// independent (the chains continue, and all share b), so it understates the
// error; the halves' difference does not (see docs/integrators.md).
#pragma once

#include "render/integrators/bdpt.h"
#include "render/integrators/renderer.h"

namespace kiln {

class MetropolisIntegrator final : public Integrator {
 public:
  enum class Kind { PrimarySample, Multiplexed };
  explicit MetropolisIntegrator(Kind k) : kind(k) {}
  std::string name() const override { return kind == Kind::PrimarySample ? "pssmlt" : "mmlt"; }
  // Adds passes (two film samples each) to `film`; opt.spp film samples per
  // pixel, rounded up to even. `sampler`'s kind and seed draw the
  // bootstrap's samples, where the chains start; the mutations are the
  // chains' own random walk whatever it is.
  RenderStats render(const Scene& scene, const Sampler& sampler, Film& film,
                     const RenderOptions& opt) const override;
  // The normalisation: the mean luminance of `count` independent samples
  // placed uniformly on the film (for mmlt, count / max_depth per path
  // length, summed over lengths), and its standard error.
  double bootstrap(const Scene& scene, uint64_t seed, int count, double* stdError = nullptr,
                   int threads = 0, const std::string& sampler = "independent") const;

  // With pilot > 0 (by default 16), the chains' target is not a path's
  // luminance L but L w(pixel), w = 1 / sqrt(I^2 + 0.01) from a bdpt pilot of
  // `pilot` spp (I its luminance over 5 x 5 pixels): samples go where they
  // lower relMSE (whose terms are (x - r)^2 / (r^2 + 0.01)), not where the
  // image is bright; splats carry L b / (L w), so the image is unchanged in
  // expectation (Hoberock and Hart 2010). b is then E[L w], not the image's
  // mean luminance.
  int pilotSpp = 16;
  Kind kind;
  int bootstrapSamples = 0;  // 0: one per pixel, at least kMinBootstrapPerLength a length
  // A length the bootstrap saw no light at gets no chain, and its light is
  // lost: a small image's one sample per pixel is too few a length
  // (docs/integrators.md).
  static constexpr uint64_t kMinBootstrapPerLength = 1000;
  int chains = 64;
  float largeStep = 0.3f, sigma = 0.01f;
};

// Reads bootstrap, chains, large_step, sigma and pilot from the node.
std::unique_ptr<Integrator> createMetropolisIntegrator(MetropolisIntegrator::Kind kind,
                                                       const PluginNode& node);

}  // namespace kiln
