#include "render/integrators/integrator.h"

#include <algorithm>

namespace kiln {

bool RussianRoulette::survive(Color& beta, int bounces, float u, float reference) const {
  const float m = maxComponent(beta) / reference;
  float q = 1;
  if (mode == Mode::Throughput) {
    if (bounces < depth) return true;
    // Survivors carry weight 1 at most. Mitsuba's cap of 0.95 would let a
    // weight grow as (albedo / 0.95)^k where the albedo is above 0.95: an
    // estimator of infinite variance whose sample means fall short.
    q = std::min(m, 1.0f);
  } else {
    if (!(m < threshold)) return true;
    q = m / threshold;  // survivors carry weight `threshold`
  }
  if (!(q > 0) || u >= q) return false;
  beta /= q;
  return true;
}

}  // namespace kiln
