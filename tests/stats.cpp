#include "tests/stats.h"

#include <algorithm>
#include <cmath>

namespace kiln::test {

double normalCritical(double alpha) {
  // Solve erfc(z / sqrt 2) = alpha by bisection: slow, exact enough, obvious.
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double sidak(double alpha, size_t n) {
  return -std::expm1(std::log1p(-alpha) / double(n));
}

namespace {
// Regularised lower incomplete gamma P(a, x) by series, Q by continued fraction
// (Numerical Recipes' split at x = a + 1).
double gammaQ(double a, double x) {
  if (x <= 0) return 1;
  const double lg = std::lgamma(a);
  if (x < a + 1) {
    double sum = 1 / a, term = sum;
    for (int n = 1; n < 10000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-15) break;
    }
    return 1 - sum * std::exp(-x + a * std::log(x) - lg);
  }
  double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::abs(c) < 1e-300) c = 1e-300;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - lg) * h;
}
}  // namespace

double chiSquaredSurvival(double x, double k) {
  return gammaQ(k / 2, x / 2);
}

double chiSquaredTest(const std::vector<double>& obs, const std::vector<double>& exp, int* dofOut) {
  // Pool cells with small expectations into one, as Mitsuba's and pbrt's tests do.
  double chi2 = 0, pooledObs = 0, pooledExp = 0;
  int cells = 0;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (exp[i] < 5) {
      pooledObs += obs[i];
      pooledExp += exp[i];
      continue;
    }
    chi2 += (obs[i] - exp[i]) * (obs[i] - exp[i]) / exp[i];
    ++cells;
  }
  if (pooledExp >= 5) {
    chi2 += (pooledObs - pooledExp) * (pooledObs - pooledExp) / pooledExp;
    ++cells;
  } else if (pooledObs > 0 && pooledExp == 0) {
    return 0;  // samples where the density says none can be: certain failure
  }
  const int dof = std::max(1, cells - 1);
  if (dofOut) *dofOut = dof;
  return chiSquaredSurvival(chi2, dof);
}

}  // namespace kiln::test
