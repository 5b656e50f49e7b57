// A progress bar on stderr when it is a terminal; silent in a pipe or file.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace kiln {

class Progress {
 public:
  Progress(std::string label, uint64_t total, bool enabled);
  ~Progress();
  void advance(uint64_t amount);  // thread-safe
  void finish();
  static bool stderrIsTerminal();

 private:
  void draw(bool force);
  std::string label_;
  uint64_t total_, done_ = 0;
  bool enabled_, finished_ = false;
  std::mutex mu_;
  std::chrono::steady_clock::time_point start_, lastDraw_;
};

}  // namespace kiln
