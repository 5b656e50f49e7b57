// A float image plane with a fixed number of channels, row-major, interleaved;
// the unit every filter reads and writes.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "render/core/zeroed_allocator.h"

namespace kiln {

struct Plane {
  int width = 0, height = 0, channels = 0;
  // Zero-filled planes come from fresh pages, first touched by the
  // threads that fill them (render/core/zeroed_allocator.h).
  std::vector<float, ZeroedAllocator<float>> data;

  Plane() = default;
  Plane(int w, int h, int c, float fill = 0)
      : width(w), height(h), channels(c), data(size_t(w) * h * c) {
    if (fill != 0) std::fill(data.begin(), data.end(), fill);
  }
  bool empty() const { return data.empty(); }
  float& at(int x, int y, int c) { return data[(size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return data[(size_t(y) * width + x) * channels + c]; }
  float* px(int x, int y) { return &data[(size_t(y) * width + x) * channels]; }
  const float* px(int x, int y) const { return &data[(size_t(y) * width + x) * channels]; }
  bool sameSize(const Plane& o) const { return width == o.width && height == o.height; }
  // A copy of the rows [y0, y1).
  Plane rows(int y0, int y1) const {
    Plane p;
    p.width = width;
    p.height = y1 - y0;
    p.channels = channels;
    p.data.assign(data.begin() + ptrdiff_t(y0) * width * channels,
                  data.begin() + ptrdiff_t(y1) * width * channels);
    return p;
  }
};

}  // namespace kiln
