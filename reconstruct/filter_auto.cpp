#include "filter_auto.h"

#include <cmath>

namespace kiln {

void AutoFilter::filter(const Plane& color, const Plane&, Plane& out,
                        const ProgressCallback& progress) {
  const std::vector<std::string> candidates = {"box", "bilateral", "nlmeans", "atrous"};
  const double sharp = param("sharpness");
  const int w = color.width, h = color.height;
  std::vector<Plane> outs, errs;
  for (size_t k = 0; k < candidates.size(); ++k) {
    auto f = createFilter(candidates[k]);
    for (const auto& [n, p] : allInputs()) f->setInput(n, p);
    f->commit();
    if (!f->execute([&](double p) {
          return !progress || progress((double(k) + p) / double(candidates.size()));
        }))
      return;
    outs.push_back(f->output());
    errs.push_back(f->errorEstimate());
  }
  out = Plane(w, h, 3);
  error_ = Plane(w, h, 3);
  for (size_t i = 0; i < out.data.size(); ++i) {
    // Relative to the smallest estimate, so the weights stay finite.
    double best = INFINITY;
    for (const Plane& e : errs) best = std::min(best, double(e.data[i]));
    const double floor = std::max(best, 1e-12);
    double ws = 0, v = 0, ev = 0;
    for (size_t k = 0; k < outs.size(); ++k) {
      const double wk = std::pow(floor / std::max(double(errs[k].data[i]), floor), sharp);
      ws += wk;
      v += wk * outs[k].data[i];
      ev += wk * errs[k].data[i];
    }
    out.data[i] = float(v / ws);
    error_.data[i] = float(ev / ws);
  }
}

bool AutoFilter::ownErrorEstimate(Plane& error) {
  error = error_;
  return true;
}

}  // namespace kiln
