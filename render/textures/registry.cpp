// The texture table: one row per Mitsuba 3 texture plugin Kiln reads.
#include <memory>

#include "render/scene/scene_xml.h"
#include "render/textures/bitmap.h"
#include "render/textures/texture.h"

namespace kiln {

const PluginTable<TextureFactory>& textureTable() {
  static const PluginTable<TextureFactory> table(
      "texture type",
      {
          {{"checkerboard",
            "two colours in a checker pattern over the texture coordinates",
            {{"color0", "rgb", "0.4", "", "the first colour"},
             {"color1", "rgb", "0.2", "", "the second colour"},
             {"to_uv", "transform", "identity", "", "maps the shape's uv before the pattern"}}},
           createCheckerboard},
          {{"bitmap",
            "an image file (PNG, JPEG, EXR, HDR, ...) through OpenImageIO",
            {{"filename", "string", "", "an image file", "relative to the scene file"},
             {"filter_type", "string", "bilinear", "bilinear, nearest", "texel interpolation"},
             {"wrap_mode", "string", "repeat", "repeat, mirror, clamp", "beyond [0, 1]"},
             {"raw", "boolean", "false", "",
              "use integer images' values as they are (no sRGB decoding)"},
             {"format", "string", "auto", "auto, variant, float16 (or fp16), uint8",
              "texel storage: auto keeps 8-bit images in bytes and others in floats; variant "
              "floats; float16 half floats; uint8 bytes (float images clamped to [0, 1])"},
             {"to_uv", "transform", "identity", "", "maps the shape's uv before the lookup"}}},
           createBitmap},
          {{"rawconstant",
            "one value everywhere, used as given (no colour conversion or range check)",
            {{"value", "float or vector", "(required)", "finite",
              "the value (a float fills every channel)"}}},
           createRawConstant},
      });
  return table;
}

std::shared_ptr<Texture> createTexture(const PluginNode& node) {
  std::shared_ptr<Texture> t = textureTable().find(node.type, node.file, node.line).create(node);
  for (auto& c : node.children) c->fail("a texture takes no nested plugins here");
  node.checkAllRead();
  return t;
}

}  // namespace kiln
