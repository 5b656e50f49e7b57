#include "reconstruct/filters/filter.h"

#include <chrono>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

#include "reconstruct/filters/emission_edges.h"
#include "reconstruct/filters/plane_ops.h"
#include "render/core/error.h"

namespace kiln {

void ReconstructionFilter::setInput(const std::string& name, Plane p) {
  static const std::map<std::string, int> channels = {{"color", 3},
                                                      {"variance", 3},
                                                      {"halfA", 3},
                                                      {"halfB", 3},
                                                      {"albedo", 3},
                                                      {"normal", 3},
                                                      {"depth", 1},
                                                      {"spp", 1},
                                                      {"albedoVariance", 3},
                                                      {"normalVariance", 3},
                                                      {"depthVariance", 1},
                                                      {"albedoHalfA", 3},
                                                      {"albedoHalfB", 3},
                                                      {"normalHalfA", 3},
                                                      {"normalHalfB", 3},
                                                      {"depthHalfA", 1},
                                                      {"depthHalfB", 1},
                                                      {"emission", 3},
                                                      {"emissionVariance", 3},
                                                      {"emissionHalfA", 3},
                                                      {"emissionHalfB", 3},
                                                      {"restVariance", 3}};
  auto it = channels.find(name);
  if (it == channels.end()) throw Error("filter input \"" + name + "\" is not a known input");
  if (p.channels != it->second)
    throw Error("filter input \"" + name + "\" needs " + std::to_string(it->second) +
                " channels, got " + std::to_string(p.channels));
  inputs_[name] = std::move(p);
  committed_ = prepared_ = false;
}

const Plane& ReconstructionFilter::input(const std::string& name) const {
  auto it = inputs_.find(name);
  if (it == inputs_.end())
    throw Error("filter " + this->name() + " needs the input \"" + name + "\"");
  return it->second;
}

void ReconstructionFilter::setParameter(const std::string& name, double value) {
  params_[name] = value;
  committed_ = false;
}

double ReconstructionFilter::param(const std::string& name) const {
  return params_.at(name);
}

void ReconstructionFilter::commit() {
  for (const std::string& r : requiredInputs())
    if (!hasInput(r))
      throw Error("filter " + name() + " needs the input \"" + r + "\" (EXR channels " +
                  (r == "color" ? std::string("R,G,B") : r + ".*") + "), which is missing");
  const Plane& c = input("color");
  for (auto& [n, p] : inputs_)
    if (!p.sameSize(c))
      throw Error("filter input \"" + n + "\" is " + std::to_string(p.width) + "x" +
                  std::to_string(p.height) + " but color is " + std::to_string(c.width) + "x" +
                  std::to_string(c.height));
  // Every filter takes the firefly treatment; the rest are its own.
  std::map<std::string, double> known = {{"fireflies", defaultFireflies()},
                                         {"emission_edges", kEmissionEdgesRadius}};
  for (const auto& pi : parameters()) known[pi.name] = pi.defaultValue;
  for (auto& [n, v] : params_) {
    if (!known.count(n)) {
      std::vector<std::string> names;
      for (auto& [k, d] : known) names.push_back(k);
      throw Error("filter " + name() + " has no parameter \"" + n + "\"" + didYouMean(n, names) +
                  "; it has " + joinNames(names));
    }
    if (!std::isfinite(v)) throw Error("filter parameter \"" + n + "\" must be finite");
  }
  for (auto& [k, d] : known)
    if (!params_.count(k)) params_[k] = d;
  if (param("fireflies") < 0) throw Error("fireflies must be 0 (off) or a positive k");
  const double edges = param("emission_edges");
  if (edges < 0 || edges > 16 || edges != std::floor(edges))
    throw Error("emission_edges must be a whole number of pixels from 0 (off) to 16");
  if (!prepared_) {
    sanitise();
    splitEmission();
    prepareHalves();
  } else if (!removed_.empty()) {
    // The last commit() clamped the colour and halves in place: clamp again
    // from them as they were, where they were kept, and never twice.
    if (unclamped_.empty())
      throw Error("filter " + name() +
                  ": a parameter changed after commit(), whose firefly clamp changed the inputs "
                  "in place; set the inputs again before committing");
    for (const auto& [n, plane] : unclamped_) inputs_[n] = plane;
    std::erase_if(warnings_, [](const std::string& w) { return w.starts_with("fireflies:"); });
  }
  prepared_ = true;
  clampFireflies();
  committed_ = true;
}

// Light seen directly or through mirrors is the scene's sharpest detail and
// its brightest: a filter that smooths it moves its energy onto the
// neighbours, and a firefly clamp cannot tell a light one sample of sixteen
// hit from an outlier. So the filter (and the clamp) get the rest of the
// radiance, with the rest's own variance, and execute() adds the emission
// back as it is (but for a light's partly covered edge, emission_edges.h),
// its variance to the error estimate.
void ReconstructionFilter::splitEmission() {
  emission_ = emissionVariance_ = Plane();
  if (!hasInput("emission") || !hasInput("restVariance")) return;
  // Halves without the emission's own would stay whole beside a colour
  // that is not: then nothing is split.
  const bool halves = hasInput("halfA") && hasInput("halfB");
  if (halves && !(hasInput("emissionHalfA") && hasInput("emissionHalfB"))) return;
  emission_ = std::move(inputs_["emission"]);
  auto subtract = [&](const char* from, const Plane& e) {
    auto& to = inputs_[from].data;
    tbb::parallel_for(size_t(0), e.data.size(), size_t(1) << 16, [&](size_t i0) {
      const size_t i1 = std::min(e.data.size(), i0 + (size_t(1) << 16));
      for (size_t i = i0; i < i1; ++i) to[i] = std::max(0.0f, to[i] - e.data[i]);
    });
  };
  subtract("color", emission_);
  if (halves) {
    subtract("halfA", inputs_["emissionHalfA"]);
    subtract("halfB", inputs_["emissionHalfB"]);
  }
  inputs_["variance"] = std::move(inputs_["restVariance"]);
  if (hasInput("emissionVariance")) emissionVariance_ = std::move(inputs_["emissionVariance"]);
  for (const char* n :
       {"emission", "emissionVariance", "emissionHalfA", "emissionHalfB", "restVariance"})
    inputs_.erase(n);
}

namespace {
// The firefly bound of clampFireflies() for each value of one buffer (a half holds
// n/2 samples and its mean has variance 2 var): INFINITY where the value is
// no outlier.
Plane fireflyBounds(const Plane& c, const Plane& var, const Plane* spp, bool half, double k) {
  Plane bounds(c.width, c.height, 3, INFINITY);
  tbb::parallel_for(0, c.height, [&](int y) {
    for (int x = 0; x < c.width; ++x) {
      double n = spp ? std::max(1.0f, spp->at(x, y, 0)) : 1.0;
      if (half) n = std::max(1.0, n / 2);
      // Wanted only past the median test below, which most pixels stop at.
      double growth = -1;
      for (int ch = 0; ch < 3; ++ch) {
        // A pixel whose samples all agree is exact, never a firefly.
        if (var.at(x, y, ch) <= 0) continue;
        // Nor is one that half its neighbours reach: the bound is at least
        // their median (the fifth smallest of eight), so this skips the
        // sorting for most pixels and changes nothing.
        int reach = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if (dx || dy)
              reach += c.at(std::clamp(x + dx, 0, c.width - 1), std::clamp(y + dy, 0, c.height - 1),
                            ch) >= c.at(x, y, ch);
        if (reach >= 4) continue;
        std::array<float, 8> vals, devs;
        int m = 0;
        float exact = -1;  // the brightest exact neighbour, if any
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if (!dx && !dy) continue;
            const int u = std::clamp(x + dx, 0, c.width - 1),
                      v = std::clamp(y + dy, 0, c.height - 1);
            vals[size_t(m)] = c.at(u, v, ch);
            if (var.at(u, v, ch) <= 0) exact = std::max(exact, c.at(u, v, ch));
            // Each neighbour's per-sample deviation at its own count: after
            // adaptive sampling the counts differ, and this pixel's would
            // overstate a sparser neighbour's spread.
            const float nb = spp ? std::max(1.0f, spp->at(u, v, 0)) : 1.0f;
            devs[size_t(m++)] = std::sqrt(nb * var.at(u, v, ch));
          }
        std::nth_element(vals.begin(), vals.begin() + 4, vals.end());
        std::nth_element(devs.begin(), devs.begin() + 4, devs.end());
        if (growth < 0) growth = std::pow(n, 0.25);
        const double bound = vals[4] + k * std::max(devs[4], 1e-3f) * growth;
        // A pixel between its neighbourhood's median and an exact neighbour's
        // value, and at least a quarter of the way to it, is a surface edge
        // partly covered (a light's corner pixel), not an outlier. A light's
        // rare single samples in the row beside it stay clamped.
        if (c.at(x, y, ch) <= exact && c.at(x, y, ch) - vals[4] > 0.25 * (exact - vals[4]))
          continue;
        if (c.at(x, y, ch) > bound) bounds.at(x, y, ch) = float(bound);
      }
    }
  });
  return bounds;
}
}  // namespace

