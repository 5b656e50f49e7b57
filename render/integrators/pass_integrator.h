// Integrators whose samples are whole-image passes: light tracing adds
// radiance to pixels other than the one sampled, so render() gives every
// pixel one camera sample per pass and adds each pass's splats (in tile
// order, so the image does not depend on the threads) to the pixels they
// land on before the Film sees the pass. The Film's statistics are then over
// passes: the variance of the mean is that of the pass estimates.
#pragma once

#include <cstdint>
#include <vector>

#include "render/integrators/integrator.h"

namespace kiln {

// Radiance one sample adds to a pixel other than its own (light tracing).
struct PixelSplat {
  uint32_t pixel;  // row-major index
  Color L;
  Color emission{0};  // the part of L that is PathSample::emission
};

// Where on the film a camera sample lies, for the camera's density.
struct FilmSample {
  int x = 0, y = 0;      // its pixel
  float fx = 0, fy = 0;  // film position in pixels from the top-left corner
};

// An integrator whose samples are whole-image passes.
class PassIntegrator : public Integrator {
 public:
  RenderStats render(const Scene& scene, const Sampler& sampler, Film& film,
                     const RenderOptions& opt) const override;
  // The sample's own radiance and features; radiance for other pixels goes to
  // `splats` (already weighted by the pixel filter).
  virtual PathSample samplePass(const Scene& scene, const Ray& cameraRay, const FilmSample& film,
                                Sampler& sampler, std::vector<PixelSplat>& splats,
                                uint64_t& rays) const = 0;
};

}  // namespace kiln
