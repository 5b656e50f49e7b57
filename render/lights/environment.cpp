#include "render/lights/environment.h"

#include <filesystem>

#include "render/core/error.h"
#include "render/core/warp.h"
#include "render/io/image_io.h"
#include "render/lights/emitter.h"
#include "render/scene/scene_xml.h"

namespace kiln {

float Environment::power() const {
  return kPi * kPi * std::max(radius_ * radius_, 1e-6f) * std::max(meanLuminance(), 1e-6f);
}

bool Environment::sampleLi(const Vec3&, float, Vec2 u, LightSample& out) const {
  float density;
  if (!sample(u, out.dir, density)) return false;
  out.infinite = true;
  out.light = nullptr;
  out.Le = Le(out.dir);
  out.pdf = density * pmf;
  return out.pdf > 0;
}

bool Environment::sampleLe(float, Vec2 uPos, Vec2 uDir, EmissionSample& out) const {
  Vec3 w;
  float density;
  if (!sample(uDir, w, density) || !(density > 0)) return false;
  const float R = std::max(1e-3f, radius_);
  const Vec2 d = squareToUniformDiskConcentric(uPos);
  out.p = centre_ + w * R + Frame(w).toWorld(Vec3(d.x * R, d.y * R, 0));
  out.n = -w;
  out.pError = Vec3(0);
  out.dir = -w;
  out.Le = Le(w);
  out.pdfPos = 1 / (double(kPi) * R * R);
  out.pdfDir = double(density) * pmf;
  out.light = nullptr;
  out.infinite = true;
  return out.pdfDir > 0;
}

bool ConstantEnvironment::sample(Vec2 u, Vec3& dir, float& pdf) const {
  dir = squareToUniformSphere(u);
  pdf = kInv4Pi;
  return true;
}

namespace {

// The mean over [t0, t1] of the hat max(0, 1 - |t - j|).
double hatMean(int j, double t0, double t1) {
  const auto G = [](double s) { return s - (s < 0 ? -1 : 1) * s * s / 2; };
  const double s0 = std::clamp(t0 - j, -1.0, 1.0), s1 = std::clamp(t1 - j, -1.0, 1.0);
  return (G(s1) - G(s0)) / (t1 - t0);
}

}  // namespace

EnvironmentMap::EnvironmentMap(std::vector<float> rgb, int width, int height,
                               const Transform& toWorld)
    : rgb_(std::move(rgb)), w_(width), h_(height), toWorld_(toWorld) {
  rowCdf_.assign(size_t(h_), 0);
  colCdf_.assign(size_t(w_) * h_, 0);
  pixelPdf_.assign(size_t(w_) * h_, 0);
  // Each sampling cell (texel x, y of the uv grid) weighs the mean of the
  // interpolated luminance over it, times sin(theta): positive wherever Le
  // is, and proportional to it up to the variation within a cell. Along phi
  // a cell is its texel's footprint, whose mean takes 1/8, 3/4, 1/8 of the
  // texel and its neighbours; along theta the rows' hats are integrated.
  std::vector<float> lum(size_t(w_) * h_);
  for (size_t i = 0; i < lum.size(); ++i)
    lum[i] = std::max(0.0f, luminance(Color(rgb_[3 * i], rgb_[3 * i + 1], rgb_[3 * i + 2])));
  std::vector<double> weight(size_t(w_) * h_);
  double total = 0;
  for (int y = 0; y < h_; ++y) {
    const double sinT = std::sin(kPi * (y + 0.5) / h_);
    const double t0 = double(y) * (h_ - 1) / h_, t1 = double(y + 1) * (h_ - 1) / h_;
    std::vector<std::pair<int, double>> rows;
    if (h_ == 1) {
      rows.push_back({0, 1.0});
    } else {
      for (int j = int(std::floor(t0)); j <= int(std::ceil(t1)) && j < h_; ++j)
        if (const double m = hatMean(j, t0, t1); m > 0) rows.push_back({j, m});
    }
    for (int x = 0; x < w_; ++x) {
      double mean = 0;
      for (const auto& [j, wj] : rows) {
        const float* row = &lum[size_t(j) * w_];
        mean += wj * (0.125 * row[(x + w_ - 1) % w_] + 0.75 * row[x] + 0.125 * row[(x + 1) % w_]);
      }
      weight[size_t(y) * w_ + x] = mean * sinT;
      total += mean * sinT;
    }
  }
  // Mean over the sphere: the sin-weighted average (the pixel solid angles).
  double sinSum = 0;
  for (int y = 0; y < h_; ++y) sinSum += std::sin(kPi * (y + 0.5) / h_) * w_;
  meanLum_ = float(total / sinSum);
  if (!(total > 0)) {  // a black map: sample uniformly, it emits nothing anyway
    for (double& v : weight) v = 1;
    total = double(w_) * h_;
  }
  double acc = 0;
  for (int y = 0; y < h_; ++y) {
    double row = 0;
    for (int x = 0; x < w_; ++x) {
      row += weight[size_t(y) * w_ + x];
      colCdf_[size_t(y) * w_ + x] = float(row);
    }
    for (int x = 0; x < w_; ++x)
      colCdf_[size_t(y) * w_ + x] =
          row > 0 ? float(colCdf_[size_t(y) * w_ + x] / row) : float(x + 1) / w_;
    acc += row;
    rowCdf_[size_t(y)] = float(acc / total);
  }
  for (size_t i = 0; i < weight.size(); ++i)
    pixelPdf_[i] = float(weight[i] / total * double(w_) * h_);
}

Vec2 EnvironmentMap::directionToUV(const Vec3& dir) const {
  const Vec3 d = normalize(toWorld_.inverseVector(dir));
  float u = std::atan2(d.x, -d.z) * kInv2Pi;
  u -= std::floor(u);
  const float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) * kInvPi;
  return {u, v};
}

