#include "render/integrators/render_loop.h"

#include <algorithm>

#include "render/film/film.h"

namespace kiln {

bool stopRequested(const RenderOptions& opt, double elapsed, std::atomic<bool>& stop) {
  if (stop.load(std::memory_order_relaxed)) return true;
  if ((opt.cancel && opt.cancel->load()) || (opt.timeLimit > 0 && elapsed > opt.timeLimit)) {
    stop = true;
    return true;
  }
  return false;
}

RenderLoop::RenderLoop(const RenderOptions& opt, const Film& film)
    : opt_(opt),
      start_(std::chrono::steady_clock::now()),
      width_(film.width()),
      height_(film.height()),
      tilesX_((film.width() + kTileSize - 1) / kTileSize),
      tilesY_((film.height() + kTileSize - 1) / kTileSize),
      rejectedBefore_(film.rejectedSamples()),
      outOfRangeBefore_(film.outOfRangeSamples()),
      arena_(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic) {}

double RenderLoop::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool RenderLoop::wouldOverrun(double seconds, bool started) {
  if (!(opt_.timeLimit > 0 && started && elapsed() + seconds > opt_.timeLimit)) return false;
  stats.stoppedEarly = true;
  return true;
}

void RenderLoop::checkpointIfDue(const Film& film, bool more) {
  if (!checkpoints() || stopped() || !more || elapsed() - lastCheckpoint_ < opt_.checkpointEvery)
    return;
  opt_.checkpoint(film);
  lastCheckpoint_ = elapsed();
}

Tile RenderLoop::tile(int t) const {
  const int tx = t % tilesX_, ty = t / tilesX_;
  return {t, tx * kTileSize, ty * kTileSize, std::min(width_, (tx + 1) * kTileSize),
          std::min(height_, (ty + 1) * kTileSize)};
}

RenderStats RenderLoop::finish(const Film& film, uint64_t samples, int completed, int asked) {
  if (progress_) progress_->finish();
  stats.seconds = elapsed();
  stats.rays = rays;
  stats.samples = samples;
  stats.completedSpp = completed;
  stats.stoppedEarly = stats.stoppedEarly || completed < asked;
  stats.rejected = film.rejectedSamples() - rejectedBefore_;
  stats.outOfRange = film.outOfRangeSamples() - outOfRangeBefore_;
  return stats;
}

}  // namespace kiln
