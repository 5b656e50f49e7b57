// Statistics for tests of random results: every test states its significance
// level and corrects for the number of tests it makes (Sidak).
#pragma once

#include <cstddef>
#include <vector>

namespace kiln::test {

// Two-sided critical |z| for per-test level alpha.
double normalCritical(double alphaTwoSided);
// Per-test level keeping the family-wise level `alpha` over n independent tests.
double sidak(double alpha, size_t n);
// Upper tail P(X > x) of a chi-squared variable with k degrees of freedom.
double chiSquaredSurvival(double x, double k);

// Pearson's chi-squared test of observed counts against expected counts;
// cells with expected < 5 are pooled. Returns the p-value.
double chiSquaredTest(const std::vector<double>& observed, const std::vector<double>& expected,
                      int* dof = nullptr);

struct Welford {
  double n = 0, mean = 0, m2 = 0;
  void add(double x) {
    n += 1;
    const double d = x - mean;
    mean += d / n;
    m2 += d * (x - mean);
  }
  double varianceOfMean() const { return m2 / (n * (n - 1)); }
};

}  // namespace kiln::test