// Non-finite values, and negative ones where only a normal may be negative,
// would poison every weighted sum: in every input (the emission and the
// halves too, before the emission is split off) they are replaced by 0 and
// counted in a warning.
void ReconstructionFilter::sanitise() {
  size_t bad = 0;
  for (auto& [n, plane] : inputs_)
    bad += zeroInvalidValues(plane, n == "normal" || n == "normalHalfA" || n == "normalHalfB");
  if (bad) warnings_.push_back(invalidInputWarning(bad));
}

void ReconstructionFilter::prepareHalves() {
  // A pixel with no variance (fewer than 2 samples, or every sample alike)
  // has halves that carry no independent estimate: at 1 spp one half is
  // empty, and filtering the halves separately would halve its energy. They
  // become the colour, so the pixel counts as noise-free.
  if (hasInput("halfA") && hasInput("halfB")) {
    Plane &A = inputs_["halfA"], &B = inputs_["halfB"];
    const Plane &C = inputs_["color"], &V = inputs_["variance"];
    size_t reset = 0;
    for (int y = 0; y < C.height; ++y)
      for (int x = 0; x < C.width; ++x) {
        if (V.at(x, y, 0) > 0 || V.at(x, y, 1) > 0 || V.at(x, y, 2) > 0) continue;
        bool differ = false;
        for (int c = 0; c < 3; ++c) {
          differ = differ || A.at(x, y, c) != C.at(x, y, c) || B.at(x, y, c) != C.at(x, y, c);
          A.at(x, y, c) = B.at(x, y, c) = C.at(x, y, c);
        }
        reset += differ;
      }
    if (reset)
      warnings_.push_back(std::to_string(reset) +
                          " pixels have no variance estimate (fewer than 2 samples?); their "
                          "halves were set to their colour, so they count as noise-free");
  }
}