Vec3 EnvironmentMap::uvToDirection(Vec2 uv) const {
  const float phi = 2 * kPi * uv.x, theta = kPi * uv.y;
  const Vec3 d(std::sin(phi) * std::sin(theta), std::cos(theta), -std::cos(phi) * std::sin(theta));
  return normalize(toWorld_.vector(d));
}

Color EnvironmentMap::texel(int x, int y) const {
  x %= w_;
  if (x < 0) x += w_;
  y = std::clamp(y, 0, h_ - 1);
  const float* p = &rgb_[(size_t(y) * w_ + x) * 3];
  return {p[0], p[1], p[2]};
}

Color EnvironmentMap::Le(const Vec3& dir) const {
  const Vec2 uv = directionToUV(dir);
  // Mitsuba 3's lookup: texel centres along phi (periodic), rows from pole
  // to pole along theta (row y at v = y / (h - 1)).
  const float px = uv.x * float(w_) - 0.5f, py = uv.y * float(h_ - 1);
  const int x0 = int(std::floor(px)), y0 = int(std::floor(py));
  const float fx = px - float(x0), fy = py - float(y0);
  return (texel(x0, y0) * (1 - fx) + texel(x0 + 1, y0) * fx) * (1 - fy) +
         (texel(x0, y0 + 1) * (1 - fx) + texel(x0 + 1, y0 + 1) * fx) * fy;
}

bool EnvironmentMap::sample(Vec2 u, Vec3& dir, float& pdf) const {
  const int y = std::min(
      h_ - 1, int(std::upper_bound(rowCdf_.begin(), rowCdf_.end(), u.y) - rowCdf_.begin()));
  const float r0 = y > 0 ? rowCdf_[size_t(y - 1)] : 0, r1 = rowCdf_[size_t(y)];
  const float fy = r1 > r0 ? (u.y - r0) / (r1 - r0) : 0.5f;
  const float* row = &colCdf_[size_t(y) * w_];
  const int x = std::min(w_ - 1, int(std::upper_bound(row, row + w_, u.x) - row));
  const float c0 = x > 0 ? row[x - 1] : 0, c1 = row[x];
  const float fx = c1 > c0 ? (u.x - c0) / (c1 - c0) : 0.5f;
  const Vec2 uv{(x + std::clamp(fx, 0.0f, 0.9999f)) / w_, (y + std::clamp(fy, 0.0f, 0.9999f)) / h_};
  dir = uvToDirection(uv);
  const float sinT = std::sin(kPi * uv.y);
  if (!(sinT > 0)) return false;
  pdf = pixelPdf_[size_t(y) * w_ + x] / (2 * kPi * kPi * sinT);
  return pdf > 0;
}

float EnvironmentMap::pdf(const Vec3& dir) const {
  const Vec2 uv = directionToUV(dir);
  const int x = std::min(w_ - 1, int(uv.x * w_)), y = std::min(h_ - 1, int(uv.y * h_));
  const float sinT = std::sin(kPi * uv.y);
  if (!(sinT > 0)) return 0;
  return pixelPdf_[size_t(y) * w_ + x] / (2 * kPi * kPi * sinT);
}

std::unique_ptr<Light> createConstantEnvironment(const PluginNode& node, const EmitterContext&) {
  return std::make_unique<ConstantEnvironment>(readEmission(node, "radiance"));
}

std::unique_ptr<Light> createEnvironmentMap(const PluginNode& node, const EmitterContext& ctx) {
  const std::filesystem::path path = node.filePath("filename", "environment map", ctx.directory);
  const Property* fp = node.find("filename");
  const float scale = float(node.getFloat("scale", 1.0));
  if (!(scale >= 0) || !std::isfinite(scale)) node.fail("scale must be finite and non-negative");
  Image img;
  try {
    img = readImage(path.string());
  } catch (const Error& e) {
    node.fail(*fp, std::string("cannot use the environment map: ") + e.what());
  }
  const int c0 = img.channel("R") >= 0 ? img.channel("R") : 0;
  const bool grey = img.channels.size() < 3 && img.channel("G") < 0;
  const int cg = grey ? c0 : (img.channel("G") >= 0 ? img.channel("G") : 1);
  const int cb = grey ? c0 : (img.channel("B") >= 0 ? img.channel("B") : 2);
  std::vector<float> rgb(size_t(img.width) * img.height * 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float v[3] = {img.at(x, y, c0), img.at(x, y, cg), img.at(x, y, cb)};
      for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(v[c]) || v[c] < 0)
          node.fail(*fp, path.string() + " holds a negative or non-finite pixel at " +
                             std::to_string(x) + "," + std::to_string(y));
        rgb[(size_t(y) * img.width + x) * 3 + c] = v[c] * scale;
      }
    }
  return std::make_unique<EnvironmentMap>(std::move(rgb), img.width, img.height,
                                          node.getTransform("to_world"));
}

}  // namespace kiln
