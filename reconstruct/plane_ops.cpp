#include "plane_ops.h"

#include <tbb/parallel_for.h>

#include <algorithm>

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

Plane halfVariance(const Plane& variance) {
  Plane h = variance;
  for (float& v : h.data) v *= 2;
  return h;
}

Plane dualBufferMSE(const Plane& FA, const Plane& FB, const Plane& A, const Plane& B,
                    const Plane& halfVar) {
  Plane e(FA.width, FA.height, FA.channels);
  for (size_t i = 0; i < e.data.size(); ++i) {
    const double hv = halfVar.data[i];
    const double mseA = double(FA.data[i] - B.data[i]) * (FA.data[i] - B.data[i]) - hv;
    const double mseB = double(FB.data[i] - A.data[i]) * (FB.data[i] - A.data[i]) - hv;
    const double varHalf = 0.5 * double(FA.data[i] - FB.data[i]) * (FA.data[i] - FB.data[i]);
    const double bias2 = std::max(0.0, 0.5 * (mseA + mseB) - varHalf);
    e.data[i] = float(bias2 + 0.5 * varHalf);
  }
  return e;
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
