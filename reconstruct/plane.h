// A float image plane with a fixed number of channels, row-major, interleaved;
// the unit every filter reads and writes.
#pragma once

#include <string>
#include <vector>

namespace kiln {

struct Plane {
  int width = 0, height = 0, channels = 0;
  std::vector<float> data;

  Plane() = default;
  Plane(int w, int h, int c, float fill = 0)
      : width(w), height(h), channels(c), data(size_t(w) * h * c, fill) {}
  bool empty() const { return data.empty(); }
  float& at(int x, int y, int c) { return data[(size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return data[(size_t(y) * width + x) * channels + c]; }
  float* px(int x, int y) { return &data[(size_t(y) * width + x) * channels]; }
  const float* px(int x, int y) const { return &data[(size_t(y) * width + x) * channels]; }
  bool sameSize(const Plane& o) const { return width == o.width && height == o.height; }
};

}  // namespace kiln
