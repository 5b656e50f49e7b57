#include "render/core/warp.h"

namespace kiln {

Vec2 squareToUniformDiskConcentric(Vec2 u) {
  const float ox = 2 * u.x - 1, oy = 2 * u.y - 1;
  if (ox == 0 && oy == 0) return {0, 0};
  float r, theta;
  if (std::abs(ox) > std::abs(oy)) {
    r = ox;
    theta = (kPi / 4) * (oy / ox);
  } else {
    r = oy;
    theta = kPi / 2 - (kPi / 4) * (ox / oy);
  }
  return {r * std::cos(theta), r * std::sin(theta)};
}

Vec3 squareToCosineHemisphere(Vec2 u) {
  const Vec2 d = squareToUniformDiskConcentric(u);
  const float z = std::sqrt(std::max(0.0f, 1 - d.x * d.x - d.y * d.y));
  return {d.x, d.y, z};
}

Vec3 squareToUniformHemisphere(Vec2 u) {
  const float z = u.x;
  const float r = std::sqrt(std::max(0.0f, 1 - z * z));
  const float phi = 2 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3 squareToUniformSphere(Vec2 u) {
  const float z = 1 - 2 * u.x;
  const float r = std::sqrt(std::max(0.0f, 1 - z * z));
  const float phi = 2 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3 squareToUniformCone(Vec2 u, double oneMinusCosThetaMax) {
  const double omc = double(u.x) * oneMinusCosThetaMax;
  const float r = float(std::sqrt(std::max(0.0, omc * (2 - omc))));
  const float phi = 2 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), float(1 - omc)};
}

float uniformConePdf(double oneMinusCosThetaMax) {
  return float(1 / (2 * kPi * oneMinusCosThetaMax));
}

Vec2 squareToUniformTriangle(Vec2 u) {
  const float su = std::sqrt(u.x);
  return {1 - su, u.y * su};
}

}  // namespace kiln
