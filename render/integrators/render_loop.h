// What every integrator's render loop shares: its clock and stop flag (a
// cancel or the time limit), its thread arena, its ray count and progress,
// the tiles it renders, the checkpoints it owes and the stats it reports.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "render/core/progress.h"
#include "render/integrators/render_options.h"
#include "render/samplers/sampler.h"

namespace kiln {

// One pixel tile: pixels [x0, x1) x [y0, y1); `index` counts tiles row by row.
struct Tile {
  int index, x0, y0, x1, y1;
  uint64_t pixels() const { return uint64_t(x1 - x0) * uint64_t(y1 - y0); }
};

class RenderLoop {
 public:
  RenderLoop(const RenderOptions& opt, const Film& film);
  // The progress bar, over `work` units (samples, or mutations).
  void startProgress(uint64_t work) {
    progress_ = std::make_unique<Progress>("render", work, opt_.progress);
  }
  void advance(uint64_t units) { progress_->advance(units); }

  double elapsed() const;
  // True once the render must stop; every thread sees it at once.
  bool shouldStop() { return stopRequested(opt_, elapsed(), stop_); }
  bool stopped() const { return stop_.load(); }
  // True, and the render marked as stopped early, when a unit of work
  // estimated at `seconds` would not finish inside the time limit. The
  // first unit always starts (`started` false).
  bool wouldOverrun(double seconds, bool started);
  // Calls the checkpoint once `checkpointEvery` seconds have passed since
  // the last, while `more` work follows; the film is whole between units.
  void checkpointIfDue(const Film& film, bool more);
  bool checkpoints() const { return opt_.checkpointEvery > 0 && bool(opt_.checkpoint); }

  int tilesX() const { return tilesX_; }
  int tileCount() const { return tilesX_ * tilesY_; }
  // body(tile, sampler, rays) on every tile, in parallel in the arena, each
  // tile with its own clone of `sampler`; stops between tiles once asked to.
  template <class Body>
  void forEachTile(const Sampler& sampler, Body&& body) {
    arena_.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, tileCount(), 1),
          [&](const tbb::blocked_range<int>& r) {
            std::unique_ptr<Sampler> smp = sampler.clone();
            for (int t = r.begin(); t != r.end(); ++t) {
              if (shouldStop()) return;
              uint64_t localRays = 0;
              body(tile(t), *smp, localRays);
              rays += localRays;
            }
          },
          tbb::simple_partitioner());
    });
  }
  tbb::task_arena& arena() { return arena_; }

  // The stats of a render that took `samples`, every pixel `completed` of
  // the `asked` per pixel.
  RenderStats finish(const Film& film, uint64_t samples, int completed, int asked);

  std::atomic<uint64_t> rays{0};
  RenderStats stats;

 private:
  Tile tile(int t) const;

  const RenderOptions& opt_;
  const std::chrono::steady_clock::time_point start_;
  const int width_, height_, tilesX_, tilesY_;
  const uint64_t rejectedBefore_, outOfRangeBefore_;
  std::atomic<bool> stop_{false};
  tbb::task_arena arena_;
  std::unique_ptr<Progress> progress_;
  double lastCheckpoint_ = 0;
};

}  // namespace kiln
