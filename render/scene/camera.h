// Mitsuba's `perspective` sensor: a pinhole looking down local +z, with +x to
// the left of the image and +y up, placed by `to_world`.
#pragma once

#include <string>

#include "render/core/math.h"
#include "render/core/transform.h"

namespace kiln {

class PluginNode;

// A field of view as Mitsuba's projective plugins give it: `fov` along
// `fov_axis`, or else from `focal_length` in 35 mm film units (default
// 50mm), which sets the diagonal fov of a 36 x 24 mm frame, applied to the
// image's own diagonal. Fails with the node's line on anything else.
struct FieldOfView {
  float degrees;
  std::string axis;  // x, y, diagonal, smaller or larger
};
FieldOfView readFieldOfView(const PluginNode& node);
// tan of the half angles along x and y of a width x height image.
void fieldOfViewTangents(const FieldOfView& fov, int width, int height, float& tanX, float& tanY);

class PerspectiveCamera {
 public:
  PerspectiveCamera() = default;
  // fovAxis: x, y, diagonal, smaller or larger (Mitsuba's names).
  PerspectiveCamera(const Transform& toWorld, float fovDegrees, const std::string& fovAxis,
                    int width, int height, float nearClip, float farClip);
  // (fx, fy) in pixels from the image's top-left corner.
  Ray generateRay(float fx, float fy) const;
  const Vec3& position() const { return origin_; }
  // The inverse of generateRay: the film position (fx, fy) that sees p, or
  // false when p lies behind the camera.
  bool project(const Vec3& p, float& fx, float& fy) const;
  // The angle one pixel spans at the image centre: a pinhole's ray
  // differential, so a hit at distance t sees a pixel about t times this wide.
  float pixelAngle() const { return 2 * tanY_ / float(height_); }
  // The unit view axis and the area of the image plane at unit distance
  // along it: a pinhole's importance is 1 / (area cos^4) per unit film area
  // (light tracing, bidirectional connections).
  Vec3 viewAxis() const { return normalize(axisZ_); }
  float filmPlaneArea() const { return 4 * tanX_ * tanY_; }

 private:
  Vec3 axisX_, axisY_, axisZ_;  // to_world's linear part in float, per column
  Vec3 origin_;
  float tanX_ = 1, tanY_ = 1;
  int width_ = 1, height_ = 1;
  float near_ = 1e-2f, far_ = 1e4f;
};

}  // namespace kiln
