#include <csignal>

#include "tools/commands.h"

namespace kiln::cli {

namespace {
std::atomic<bool> gInterrupted{false};

extern "C" void onSignal(int sig) {
  if (gInterrupted.exchange(true)) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}
}  // namespace

const std::atomic<bool>& installInterruptHandler() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  return gInterrupted;
}

}  // namespace kiln::cli