// Firefly treatment: a pixel with a non-zero variance, brighter than the
// median of its 3x3 neighbourhood by more than k * s * n^(1/4), s the
// neighbourhood's median per-sample deviation sqrt(n var), is clamped to
// that bound. The bound grows with the sample count n, so the clamp stops
// acting as n grows; at low n it removes isolated outliers. An outlier is a
// few samples, which fall in one half: a value whose halves are both
// outliers too is a feature the samples agree on (a highlight, a caustic),
// and is kept. What the clamp removes from the colour, squared, is added to
// the error estimate (removed_), so the estimate still sees it.
void ReconstructionFilter::clampFireflies() {
  removed_ = Plane();
  unclamped_.clear();
  const double k = param("fireflies");
  if (!(k > 0)) return;
  if (keepsUnclamped() && !unclampedFrom_)
    for (const char* n : {"color", "halfA", "halfB"})
      if (hasInput(n)) unclamped_[n] = inputs_[n];
  const Plane* spp = hasInput("spp") ? &inputs_["spp"] : nullptr;
  const bool halves = hasInput("halfA") && hasInput("halfB");
  Plane& C = inputs_["color"];
  const Plane& V = inputs_["variance"];
  const Plane bc = fireflyBounds(C, V, spp, false, k);
  Plane ba, bb;
  if (halves) {
    ba = fireflyBounds(inputs_["halfA"], V, spp, true, k);
    bb = fireflyBounds(inputs_["halfB"], V, spp, true, k);
  }
  removed_ = Plane(C.width, C.height, 3);
  float* A = halves ? inputs_["halfA"].data.data() : nullptr;
  float* B = halves ? inputs_["halfB"].data.data() : nullptr;
  size_t clamped = 0;
  for (size_t i = 0; i < C.data.size(); ++i) {
    float* a = halves ? A + i : nullptr;
    float* b = halves ? B + i : nullptr;
    if (halves && C.data[i] > bc.data[i] && *a > ba.data[i] && *b > bb.data[i]) continue;
    if (C.data[i] > bc.data[i]) {
      removed_.data[i] = C.data[i] - bc.data[i];
      C.data[i] = bc.data[i];
      ++clamped;
    }
    if (halves) {
      clamped += (*a > ba.data[i]) + (*b > bb.data[i]);
      *a = std::min(*a, ba.data[i]);
      *b = std::min(*b, bb.data[i]);
    }
  }
  if (clamped) warnings_.push_back("fireflies: clamped " + std::to_string(clamped) + " values");
}

