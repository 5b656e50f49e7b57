// Mitsuba's `projector`: a pinhole that projects an image, the reciprocal of
// the perspective camera (the same fov, fov_axis and focal_length, the
// aspect ratio of the image). A direction with local coordinates (x, y, z)
// (by the inverse of to_world, which must be a rotation and a translation)
// sees the image at uv = (1/2 - x / (2 z tan_x), 1/2 - y / (2 z tan_y)), the
// camera's own mapping, and the radiant intensity there is
// pi scale irradiance(uv) / cos^3(theta), so that the image lands on the
// plane z = 1 as irradiance pi scale irradiance(uv), as in Mitsuba. Light
// subpaths leave it uniformly over that plane's image rectangle.
#pragma once

#include <memory>

#include "render/core/math.h"
#include "render/lights/point_light.h"
#include "render/textures/texture.h"

namespace kiln {

class ProjectorLight final : public PointLight {
 public:
  // `axes`: the world directions of the local x, y, z; tanX, tanY: the
  // half-angles' tangents of the image rectangle on z = 1.
  ProjectorLight(const Vec3& position, const Frame& axes, float tanX, float tanY,
                 std::shared_ptr<const Texture> irradiance, float scale);
  double pdfEmitDir(const Vec3& w) const override;

 protected:
  Color falloff(const Vec3& w) const override;
  Vec3 sampleDirection(Vec2 u, double& pdf) const override;
  double weightedSolidAngle() const override;

 private:
  // The point of the plane z = 1 that w crosses (false outside the image).
  bool onImagePlane(const Vec3& w, float& px, float& py, float& cosTheta) const;
  Frame axes_;
  float tanX_, tanY_;
  std::shared_ptr<const Texture> irradiance_;
  float scale_;
};

}  // namespace kiln
