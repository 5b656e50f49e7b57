#include "render/core/spectrum.h"

#include <array>

#include "kiln_cie_tables.h"

namespace kiln {

namespace {

constexpr double kMin = 360, kMax = 830;
constexpr int kSteps = 1000;  // Mitsuba's rule: kSteps points spanning [kMin, kMax]

// A 5 nm table starting at `first` nm, linearly interpolated; 0 outside it.
template <size_t N>
double lookup(const double (&table)[N], double first, double w) {
  const double x = (w - first) / 5;
  if (!(x >= 0) || x > double(N - 1)) return 0;
  const size_t i = std::min(size_t(x), N - 2);
  const double f = x - double(i);
  return table[i] * (1 - f) + table[i + 1] * f;
}

double wavelengthAt(int i) {
  return kMin + (double(i) / (kSteps - 1)) * (kMax - kMin);
}

// The normalisations: 1 / (the rule's integral of y-bar), and D65's scale
// that makes the rule's integral of y-bar x D65 equal that of y-bar.
struct Normalisation {
  double y = 0, d65 = 0;
  Normalisation() {
    double sumY = 0, sumYD = 0;
    for (int i = 0; i < kSteps; ++i) {
      const double w = wavelengthAt(i), yb = lookup(cie::kY, kMin, w);
      sumY += yb;
      sumYD += yb * lookup(cie::kD65, 300, w);
    }
    y = double(kSteps) / (sumY * (kMax - kMin));
    d65 = sumY / sumYD;
  }
};

const Normalisation& normalisation() {
  static const Normalisation n;
  return n;
}

}  // namespace

Color xyzToLinearSRGB(const Vec3& c) {
  return Color(3.240479f * c.x - 1.537150f * c.y - 0.498535f * c.z,
               -0.969256f * c.x + 1.875991f * c.y + 0.041556f * c.z,
               0.055648f * c.x - 0.204043f * c.y + 1.057311f * c.z);
}

Color spectrumToRGB(const std::vector<double>& wl, const std::vector<double>& v, SpectrumUse use) {
  const Normalisation& n = normalisation();
  std::array<double, 3> xyz{0, 0, 0};
  size_t k = 0;
  for (int i = 0; i < kSteps; ++i) {
    const double w = wavelengthAt(i);
    if (w < wl.front() || w > wl.back()) continue;
    while (k + 2 < wl.size() && wl[k + 1] <= w) ++k;
    const double t = (w - wl[k]) / (wl[k + 1] - wl[k]);
    double value = v[k] * (1 - t) + v[k + 1] * t;
    if (use == SpectrumUse::Surface) value *= lookup(cie::kD65, 300, w) * n.d65;
    xyz[0] += lookup(cie::kX, kMin, w) * value;
    xyz[1] += lookup(cie::kY, kMin, w) * value;
    xyz[2] += lookup(cie::kZ, kMin, w) * value;
  }
  const double scale = (kMax - kMin) / kSteps * n.y;
  return xyzToLinearSRGB(Vec3(float(xyz[0] * scale), float(xyz[1] * scale), float(xyz[2] * scale)));
}

}  // namespace kiln
