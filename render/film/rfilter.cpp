#include "render/film/rfilter.h"

#include "render/core/error.h"
#include "render/scene/scene_xml.h"

namespace kiln {

namespace {
// Inverse CDF of the tent on [-r, r].
float sampleTent(float u, float r) {
  if (u < 0.5f) return r * (std::sqrt(2 * u) - 1);
  return r * (1 - std::sqrt(2 - 2 * u));
}

// Inverse normal CDF (Acklam's rational approximation, |rel err| < 1.2e-9),
// truncated to +-4 sigma as Mitsuba's gaussian filter is.
float inverseNormal(float uf) {
  double u = std::clamp(double(uf), 3.2e-5, 1 - 3.2e-5);
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double pl = 0.02425;
  double x;
  if (u < pl) {
    const double q = std::sqrt(-2 * std::log(u));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (u <= 1 - pl) {
    const double q = u - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - u));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  return float(std::clamp(x, -4.0, 4.0));
}
}  // namespace

std::string PixelFilter::name() const {
  switch (kind) {
    case Kind::Box:
      return "box";
    case Kind::Tent:
      return "tent";
    case Kind::Gaussian:
      return "gaussian";
  }
  return "?";
}

Vec2 PixelFilter::sample(Vec2 u) const {
  switch (kind) {
    case Kind::Box:
      return {(2 * u.x - 1) * radius, (2 * u.y - 1) * radius};
    case Kind::Tent:
      return {sampleTent(u.x, radius), sampleTent(u.y, radius)};
    case Kind::Gaussian:
      return {inverseNormal(u.x) * stddev, inverseNormal(u.y) * stddev};
  }
  return {0, 0};
}

float PixelFilter::density(Vec2 o) const {
  switch (kind) {
    case Kind::Box:
      return std::abs(o.x) <= radius && std::abs(o.y) <= radius ? 1 / (4 * radius * radius) : 0;
    case Kind::Tent: {
      const float ax = std::max(0.0f, radius - std::abs(o.x)),
                  ay = std::max(0.0f, radius - std::abs(o.y));
      return ax * ay / (radius * radius * radius * radius);
    }
    case Kind::Gaussian: {
      if (std::abs(o.x) > 4 * stddev || std::abs(o.y) > 4 * stddev) return 0;
      const float s2 = stddev * stddev;
      return std::exp(-(o.x * o.x + o.y * o.y) / (2 * s2)) / (2 * kPi * s2);
    }
  }
  return 0;
}

float PixelFilter::supportRadius() const {
  return kind == Kind::Gaussian ? 4 * stddev : radius;
}

namespace {
PixelFilter withKind(PixelFilter::Kind kind, float radius) {
  PixelFilter f;
  f.kind = kind;
  f.radius = radius;
  return f;
}
}  // namespace

const PluginTable<PixelFilterFactory>& pixelFilterTable() {
  static const PluginTable<PixelFilterFactory> table(
      "pixel filter", {
                          {{"box",
                            "uniform over the pixel",
                            {{"radius", "float", "0.5", "> 0", "half-width in pixels"}}},
                           [] { return withKind(PixelFilter::Kind::Box, 0.5f); }},
                          {{"tent",
                            "a separable triangle",
                            {{"radius", "float", "1", "> 0", "support radius in pixels"}}},
                           [] { return withKind(PixelFilter::Kind::Tent, 1.0f); }},
                          {{"gaussian",
                            "a Gaussian truncated at 4 standard deviations (Mitsuba's default)",
                            {{"stddev", "float", "0.5", "> 0", "standard deviation in pixels"}}},
                           [] { return withKind(PixelFilter::Kind::Gaussian, 0.5f); }},
                      });
  return table;
}

PixelFilter pixelFilterByName(const std::string& name) {
  return pixelFilterTable().find(name).create();
}

PixelFilter createPixelFilter(const PluginNode& node) {
  PixelFilter f = pixelFilterTable().find(node.type, node.file, node.line).create();
  if (f.kind == PixelFilter::Kind::Gaussian) {
    f.stddev = float(node.getFloat("stddev", 0.5));
    if (!(f.stddev > 0)) node.fail("stddev must be positive");
  } else {
    f.radius = float(node.getFloat("radius", f.radius));
    if (!(f.radius > 0)) node.fail("radius must be positive");
  }
  node.checkAllRead();
  return f;
}

}  // namespace kiln
