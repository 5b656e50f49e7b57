// What a render is asked to do and what it reports, for every integrator's
// render loop.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

namespace kiln {

class Film;

// Integrators' render loops run over tiles of this many pixels square.
constexpr int kTileSize = 16;

// Each pixel's sample indices continue from Film::taken, so rendering into a
// film that already holds samples (another pass, a resumed or accumulated
// render) extends the same sequence as one longer render would.
struct RenderOptions {
  int spp = 16;  // samples per pixel, unless samplesPerPixel is given
  // Per pixel (row-major, width x height): how many samples this call adds.
  const std::vector<uint32_t>* samplesPerPixel = nullptr;
  int threads = 0;       // 0: all cores
  double timeLimit = 0;  // seconds; 0: none
  bool progress = false;
  const std::atomic<bool>* cancel = nullptr;  // set to stop early
  // Called between waves, when no sample is in flight and the film is whole,
  // once `checkpointEvery` seconds have passed since the last call; waves are
  // then kept short enough (by their measured pace) to end that often.
  double checkpointEvery = 0;
  std::function<void(const Film&)> checkpoint;
};

struct RenderStats {
  double seconds = 0;
  uint64_t samples = 0;
  uint64_t rays = 0;
  uint64_t rejected = 0;    // samples dropped: NaN/Inf, or beyond the film's range
  uint64_t outOfRange = 0;  // of those, finite values beyond kFilmValueLimit
  int completedSpp = 0;   // samples every pixel received (of those asked for it)
  bool stoppedEarly = false;
  // Metropolis only: the normalisation b (the image's mean luminance) that
  // scaled the passes, averaged over them, and its final estimate from the
  // bootstrap and every large step, with that estimate's standard error.
  double mltPassNormalisation = 0, mltNormalisation = 0, mltNormalisationError = 0;
  // The relative-error pilot's spp (0: none ran, or it was too short to use).
  int mltPilotSpp = 0;
};

// True once the render must stop (cancelled, or past its time limit);
// `stop` makes every thread see it at once.
bool stopRequested(const RenderOptions& opt, double elapsed, std::atomic<bool>& stop);

}  // namespace kiln
