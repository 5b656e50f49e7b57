#include "render/scene/camera.h"

#include <stdexcept>

#include "render/core/error.h"
#include "render/scene/scene_xml.h"

namespace kiln {

PerspectiveCamera::PerspectiveCamera(const Transform& toWorld, float fovDegrees,
                                     const std::string& fovAxis, int width, int height,
                                     float nearClip, float farClip)
    : width_(width), height_(height), near_(nearClip), far_(farClip) {
  origin_ = toWorld.point(Vec3(0));
  axisX_ = toWorld.vector(Vec3(1, 0, 0));
  axisY_ = toWorld.vector(Vec3(0, 1, 0));
  axisZ_ = toWorld.vector(Vec3(0, 0, 1));
  fieldOfViewTangents(FieldOfView{fovDegrees, fovAxis}, width, height, tanX_, tanY_);
}

void fieldOfViewTangents(const FieldOfView& fov, int width, int height, float& tanX, float& tanY) {
  const float t = std::tan(fov.degrees * kPi / 360.0f);
  const float aspect = float(width) / float(height);
  // Mitsuba measures the fov along one axis and derives the other by aspect.
  std::string axis = fov.axis;
  if (axis == "smaller") axis = width <= height ? "x" : "y";
  if (axis == "larger") axis = width >= height ? "x" : "y";
  if (axis == "x") {
    tanX = t;
    tanY = t / aspect;
  } else if (axis == "y") {
    tanY = t;
    tanX = t * aspect;
  } else if (axis == "diagonal") {
    const float diag = std::sqrt(1 + 1 / (aspect * aspect));
    tanX = t / diag;
    tanY = tanX / aspect;
  } else {
    throw Error("fov_axis \"" + fov.axis + "\" is not x, y, diagonal, smaller or larger");
  }
}

FieldOfView readFieldOfView(const PluginNode& node) {
  // Mitsuba reads fov_axis only with a fov.
  const std::string givenAxis = node.getString("fov_axis", "x");
  FieldOfView fov{0, "diagonal"};
  if (node.has("fov")) {
    if (node.has("focal_length")) node.fail("give either fov or focal_length, not both");
    fov.degrees = float(node.getFloat("fov", 0));
    fov.axis = givenAxis;
  } else {
    std::string f = node.getString("focal_length", "50mm");
    if (f.size() > 2 && f.ends_with("mm")) f.resize(f.size() - 2);
    char* end = nullptr;
    const double mm = std::strtod(f.c_str(), &end);
    if (f.empty() || *end != '\0' || !(mm > 0))
      node.fail("focal_length must be a positive length like \"35mm\"");
    fov.degrees = float(2 * std::atan(std::sqrt(36.0 * 36.0 + 24.0 * 24.0) / (2 * mm)) * 180 / kPi);
  }
  if (!(fov.degrees > 0 && fov.degrees < 180))
    node.fail("fov must lie strictly between 0 and 180 degrees");
  if (fov.axis != "x" && fov.axis != "y" && fov.axis != "diagonal" && fov.axis != "smaller" &&
      fov.axis != "larger")
    node.fail("fov_axis must be x, y, diagonal, smaller or larger");
  return fov;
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
