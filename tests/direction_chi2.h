// Pearson's chi-squared goodness-of-fit test for a sampler of directions: the
// sphere is binned in (cos theta, phi), equal solid angle per bin, and each
// bin's expected count is the numerically integrated density over the bin.
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include "render/core/math.h"
#include "tests/stats.h"

namespace kiln::test {

struct DirectionChi2 {
  int zBins = 20, phiBins = 40, subdiv = 24;
  double zMin = -1;  // 0 for hemisphere samplers

  int bin(const Vec3& d) const {
    const double z = std::clamp(double(d.z), zMin, 1.0);
    int iz = int((z - zMin) / (1 - zMin) * zBins);
    double phi = std::atan2(d.y, d.x);
    if (phi < 0) phi += 2 * M_PI;
    int ip = int(phi / (2 * M_PI) * phiBins);
    iz = std::min(iz, zBins - 1);
    ip = std::min(ip, phiBins - 1);
    return iz * phiBins + ip;
  }

  // sample(i) returns false when no direction was produced (it counts as a
  // sample that fell outside every bin, as the density integrates to < 1).
  double pValue(size_t n, const std::function<bool(size_t, Vec3&)>& sample,
                const std::function<double(const Vec3&)>& pdf, int* dof = nullptr) const {
    std::vector<double> obs(size_t(zBins * phiBins) + 1, 0), exp(obs.size(), 0);
    for (size_t i = 0; i < n; ++i) {
      Vec3 d;
      if (!sample(i, d)) {
        obs.back() += 1;
        continue;
      }
      obs[size_t(bin(d))] += 1;
    }
    // Midpoint rule per bin; bins the density's support only partly covers
    // (where it jumps) are integrated again on a grid 8x finer, so the
    // quadrature error stays far below the counting noise.
    auto integrateBin = [&](int iz, int ip, int sub) {
      const double dz = (1 - zMin) / zBins / sub, dphi = 2 * M_PI / phiBins / sub;
      double s = 0;
      bool zero = false, nonzero = false;
      for (int a = 0; a < sub; ++a)
        for (int b = 0; b < sub; ++b) {
          const double z = zMin + (iz * sub + a + 0.5) * dz;
          const double phi = (ip * sub + b + 0.5) * dphi;
          const double r = std::sqrt(std::max(0.0, 1 - z * z));
          const double v = pdf(Vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)));
          (v > 0 ? nonzero : zero) = true;
          s += v;
        }
      return std::make_pair(s * dz * dphi, zero && nonzero);
    };
    double total = 0;
    for (int iz = 0; iz < zBins; ++iz)
      for (int ip = 0; ip < phiBins; ++ip) {
        auto [mass, partial] = integrateBin(iz, ip, subdiv);
        if (partial) mass = integrateBin(iz, ip, subdiv * 8).first;
        exp[size_t(iz * phiBins + ip)] = mass * double(n);
        total += mass;
      }
    exp.back() = std::max(0.0, 1 - total) * double(n);
    return chiSquaredTest(obs, exp, dof);
  }
};

}  // namespace kiln::test
