// Mitsuba 3's `bitmap` texture: an image file (EXR through OpenEXR; PNG, JPEG,
// HDR, ... through the image-formats module, image_decoder.h) looked up at the
// surface's uv after `to_uv`. Row 0 is the image's top row at v = 0 (the OBJ
// loader's flip_tex_coords makes the usual bottom-left origin). Integer
// (8-bit, 16-bit) images are sRGB-encoded and decoded to linear per texel
// unless `raw`; float images are linear. `filter_type` bilinear (texel centres
// at (i + 1/2) / res) or nearest; `wrap_mode` repeat, mirror or clamp. A file
// is decoded once per process and shared by every texture that reads it with
// the same decoding.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/textures/texture.h"

namespace kiln {

// An image's texels: 8-bit images as their bytes (decoded through a
// 256-entry table on lookup, as Mitsuba stores them), others as linear
// floats; one channel (grey) or three, row-major from the top.
struct Texels {
  int width = 0, height = 0, channels = 3;
  std::vector<uint8_t> bytes;           // 8-bit images
  std::vector<float> values;            // everything else, already linear
  const float* byteToLinear = nullptr;  // 256 entries, for the bytes
  Color lo{INFINITY}, hi{-INFINITY}, mean{0};
  Color at(size_t i) const;
};

class BitmapTexture final : public Texture {
 public:
  enum class Filter { Nearest, Bilinear };
  enum class Wrap { Repeat, Mirror, Clamp };
  BitmapTexture(std::shared_ptr<const Texels> texels, Filter filter, Wrap wrap, Transform toUV);
  Color eval(Vec2 uv) const override;
  Vec2 gradient(Vec2 uv) const override;
  float maxValue() const override { return maxComponent(t_->hi); }
  float minValue() const override { return minComponent(t_->lo); }
  float meanValue() const override { return (t_->mean.x + t_->mean.y + t_->mean.z) / 3; }
  std::pair<int, int> resolution() const override { return {t_->width, t_->height}; }

 private:
  // Texel (x, y) after the wrap mode.
  Color texel(int x, int y) const;
  // The four texels around uv (after to_uv) and the bilinear weights.
  void footprint(Vec2 st, int& x0, int& y0, float& fx, float& fy) const;
  std::shared_ptr<const Texels> t_;
  Filter filter_;
  Wrap wrap_;
  Transform toUV_;
};

// How texels are stored (Mitsuba's `format`): `Auto` keeps 8-bit images as
// bytes and everything else as floats; `Variant` stores floats throughout;
// `Float16` rounds every value to half precision; `UInt8` stores bytes
// throughout (a float image's linear values clamped to [0, 1], a 16-bit
// image's encoded ones, each rounded to 8 bits). Lookups decode the same way
// in every format.
enum class TexelFormat { Auto, Variant, Float16, UInt8 };

// Reads and decodes `path` (or returns the copy already decoded); throws
// kiln::Error naming the file when it cannot be read.
std::shared_ptr<const Texels> loadTexels(const std::string& path, bool raw,
                                         TexelFormat format = TexelFormat::Auto);

std::shared_ptr<Texture> createBitmap(const PluginNode& node);

}  // namespace kiln
