// Small linear-algebra types for the renderer. Float for per-ray work (it is what
// Embree traces in); the scene transforms are composed in double (transform.h).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace kiln {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInv2Pi = 0.15915494309189533577f;
inline constexpr float kInv4Pi = 0.07957747154594766788f;

struct Vec3 {
  float x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit Vec3(float v) : x(v), y(v), z(v) {}
  constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator*(const Vec3& o) const { return {x * o.x, y * o.y, z * o.z}; }
  constexpr Vec3 operator/(const Vec3& o) const { return {x / o.x, y / o.y, z / o.z}; }
  constexpr Vec3 operator*(float s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator/(float s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  Vec3& operator*=(const Vec3& o) {
    x *= o.x;
    y *= o.y;
    z *= o.z;
    return *this;
  }
  Vec3& operator*=(float s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  Vec3& operator/=(float s) {
    x /= s;
    y /= s;
    z /= s;
    return *this;
  }
  constexpr bool operator==(const Vec3& o) const = default;
};

// RGB radiance and reflectance share the vector type; the alias documents intent.
using Color = Vec3;

constexpr Vec3 operator*(float s, const Vec3& v) {
  return v * s;
}
constexpr float dot(const Vec3& a, const Vec3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(const Vec3& v) {
  return std::sqrt(dot(v, v));
}
inline float lengthSquared(const Vec3& v) {
  return dot(v, v);
}
inline Vec3 normalize(const Vec3& v) {
  return v / length(v);
}
inline float maxComponent(const Vec3& v) {
  return std::max(v.x, std::max(v.y, v.z));
}
inline float minComponent(const Vec3& v) {
  return std::min(v.x, std::min(v.y, v.z));
}
inline Vec3 vmin(const Vec3& a, const Vec3& b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
inline Vec3 vmax(const Vec3& a, const Vec3& b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
inline bool isBlack(const Color& c) {
  return c.x == 0 && c.y == 0 && c.z == 0;
}
inline bool isFinite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
// The next float above (below) a finite x, as std::nextafter(x, +-INFINITY)
// gives it; inline, because libm's is a call on the ray-spawning path.
inline float nextFloatUp(float x) {
  if (std::isinf(x) && x > 0) return x;
  if (x == 0) return 0x1p-149f;
  const uint32_t b = std::bit_cast<uint32_t>(x);
  return std::bit_cast<float>(x > 0 ? b + 1 : b - 1);
}
inline float nextFloatDown(float x) {
  return -nextFloatUp(-x);
}
// Rec. 709 luminance: used for light selection and tone-aware heuristics.
inline float luminance(const Color& c) {
  return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

struct Vec2 {
  float x = 0, y = 0;
};

// Orthonormal basis around a unit normal (Duff et al. 2017: branchless, no
// singularity at the poles).
struct Frame {
  Vec3 s, t, n;
  Frame() = default;
  Frame(const Vec3& s_, const Vec3& t_, const Vec3& n_) : s(s_), t(t_), n(n_) {}
  explicit Frame(const Vec3& normal) : n(normal) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float b = n.x * n.y * a;
    s = Vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    t = Vec3(b, sign + n.y * n.y * a, -n.y);
  }
  // The frame about `normal` whose s is `tangent` made orthogonal to it, or
  // Frame(normal) where the tangent is degenerate or parallel to it.
  Frame(const Vec3& normal, const Vec3& tangent) : Frame(normal) {
    const Vec3 s2 = tangent - normal * dot(normal, tangent);
    const float len = length(s2);
    if (!(len > 0) || !std::isfinite(len)) return;
    s = s2 / len;
    t = cross(normal, s);
  }
  Vec3 toLocal(const Vec3& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3 toWorld(const Vec3& v) const { return s * v.x + t * v.y + n * v.z; }
};

struct Ray {
  Vec3 o, d;
  float tmax = INFINITY;
};

}  // namespace kiln