bool ReconstructionFilter::execute(const ProgressCallback& progress) {
  if (!committed_) commit();
  bool cancelled = false;
  auto part = [&](double base) -> ProgressCallback {
    return [&, base](double f) {
      if (cancelled) return false;
      if (progress && !progress(base + f / 3)) cancelled = true;
      return !cancelled;
    };
  };
  output_ = Plane(input("color").width, input("color").height, 3);
  const auto t0 = std::chrono::steady_clock::now();
  filter(input("color"), input("variance"), output_, part(0));
  outputSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (cancelled) return false;
  // Radiance is never negative; a regression's small overshoots are.
  for (float& v : output_.data) v = std::max(v, 0.f);
  if (!ownErrorEstimate(error_, selection_)) estimateError(part(1.0 / 3));
  if (!removed_.empty())
    for (size_t i = 0; i < error_.data.size(); ++i) {
      const float r2 = removed_.data[i] * removed_.data[i];
      error_.data[i] += r2;
      selection_.data[i] += r2;
    }
  emissionError_ = Plane();
  if (!emission_.empty()) {
    const int edges = int(param("emission_edges"));
    SmoothedEmission smoothed;
    if (edges > 0 && !emissionVariance_.empty())
      smoothed = smoothEmissionEdges(emission_, emissionVariance_, edges);
    const bool onEdges = !smoothed.emission.empty();
    const Plane& emission = onEdges ? smoothed.emission : emission_;
    emissionError_ = onEdges ? std::move(smoothed.variance) : emissionVariance_;
    for (size_t i = 0; i < output_.data.size(); ++i) output_.data[i] += emission.data[i];
    // The emission's error is its variance of the mean (on a light's edge,
    // the smoothed value's); smoothed over the 5 x 5 pixels the dual-buffer
    // estimates cover, as one pixel's squared error is as noisy as the
    // variance is large.
    if (!emissionError_.empty()) {
      const Plane ev = smoothReported(emissionError_, 2);
      for (size_t i = 0; i < error_.data.size(); ++i) {
        error_.data[i] += ev.data[i];
        selection_.data[i] += ev.data[i];
      }
    }
  }
  if (progress) progress(1.0);
  return !cancelled;
}

