#include "reconstruct/filters/auto.h"

#include <cmath>

#include "render/core/error.h"

namespace kiln {

void AutoFilter::filter(const Plane&, const Plane&, Plane& out, const ProgressCallback& progress) {
  std::vector<std::string> candidates = {"box", "nfor"};
  for (const char* extra : {"bilateral", "nlmeans", "atrous"})
    if (param(extra) != 0) candidates.push_back(extra);
  const double sharp = param("sharpness");
  const float boxMargin = float(param("box_margin"));
  if (!(sharp > 0) || !(boxMargin > 0)) throw Error("auto: need sharpness > 0 and box_margin > 0");
  std::vector<Plane> outs, errs, choices;
  for (size_t k = 0; k < candidates.size(); ++k) {
    auto f = createFilter(candidates[k]);
    for (const auto& [n, p] : allInputs()) f->setInput(n, p);
    if (!unclamped().empty()) f->setUnclamped(&unclamped());
    // Its reported estimate is blended into auto's as it is.
    f->setRelativeErrorSmoothing(relativeErrorSmoothing());
    f->commit();
    if (!f->execute([&](double p) {
          return !progress || progress((double(k) + p) / double(candidates.size()));
        }))
      return;
    outs.push_back(f->output());
    errs.push_back(f->errorEstimate());
    choices.push_back(f->selectionEstimate());
    if (candidates[k] == "box")
      for (float& v : choices.back().data) v *= boxMargin;
  }
  std::vector<Plane> weights;
  blendByError(outs, choices, errs, sharp, out, blendError_, &weights);
  blendSelection_ = blendByWeights(choices, weights);
}

}  // namespace kiln
