#include "render/integrators/integrator.h"

#include <algorithm>

namespace kiln {

bool RussianRoulette::survive(Color& beta, int bounces, float u) const {
  const float m = maxComponent(beta);
  float q = 1;
  if (mode == Mode::Throughput) {
    if (bounces < depth) return true;
    q = std::min(m, 0.95f);
  } else {
    if (!(m < threshold)) return true;
    q = m / threshold;  // survivors carry weight `threshold`
  }
  if (!(q > 0) || u >= q) return false;
  beta /= q;
  return true;
}

}  // namespace kiln
