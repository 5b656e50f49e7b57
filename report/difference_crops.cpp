#include "report/difference_crops.h"

#include <algorithm>

#include "render/core/error.h"

namespace kiln::cli {

namespace {

// Per pixel: the relative squared error averaged over R, G, B.
std::vector<double> pixelError(const RGBImage& x, const RGBImage& ref) {
  std::vector<double> e(size_t(ref.width) * ref.height, 0.0);
  for (size_t i = 0; i < e.size(); ++i) {
    double s = 0;
    for (size_t c = 0; c < 3; ++c) s += relativeSquaredError(x.rgb[3 * i + c], ref.rgb[3 * i + c]);
    e[i] = s / 3;
  }
  return e;
}

// A summed-area table of w x h values, (w + 1) x (h + 1) with a zero border.
struct SummedArea {
  int w, h;
  std::vector<double> s;
  SummedArea(const std::vector<double>& v, int width, int height)
      : w(width), h(height), s(size_t(width + 1) * (height + 1), 0.0) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        at(x + 1, y + 1) = v[size_t(y) * w + x] + at(x, y + 1) + at(x + 1, y) - at(x, y);
  }
  double& at(int x, int y) { return s[size_t(y) * (w + 1) + x]; }
  double sum(int x, int y, int ww, int hh) const {
    auto a = [&](int xx, int yy) { return s[size_t(yy) * (w + 1) + xx]; };
    return a(x + ww, y + hh) - a(x, y + hh) - a(x + ww, y) + a(x, y);
  }
};

bool overlaps(const CropWindow& a, int x, int y, int side) {
  return x < a.x + a.w && a.x < x + side && y < a.y + a.h && a.y < y + side;
}

}  // namespace

int defaultCropSide(int width, int height) {
  const int shorter = std::min(width, height);
  return std::min(shorter, std::clamp(shorter / 8, 8, 64));
}

std::vector<CropWindow> largestDifferences(const RGBImage& ref,
                                           const std::vector<const RGBImage*>& images, int count,
                                           int side) {
  const int W = ref.width, H = ref.height;
  side = std::min({side, W, H});
  if (side <= 0 || count <= 0 || images.empty()) return {};
  std::vector<std::vector<double>> errors;
  for (const RGBImage* im : images) {
    if (im->width != W || im->height != H)
      throw Error("an image differs from the reference's size; crops need one size");
    errors.push_back(pixelError(*im, ref));
  }
  // What every image gets wrong alike (a reference rendered with another
  // pixel filter, say) tells the images apart nowhere: with two or more,
  // each pixel's least error is taken off all of them.
  if (errors.size() > 1)
    for (size_t p = 0; p < errors[0].size(); ++p) {
      double least = errors[0][p];
      for (const auto& e : errors) least = std::min(least, e[p]);
      for (auto& e : errors) e[p] -= least;
    }
  std::vector<double> score(size_t(W) * H, 0.0);
  for (const auto& e : errors) {
    double mean = 0;
    for (double v : e) mean += v;
    mean /= double(e.size());
    if (mean > 0)
      for (size_t i = 0; i < e.size(); ++i) score[i] += e[i] / mean;
  }
  const SummedArea sat(score, W, H);
  std::vector<CropWindow> chosen;
  while (int(chosen.size()) < count) {
    double best = 0;
    CropWindow win;
    for (int y = 0; y + side <= H; ++y)
      for (int x = 0; x + side <= W; ++x) {
        bool free = true;
        for (const CropWindow& c : chosen) free = free && !overlaps(c, x, y, side);
        const double v = free ? sat.sum(x, y, side, side) : 0.0;
        if (v > best) best = v, win = {x, y, side, side};
      }
    if (best <= 0) break;
    chosen.push_back(win);
  }
  return chosen;
}

}  // namespace kiln::cli
