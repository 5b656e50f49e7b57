// Mitsuba's `mask`: the nested BSDF where the surface is, nothing where it is
// not, with the probability `opacity` (a texture's luminance, or a number)
// that it is there. Kiln applies it where rays meet the shape, not in the
// BSDF: every ray (camera, shadow, light subpath, cache) is alpha-tested by
// an Embree filter (render/shapes/shape.cpp), so cut-out leaves cast
// cut-out shadows and next event estimation sees through them. A hit that
// survives the test shades with the nested BSDF alone.
#pragma once

#include <memory>
#include <utility>

#include "render/bsdfs/nested.h"

namespace kiln {

class MaskBSDF final : public NestedBSDF {
 public:
  MaskBSDF(std::shared_ptr<BSDF> nested, std::shared_ptr<Texture> opacity)
      : NestedBSDF(std::move(nested)), opacity_(std::move(opacity)) {}
  const Texture* opacity() const override { return opacity_.get(); }

 private:
  std::shared_ptr<Texture> opacity_;
};

std::shared_ptr<BSDF> createMask(const PluginNode& node);

}  // namespace kiln
