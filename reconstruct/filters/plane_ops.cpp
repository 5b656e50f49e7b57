#include "reconstruct/filters/plane_ops.h"

#include "reconstruct/metrics/metrics.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace kiln {

Plane boxBlur(const Plane& p, int r) {
  const int w = p.width, h = p.height, nc = p.channels;
  Plane tmp(w, h, nc), out(w, h, nc);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const int x0 = std::max(0, x - r), x1 = std::min(w - 1, x + r);
      for (int c = 0; c < nc; ++c) {
        double s = 0;
        for (int u = x0; u <= x1; ++u) s += p.at(u, y, c);
        tmp.at(x, y, c) = float(s / (x1 - x0 + 1));
      }
    }
  });
  tbb::parallel_for(0, h, [&](int y) {
    const int y0 = std::max(0, y - r), y1 = std::min(h - 1, y + r);
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < nc; ++c) {
        double s = 0;
        for (int v = y0; v <= y1; ++v) s += tmp.at(x, v, c);
        out.at(x, y, c) = float(s / (y1 - y0 + 1));
      }
  });
  return out;
}

Plane relativeBoxBlur(const Plane& mse, const Plane& colour, int r) {
  Plane scale(mse.width, mse.height, mse.channels), rel = scale;
  for (size_t i = 0; i < rel.data.size(); ++i) {
    scale.data[i] = float(colour.data[i] * colour.data[i] + kRelMSEEpsilon);
    rel.data[i] = mse.data[i] / scale.data[i];
  }
  rel = boxBlur(rel, r);
  for (size_t i = 0; i < rel.data.size(); ++i) rel.data[i] *= scale.data[i];
  return rel;
}

size_t zeroInvalidValues(Plane& p, bool signedValues) {
  size_t bad = 0;
  for (float& v : p.data)
    if (!std::isfinite(v) || (v < 0 && !signedValues)) {
      v = 0;
      ++bad;
    }
  return bad;
}

std::string invalidInputWarning(size_t count) {
  return std::to_string(count) + " NaN, infinite or negative input values were replaced by 0";
}

Plane halfVariance(const Plane& variance) {
  Plane h = variance;
  for (float& v : h.data) v *= 2;
  return h;
}

namespace {
// The dual-buffer terms of one value: the squared bias, signed (its noise
// is not yet averaged away), and the variance of the full output.
struct DualTerms {
  double bias2, variance;
};
DualTerms dualTerms(float fa, float fb, float a, float b, float halfVar) {
  const double mseA = double(fa - b) * (fa - b) - halfVar;
  const double mseB = double(fb - a) * (fb - a) - halfVar;
  const double varHalf = 0.5 * double(fa - fb) * (fa - fb);
  return {0.5 * (mseA + mseB) - varHalf, 0.5 * varHalf};
}
}  // namespace

Plane dualBufferMSE(const Plane& FA, const Plane& FB, const Plane& A, const Plane& B,
                    const Plane& halfVar) {
  Plane e(FA.width, FA.height, FA.channels);
  for (size_t i = 0; i < e.data.size(); ++i) {
    const DualTerms t = dualTerms(FA.data[i], FB.data[i], A.data[i], B.data[i], halfVar.data[i]);
    e.data[i] = float(std::max(0.0, t.bias2) + t.variance);
  }
  return e;
}

Plane dualBufferMSESmoothed(const Plane& FA, const Plane& FB, const Plane& A, const Plane& B,
                            const Plane& halfVar, int radius) {
  Plane bias(FA.width, FA.height, FA.channels), variance = bias;
  for (size_t i = 0; i < bias.data.size(); ++i) {
    const DualTerms t = dualTerms(FA.data[i], FB.data[i], A.data[i], B.data[i], halfVar.data[i]);
    bias.data[i] = float(t.bias2);
    variance.data[i] = float(t.variance);
  }
  bias = boxBlur(bias, radius);
  variance = boxBlur(variance, radius);
  for (size_t i = 0; i < bias.data.size(); ++i)
    bias.data[i] = std::max(0.0f, bias.data[i]) + variance.data[i];
  return bias;
}

std::vector<float> channelOf(const Plane* p, int ch, float fill, size_t pixels) {
  std::vector<float> o(pixels, fill);
  if (p)
    for (size_t i = 0; i < pixels; ++i) o[i] = p->data[i * size_t(p->channels) + size_t(ch)];
  return o;
}

std::array<std::vector<float>, 3> channelsOf(const Plane* p, std::array<float, 3> fill,
                                             size_t pixels) {
  return {channelOf(p, 0, fill[0], pixels), channelOf(p, 1, fill[1], pixels),
          channelOf(p, 2, fill[2], pixels)};
}

}  // namespace kiln
