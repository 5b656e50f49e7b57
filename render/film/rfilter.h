// Pixel reconstruction filters applied by filter importance sampling: each
// sample's film position is drawn from the filter's distribution around its own
// pixel centre and the sample is weighted 1, so a sample belongs to one pixel
// and per-pixel statistics stay independent (Ernst et al. 2006).
#pragma once

#include <string>

#include "render/core/math.h"
#include "render/core/plugin_table.h"

namespace kiln {

class PluginNode;

struct PixelFilter {
  enum class Kind { Box, Tent, Gaussian } kind = Kind::Box;
  float radius = 0.5f;  // box: half-width; tent: support radius
  float stddev = 0.5f;  // gaussian
  std::string name() const;
  // Offset from the pixel centre, in pixels, distributed as the filter.
  Vec2 sample(Vec2 u) const;
  // The density `sample` draws `offset` with (per square pixel), for light
  // tracing's splats; the gaussian's is the untruncated normal's.
  float density(Vec2 offset) const;
  // Offsets beyond this (per axis) have density 0.
  float supportRadius() const;
};

// The pixel filter table; each row makes the filter with Mitsuba's defaults.
using PixelFilterFactory = PixelFilter (*)();
const PluginTable<PixelFilterFactory>& pixelFilterTable();
PixelFilter createPixelFilter(const PluginNode& node);
// For --rfilter on the command line.
PixelFilter pixelFilterByName(const std::string& name);

}  // namespace kiln
