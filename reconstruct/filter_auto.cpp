#include "filter_auto.h"

#include <cmath>

namespace kiln {

void AutoFilter::filter(const Plane&, const Plane&, Plane& out, const ProgressCallback& progress) {
  const std::vector<std::string> candidates = {"box", "bilateral", "nlmeans", "atrous", "nfor"};
  const double sharp = param("sharpness");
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
  blendByError(outs, errs, sharp, out, error_);
}

bool AutoFilter::ownErrorEstimate(Plane& error) {
  error = error_;
  return true;
}

}  // namespace kiln
