#include "render/core/transform.h"

#include <cmath>

namespace kiln {

namespace {
using Mat = std::array<std::array<double, 4>, 4>;

Mat identity() {
  Mat r{};
  for (int i = 0; i < 4; ++i) r[i][i] = 1.0;
  return r;
}

Mat multiply(const Mat& a, const Mat& b) {
  Mat r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[i][k] * b[k][j];
      r[i][j] = s;
    }
  return r;
}

// Gauss-Jordan with partial pivoting; singular when a pivot is tiny relative to
// the matrix's scale.
std::optional<Mat> invert(const Mat& in) {
  Mat a = in, r = identity();
  double scale = 0;
  for (auto& row : in)
    for (double v : row) {
      if (!std::isfinite(v)) return std::nullopt;
      scale = std::max(scale, std::abs(v));
    }
  if (scale == 0) return std::nullopt;
  for (int c = 0; c < 4; ++c) {
    int piv = c;
    for (int i = c + 1; i < 4; ++i)
      if (std::abs(a[i][c]) > std::abs(a[piv][c])) piv = i;
    if (std::abs(a[piv][c]) < 1e-12 * scale) return std::nullopt;
    std::swap(a[c], a[piv]);
    std::swap(r[c], r[piv]);
    const double d = a[c][c];
    for (int j = 0; j < 4; ++j) {
      a[c][j] /= d;
      r[c][j] /= d;
    }
    for (int i = 0; i < 4; ++i) {
      if (i == c) continue;
      const double f = a[i][c];
      if (f == 0) continue;
      for (int j = 0; j < 4; ++j) {
        a[i][j] -= f * a[c][j];
        r[i][j] -= f * r[c][j];
      }
    }
  }
  return r;
}

Transform make(const Mat& m, const Mat& inv) {
  Transform t;
  t.m = m;
  t.inv = inv;
  return t;
}
}  // namespace

Transform::Transform() : m(identity()), inv(identity()) {}

std::optional<Transform> Transform::fromMatrix(const std::array<double, 16>& v) {
  Mat m{};
  for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = v[i];
  auto inv = invert(m);
  if (!inv) return std::nullopt;
  return make(m, *inv);
}

Transform Transform::translate(double x, double y, double z) {
  Mat m = identity(), inv = identity();
  m[0][3] = x, m[1][3] = y, m[2][3] = z;
  inv[0][3] = -x, inv[1][3] = -y, inv[2][3] = -z;
  return make(m, inv);
}

Transform Transform::scale(double x, double y, double z) {
  Mat m = identity(), inv = identity();
  m[0][0] = x, m[1][1] = y, m[2][2] = z;
  inv[0][0] = 1 / x, inv[1][1] = 1 / y, inv[2][2] = 1 / z;
  return make(m, inv);
}

Transform Transform::rotate(Vec3 axisF, double degrees) {
  double ax = axisF.x, ay = axisF.y, az = axisF.z;
  const double len = std::sqrt(ax * ax + ay * ay + az * az);
  ax /= len, ay /= len, az /= len;
  const double rad = degrees * M_PI / 180.0;
  const double s = std::sin(rad), c = std::cos(rad), omc = 1 - c;
  Mat m = identity();
  m[0][0] = ax * ax * omc + c;
  m[0][1] = ax * ay * omc - az * s;
  m[0][2] = ax * az * omc + ay * s;
  m[1][0] = ay * ax * omc + az * s;
  m[1][1] = ay * ay * omc + c;
  m[1][2] = ay * az * omc - ax * s;
  m[2][0] = az * ax * omc - ay * s;
  m[2][1] = az * ay * omc + ax * s;
  m[2][2] = az * az * omc + c;
  Mat inv = identity();  // a rotation's inverse is its transpose
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) inv[i][j] = m[j][i];
  return make(m, inv);
}

std::optional<Transform> Transform::lookAt(Vec3 origin, Vec3 target, Vec3 up) {
  double d[3] = {double(target.x) - origin.x, double(target.y) - origin.y,
                 double(target.z) - origin.z};
  double dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(dl > 0)) return std::nullopt;
  for (double& x : d) x /= dl;
  double u[3] = {up.x, up.y, up.z};
  double left[3] = {u[1] * d[2] - u[2] * d[1], u[2] * d[0] - u[0] * d[2],
                    u[0] * d[1] - u[1] * d[0]};
  double ll = std::sqrt(left[0] * left[0] + left[1] * left[1] + left[2] * left[2]);
  if (!(ll > 1e-12)) return std::nullopt;
  for (double& x : left) x /= ll;
  double nu[3] = {d[1] * left[2] - d[2] * left[1], d[2] * left[0] - d[0] * left[2],
                  d[0] * left[1] - d[1] * left[0]};
  std::array<double, 16> v = {left[0], nu[0], d[0], origin.x, left[1], nu[1], d[1], origin.y,
                              left[2], nu[2], d[2], origin.z, 0,       0,     0,    1};
  return fromMatrix(v);
}

Transform Transform::operator*(const Transform& o) const {
  return make(multiply(m, o.m), multiply(o.inv, inv));
}

Vec3 Transform::point(const Vec3& p) const {
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = m[i][0] * p.x + m[i][1] * p.y + m[i][2] * p.z + m[i][3];
  const double w = m[3][0] * p.x + m[3][1] * p.y + m[3][2] * p.z + m[3][3];
  return Vec3(float(r[0] / w), float(r[1] / w), float(r[2] / w));
}

Vec3 Transform::vector(const Vec3& v) const {
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = m[i][0] * v.x + m[i][1] * v.y + m[i][2] * v.z;
  return Vec3(float(r[0]), float(r[1]), float(r[2]));
}

Vec3 Transform::inverseVector(const Vec3& v) const {
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = inv[i][0] * v.x + inv[i][1] * v.y + inv[i][2] * v.z;
  return Vec3(float(r[0]), float(r[1]), float(r[2]));
}

Vec3 Transform::normal(const Vec3& n) const {
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = inv[0][i] * n.x + inv[1][i] * n.y + inv[2][i] * n.z;
  return Vec3(float(r[0]), float(r[1]), float(r[2]));
}

double Transform::determinant3x3() const {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

}  // namespace kiln
