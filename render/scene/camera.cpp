#include "render/scene/camera.h"

#include <stdexcept>

#include "render/core/error.h"

namespace kiln {

PerspectiveCamera::PerspectiveCamera(const Transform& toWorld, float fovDegrees,
                                     const std::string& fovAxis, int width, int height,
                                     float nearClip, float farClip)
    : width_(width), height_(height), near_(nearClip), far_(farClip) {
  origin_ = toWorld.point(Vec3(0));
  axisX_ = toWorld.vector(Vec3(1, 0, 0));
  axisY_ = toWorld.vector(Vec3(0, 1, 0));
  axisZ_ = toWorld.vector(Vec3(0, 0, 1));
  const float t = std::tan(fovDegrees * kPi / 360.0f);
  const float aspect = float(width) / float(height);
  // Mitsuba measures the fov along one axis and derives the other by aspect.
  std::string axis = fovAxis;
  if (axis == "smaller") axis = width <= height ? "x" : "y";
  if (axis == "larger") axis = width >= height ? "x" : "y";
  if (axis == "x") {
    tanX_ = t;
    tanY_ = t / aspect;
  } else if (axis == "y") {
    tanY_ = t;
    tanX_ = t * aspect;
  } else if (axis == "diagonal") {
    const float diag = std::sqrt(1 + 1 / (aspect * aspect));
    tanX_ = t / diag;
    tanY_ = tanX_ / aspect;
  } else {
    throw Error("fov_axis \"" + fovAxis + "\" is not x, y, diagonal, smaller or larger");
  }
}

Ray PerspectiveCamera::generateRay(float fx, float fy) const {
  const float sx = fx / float(width_), sy = fy / float(height_);
  Ray r;
  const Vec3 dir = axisX_ * (tanX_ * (1 - 2 * sx)) + axisY_ * (tanY_ * (1 - 2 * sy)) + axisZ_;
  const float len = length(dir);
  r.d = dir / len;
  // Clip planes are perpendicular to the view axis: a ray with local z = 1
  // reaches them at near_ and far_ times its length.
  r.o = origin_ + r.d * (near_ * len);
  r.tmax = (far_ - near_) * len;
  return r;
}

bool PerspectiveCamera::project(const Vec3& p, float& fx, float& fy) const {
  // Solve p - origin = a axisX + b axisY + c axisZ by Cramer's rule (the axes
  // need not be orthonormal: to_world may scale).
  const Vec3 d = p - origin_;
  const float det = dot(axisX_, cross(axisY_, axisZ_));
  if (det == 0) return false;
  const float a = dot(d, cross(axisY_, axisZ_)) / det;
  const float b = dot(axisX_, cross(d, axisZ_)) / det;
  const float c = dot(axisX_, cross(axisY_, d)) / det;
  if (!(c > 0)) return false;
  fx = 0.5f * (1 - a / (c * tanX_)) * float(width_);
  fy = 0.5f * (1 - b / (c * tanY_)) * float(height_);
  return true;
}

}  // namespace kiln
