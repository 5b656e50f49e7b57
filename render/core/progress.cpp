#include "render/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace kiln {

bool Progress::stderrIsTerminal() {
  return isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, uint64_t total, bool enabled)
    : label_(std::move(label)), total_(total ? total : 1), enabled_(enabled) {
  start_ = lastDraw_ = std::chrono::steady_clock::now();
}

Progress::~Progress() {
  finish();
}

void Progress::advance(uint64_t amount) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mu_);
  done_ += amount;
  draw(false);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  std::lock_guard<std::mutex> lock(mu_);
  draw(true);
  std::fputc('\n', stderr);
  finished_ = true;
}

void Progress::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - lastDraw_ < std::chrono::milliseconds(100)) return;
  lastDraw_ = now;
  const double f = std::min(1.0, double(done_) / double(total_));
  const double secs = std::chrono::duration<double>(now - start_).count();
  const int width = 30, filled = int(f * width);
  std::string bar(size_t(filled), '#');
  bar.resize(size_t(width), '.');
  const double eta = f > 0 ? secs * (1 - f) / f : 0;
  std::fprintf(stderr, "\r%s [%s] %5.1f%%  %.1fs elapsed, %.1fs left ", label_.c_str(), bar.c_str(),
               100 * f, secs, eta);
  std::fflush(stderr);
}

}  // namespace kiln