// Each half is filtered on its own and the dual-buffer MSE estimate
// (plane_ops.h) is averaged over 5x5 pixels, since each term is noisy. Without
// half buffers the estimate is the input variance (the box filter's MSE).
void ReconstructionFilter::estimateError(const ProgressCallback& progress) {
  const Plane& color = input("color");
  const Plane& var = input("variance");
  if (!hasInput("halfA") || !hasInput("halfB")) {
    error_ = selection_ = var;
    warnings_.push_back("no half buffers: the error estimate is the input variance");
    return;
  }
  const Plane &A = input("halfA"), &B = input("halfB");
  const Plane halfVar = halfVariance(var);
  Plane FA(color.width, color.height, 3), FB(color.width, color.height, 3);
  filter(A, halfVar, FA, [&](double f) { return !progress || progress(f * 0.5); });
  filter(B, halfVar, FB, [&](double f) { return !progress || progress(0.5 + f * 0.5); });
  error_ = smoothReported(dualBufferMSE(FA, FB, A, B, halfVar), 2);
  selection_ = dualBufferMSESmoothed(FA, FB, A, B, halfVar, 3);
}

Plane ReconstructionFilter::smoothReported(const Plane& mse, int r) const {
  return relativeSmoothing_ ? relativeBoxBlur(mse, output_, r) : boxBlur(mse, r);
}

void blendByError(const std::vector<Plane>& outs, const std::vector<Plane>& errs, double sharp,
                  Plane& out, Plane& error, std::vector<Plane>* weights) {
  blendByError(outs, errs, errs, sharp, out, error, weights);
}

void blendByError(const std::vector<Plane>& outs, const std::vector<Plane>& sel,
                  const std::vector<Plane>& errs, double sharp, Plane& out, Plane& error,
                  std::vector<Plane>* weights) {
  out = Plane(outs[0].width, outs[0].height, 3);
  error = out;
  if (weights) weights->assign(outs.size(), out);
  tbb::parallel_for(size_t(0), out.data.size(), size_t(4096), [&](size_t i0) {
    std::vector<double> wk(outs.size());
    for (size_t i = i0; i < std::min(out.data.size(), i0 + 4096); ++i) {
      // Relative to the smallest estimate, so the weights stay finite.
      double best = INFINITY;
      for (const Plane& e : sel) best = std::min(best, double(e.data[i]));
      const double floor = std::max(best, 1e-12);
      double ws = 0, v = 0, ev = 0;
      for (size_t k = 0; k < outs.size(); ++k) {
        wk[k] = std::pow(floor / std::max(double(sel[k].data[i]), floor), sharp);
        ws += wk[k];
        v += wk[k] * outs[k].data[i];
        ev += wk[k] * errs[k].data[i];
      }
      out.data[i] = float(v / ws);
      error.data[i] = float(ev / ws);
      if (weights)
        for (size_t k = 0; k < outs.size(); ++k) (*weights)[k].data[i] = float(wk[k] / ws);
    }
  });
}

Plane blendByWeights(const std::vector<Plane>& planes, const std::vector<Plane>& weights) {
  Plane o(planes[0].width, planes[0].height, planes[0].channels);
  for (size_t k = 0; k < planes.size(); ++k)
    for (size_t j = 0; j < o.data.size(); ++j) o.data[j] += weights[k].data[j] * planes[k].data[j];
  return o;
}

bool BlendingFilter::ownErrorEstimate(Plane& error, Plane& selection) {
  const int blur = reportBlur();
  error = blur > 0 ? smoothReported(blendError_, blur) : blendError_;
  selection = blendSelection_;
  return true;
}

}  // namespace kiln
