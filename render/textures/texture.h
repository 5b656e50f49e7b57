// Textures for BSDF parameters: a constant colour, Mitsuba's `checkerboard`
// (color0, color1, to_uv) and `bitmap` (textures/bitmap.h). A parameter given
// as a nested <texture name="..."> or as an <rgb>/<float> property reads the
// same way through readTexture.
#pragma once

#include <memory>
#include <string>
#include <utility>

#include "render/core/math.h"
#include "render/core/plugin_table.h"
#include "render/core/transform.h"

namespace kiln {

class PluginNode;

class Texture {
 public:
  virtual ~Texture() = default;
  virtual Color eval(Vec2 uv) const = 0;
  // The texture read as one number (Mitsuba's eval_1: roughness, opacity):
  // the luminance of eval unless a texture defines it otherwise.
  virtual float evalScalar(Vec2 uv) const { return luminance(eval(uv)); }
  // Width and height in texels (1 x 1 for a procedural texture, as
  // Mitsuba's): a projector takes its aspect ratio from it.
  virtual std::pair<int, int> resolution() const { return {1, 1}; }
  // The largest value in any channel, anywhere (for validation).
  virtual float maxValue() const = 0;
  virtual float minValue() const = 0;
  // The average over the texture's domain and channels (the sampling
  // weights of plastic-like BSDFs use it, as Mitsuba does).
  virtual float meanValue() const = 0;
  // d luminance / d(u, v), for bump mapping; zero where the texture is
  // piecewise constant.
  virtual Vec2 gradient(Vec2 uv) const {
    (void)uv;
    return {};
  }
};

class ConstantTexture final : public Texture {
 public:
  explicit ConstantTexture(Color c) : c_(c) {}
  Color eval(Vec2) const override { return c_; }
  float maxValue() const override { return maxComponent(c_); }
  float minValue() const override { return minComponent(c_); }
  float meanValue() const override { return (c_.x + c_.y + c_.z) / 3; }

 private:
  Color c_;
};

// Mitsuba 3's checkerboard: after to_uv, color0 where frac(u) > 1/2 and
// frac(v) > 1/2 agree, color1 elsewhere. Read as one number it is the other
// way round, as Mitsuba's eval_1 is (a checkerboard roughness or opacity
// takes color1 where its colour is color0): scenes made for Mitsuba render
// as they do there.
class CheckerboardTexture final : public Texture {
 public:
  CheckerboardTexture(Color c0, Color c1, Transform toUV) : c0_(c0), c1_(c1), toUV_(toUV) {}
  Color eval(Vec2 uv) const override;
  float evalScalar(Vec2 uv) const override;
  float maxValue() const override { return std::max(maxComponent(c0_), maxComponent(c1_)); }
  float minValue() const override { return std::min(minComponent(c0_), minComponent(c1_)); }
  float meanValue() const override { return (c0_.x + c0_.y + c0_.z + c1_.x + c1_.y + c1_.z) / 6; }

 private:
  bool firstColourAt(Vec2 uv) const;
  Color c0_, c1_;
  Transform toUV_;
};

std::shared_ptr<Texture> createCheckerboard(const PluginNode& node);
// Mitsuba 3's `rawconstant`: a float or vector `value` as it is. (Read as one
// number a vector is its luminance, where Mitsuba refuses it.)
std::shared_ptr<Texture> createRawConstant(const PluginNode& node);

// The texture table (textures/registry.cpp).
using TextureFactory = std::shared_ptr<Texture> (*)(const PluginNode& node);
const PluginTable<TextureFactory>& textureTable();
std::shared_ptr<Texture> createTexture(const PluginNode& node);
// Whether `owner` nests a <texture name="name">.
bool hasNestedTexture(const PluginNode& owner, const std::string& name);
// The parameter `name` of `owner`: a nested <texture name="name">, an <rgb> or
// <float> property, or `def` when absent.
std::shared_ptr<Texture> readTexture(const PluginNode& owner, const std::string& name, Color def);
// The same for an albedo, which must lie in [0, 1] (energy conservation),
// and for a factor that may not be negative (specular tints); each fails
// naming the parameter otherwise.
std::shared_ptr<Texture> readReflectanceTexture(const PluginNode& owner, const std::string& name,
                                                Color def);
std::shared_ptr<Texture> readNonNegativeTexture(const PluginNode& owner, const std::string& name,
                                                Color def);
// Fails at the first nested plugin that is not a <texture> named one of
// `names` (`what` is the plugin, for the message).
void allowOnlyTextures(const PluginNode& owner, std::initializer_list<const char*> names,
                       const std::string& what);

}  // namespace kiln
