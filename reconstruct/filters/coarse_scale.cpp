#include "reconstruct/filters/coarse_scale.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "reconstruct/filters/plane_ops.h"

namespace kiln {

namespace {

bool isVariance(const std::string& name) {
  return name == "variance" ||
         (name.size() > 8 && name.compare(name.size() - 8, 8, "Variance") == 0);
}

Plane downsample(const Plane& p, float scale) {
  const int w = p.width / 2, h = p.height / 2, nc = p.channels;
  Plane o(w, h, nc);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < nc; ++c)
        o.at(x, y, c) = scale * (p.at(2 * x, 2 * y, c) + p.at(2 * x + 1, 2 * y, c) +
                                 p.at(2 * x, 2 * y + 1, c) + p.at(2 * x + 1, 2 * y + 1, c));
  });
  return o;
}

// How alike a fine pixel and a coarse one look, as exp(-E): feature
// distances at the spreads below, and the colour's relative difference.
// The spreads are a tenth or less of each feature's range: a coarse pixel
// across an edge in any of them does not count.
// C against D compares two estimates of one mean, each with its own noise,
// so it is allowed twice the spread, and D's estimated error besides: a
// difference within what D may be off by is D's noise, not C's bias (the
// energy of a cluster of fireflies that the fine filter spread and the
// coarse clamp removed).
constexpr float kAlbedoSpread = 0.05f, kNormalSpread = 0.05f, kDepthSpread = 0.02f,
                kColourSpread = 0.2f, kChangeSpread = 0.4f;

}  // namespace

Plane downsampleMean(const Plane& p) {
  return downsample(p, 0.25f);
}

Plane downsampleInput(const std::string& name, const Plane& p) {
  return downsample(p, isVariance(name) ? 1 / 16.0f : name == "spp" ? 1.0f : 0.25f);
}

void addCoarseScale(const Plane& coarseOut, const Plane& coarseError, const Plane& coarseRemoved,
                    const Plane& boxError, float gain, const std::map<std::string, Plane>& features,
                    const std::map<std::string, Plane>& coarseFeatures, Plane& out, Plane& error,
                    Plane& clampError) {
  const int W = out.width, H = out.height, w = coarseOut.width, h = coarseOut.height;
  const Plane D = downsampleMean(out);
  const Plane& eD = boxError;
  // Per coarse pixel and channel: the change, and the change of the error.
  Plane change(w, h, 3), errorChange(w, h, 3), removedChange(w, h, 3);
  clampError = Plane(W, H, 3);
  for (size_t i = 0; i < change.data.size(); ++i) {
    change.data[i] = gain * (coarseOut.data[i] - D.data[i]);
    const float r = coarseRemoved.empty() ? 0.0f : coarseRemoved.data[i];
    errorChange.data[i] = std::min(0.0f, gain * (coarseError.data[i] - r * r - eD.data[i]));
    removedChange.data[i] = gain * r * r;
  }
  struct Guide {
    const Plane *fine, *coarse;
    float spread;
    bool relative;  // depth: the spread is relative to the fine pixel's
  };
  std::vector<Guide> guides;
  for (auto [name, spread, relative] :
       {std::tuple{"albedo", kAlbedoSpread, false}, std::tuple{"normal", kNormalSpread, false},
        std::tuple{"depth", kDepthSpread, true}}) {
    auto f = features.find(name);
    auto c = coarseFeatures.find(name);
    if (f != features.end() && c != coarseFeatures.end())
      guides.push_back({&f->second, &c->second, spread, relative});
  }
  // Each pixel reads only its own fine value and error before writing
  // them, so both are changed in place.
  tbb::parallel_for(0, H, [&](int y) {
    // The coarse pixel centres around this one, and its bilinear weights
    // (which sum to 1; at the borders both taps are the edge pixel).
    const float cy = (float(y) + 0.5f) / 2 - 0.5f;
    const int y0 = int(std::floor(cy));
    const float fy = cy - float(y0);
    for (int x = 0; x < W; ++x) {
      const float cx = (float(x) + 0.5f) / 2 - 0.5f;
      const int x0 = int(std::floor(cx));
      const float fx = cx - float(x0);
      float acc[3] = {}, accE[3] = {}, accR[3] = {}, ws = 0;
      for (int oy = 0; oy < 2; ++oy)
        for (int ox = 0; ox < 2; ++ox) {
          const int u = std::clamp(x0 + ox, 0, w - 1), v = std::clamp(y0 + oy, 0, h - 1);
          const float bilinear = (ox ? fx : 1 - fx) * (oy ? fy : 1 - fy);
          if (bilinear <= 0) continue;
          float e = 0;
          for (const Guide& g : guides) {
            const float s = g.relative ? g.spread * std::max(g.fine->at(x, y, 0), 1e-3f) : g.spread;
            for (int c = 0; c < g.fine->channels; ++c) {
              const float d = g.fine->at(x, y, c) - g.coarse->at(u, v, c);
              e += d * d / (s * s);
            }
          }
          for (int c = 0; c < 3; ++c) {
            const float f = out.at(x, y, c), d = D.at(u, v, c), co = coarseOut.at(u, v, c);
            e += (f - d) * (f - d) / (kColourSpread * kColourSpread * (f * f + d * d + 1e-2f));
            e += (co - d) * (co - d) /
                 (kChangeSpread * kChangeSpread * (co * co + d * d + 1e-2f) + eD.at(u, v, c));
          }
          const float wt = bilinear * expNonPositive(-e);
          ws += wt;
          for (int c = 0; c < 3; ++c) {
            acc[c] += wt * change.at(u, v, c);
            accE[c] += wt * errorChange.at(u, v, c);
            accR[c] += wt * removedChange.at(u, v, c);
          }
        }
      const float norm = 1 / std::max(ws, 1.0f);
      for (int c = 0; c < 3; ++c) {
        out.at(x, y, c) = std::max(0.0f, out.at(x, y, c) + acc[c] * norm);
        error.at(x, y, c) = std::max(0.0f, error.at(x, y, c) + accE[c] * norm);
        clampError.at(x, y, c) = accR[c] * norm;
      }
    }
  });
}

}  // namespace kiln
