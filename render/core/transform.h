// Affine transforms as Mitsuba's `to_world`: 4x4 matrices composed in double so
// long chains of rotate/scale/translate stay exact enough, applied in float.
#pragma once

#include <array>
#include <optional>

#include "render/core/math.h"

namespace kiln {

struct Transform {
  std::array<std::array<double, 4>, 4> m{};  // row-major, column vectors
  std::array<std::array<double, 4>, 4> inv{};

  Transform();  // identity
  // Returns nullopt when the matrix is singular or holds a NaN/Inf.
  static std::optional<Transform> fromMatrix(const std::array<double, 16>& rowMajor);
  static Transform translate(double x, double y, double z);
  static Transform scale(double x, double y, double z);
  // Rotation by angle degrees about axis (need not be normalised, must be non-zero).
  static Transform rotate(Vec3 axis, double degrees);
  // Mitsuba's lookat: local +z looks at target, +y is up, +x is left = up x dir.
  static std::optional<Transform> lookAt(Vec3 origin, Vec3 target, Vec3 up);

  Transform operator*(const Transform& o) const;  // (this * o)(x) = this(o(x))

  Vec3 point(const Vec3& p) const;
  Vec3 vector(const Vec3& v) const;
  Vec3 normal(const Vec3& n) const;  // by the inverse transpose, not normalised
  Vec3 inverseVector(const Vec3& v) const;
  double determinant3x3() const;
};

}  // namespace kiln
