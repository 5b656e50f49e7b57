#include "render/textures/bitmap.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>

#include <Imath/half.h>

#include "render/core/error.h"
#include "render/io/image_decoder.h"
#include "render/scene/scene_xml.h"

namespace kiln {

namespace {

float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// floor(x) as a texel index, kept inside int's range for any finite x.
int texelIndex(float x) {
  return int(std::clamp(std::floor(x), -2e9f, 2e9f));
}

int wrapIndex(int i, int n, BitmapTexture::Wrap mode) {
  switch (mode) {
    case BitmapTexture::Wrap::Repeat:
      i %= n;
      return i < 0 ? i + n : i;
    case BitmapTexture::Wrap::Mirror: {
      int j = i % (2 * n);
      if (j < 0) j += 2 * n;
      return j < n ? j : 2 * n - 1 - j;
    }
    case BitmapTexture::Wrap::Clamp:
      break;
  }
  return std::clamp(i, 0, n - 1);
}

// Linear values of the 256 byte values, sRGB-decoded or not.
const std::array<float, 256>& byteTable(bool srgb) {
  static const auto make = [](bool decode) {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[size_t(i)] = decode ? srgbToLinear(i / 255.0f) : i / 255.0f;
    return t;
  };
  static const std::array<float, 256> encoded = make(true), linear = make(false);
  return srgb ? encoded : linear;
}

std::shared_ptr<Texels> decode(const std::string& path, bool raw, TexelFormat format) {
  DecodedImage img = decodeImageFile(path, true);
  auto t = std::make_shared<Texels>();
  t->width = img.width;
  t->height = img.height;
  // Grey (and grey+alpha) images keep one channel; alpha is dropped.
  const int nc = int(img.channels.size());
  t->channels = nc < 3 ? 1 : 3;
  const int keep = t->channels;
  const size_t count = size_t(img.width) * img.height;
  // Integer images hold display-referred (sRGB) values; float images are linear.
  const bool is8 = img.type == DecodedImage::Type::UInt8;
  const bool srgb = !raw && img.type != DecodedImage::Type::Float;
  const auto compact = [&](auto& all, auto& out) {
    out.resize(count * size_t(keep));
    for (size_t i = 0; i < count; ++i)
      for (int k = 0; k < keep; ++k) out[i * keep + k] = all[i * nc + k];
  };
  const auto where = [&](size_t i) {
    return path + ": texel (" + std::to_string(i / keep % img.width) + ", " +
           std::to_string(i / keep / img.width) + ")";
  };
  if (is8) {
    compact(img.bytes, t->bytes);
    t->byteToLinear = byteTable(srgb).data();
  } else {
    compact(img.values, t->values);
    for (size_t i = 0; i < t->values.size(); ++i)
      if (!std::isfinite(t->values[i])) throw Error(where(i) + " is not a finite number");
    if (format == TexelFormat::UInt8) {
      // The values as they are encoded (sRGB for integer images), in bytes.
      t->bytes.resize(t->values.size());
      for (size_t i = 0; i < t->values.size(); ++i)
        t->bytes[i] = uint8_t(std::lround(std::clamp(t->values[i], 0.0f, 1.0f) * 255));
      t->values.clear();
      t->byteToLinear = byteTable(srgb).data();
    } else if (srgb) {
      for (float& v : t->values) v = srgbToLinear(v);
    }
  }
  if (!t->bytes.empty() && (format == TexelFormat::Variant || format == TexelFormat::Float16)) {
    t->values.resize(t->bytes.size());
    for (size_t i = 0; i < t->bytes.size(); ++i) t->values[i] = t->byteToLinear[t->bytes[i]];
    t->bytes.clear();
  }
  if (format == TexelFormat::Float16)
    for (size_t i = 0; i < t->values.size(); ++i) {
      float& v = t->values[i];
      if (std::abs(v) > HALF_MAX)
        throw Error(where(i) + " exceeds half precision's range (65504); use format=\"variant\"");
      v = float(half(v));
    }
  double sum[3] = {0, 0, 0};
  for (size_t i = 0; i < count; ++i) {
    const Color c = t->at(i);
    for (int k = 0; k < 3; ++k) sum[k] += c[k];
    t->lo = vmin(t->lo, c);
    t->hi = vmax(t->hi, c);
  }
  t->mean = Color(float(sum[0] / count), float(sum[1] / count), float(sum[2] / count));
  return t;
}

}  // namespace

std::shared_ptr<const Texels> loadTexels(const std::string& path, bool raw, TexelFormat format) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto stamp = fs::last_write_time(path, ec);
  if (ec) throw Error(path + ": cannot read the image (" + ec.message() + ")");
  // Keyed by what identifies the decoded content; a file rewritten in the
  // same process is decoded again.
  const std::string key = fs::absolute(path).lexically_normal().string() + (raw ? "|raw|" : "|") +
                          std::to_string(int(format)) + "|" + std::to_string(size) + "|" +
                          std::to_string(stamp.time_since_epoch().count());
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const Texels>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto hit = cache[key].lock()) return hit;
  std::shared_ptr<const Texels> t = decode(path, raw, format);
  cache[key] = t;
  return t;
}

Color Texels::at(size_t i) const {
  if (!bytes.empty()) {
    const float* table = byteToLinear;
    if (channels == 1) return Color(table[bytes[i]]);
    const uint8_t* b = &bytes[3 * i];
    return Color(table[b[0]], table[b[1]], table[b[2]]);
  }
  if (channels == 1) return Color(values[i]);
  return Color(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
}

BitmapTexture::BitmapTexture(std::shared_ptr<const Texels> texels, Filter filter, Wrap wrap,
                             Transform toUV)
    : t_(std::move(texels)), filter_(filter), wrap_(wrap), toUV_(toUV) {}

Color BitmapTexture::texel(int x, int y) const {
  x = wrapIndex(x, t_->width, wrap_);
  y = wrapIndex(y, t_->height, wrap_);
  return t_->at(size_t(y) * t_->width + x);
}

void BitmapTexture::footprint(Vec2 st, int& x0, int& y0, float& fx, float& fy) const {
  const float px = st.x * float(t_->width) - 0.5f, py = st.y * float(t_->height) - 0.5f;
  x0 = texelIndex(px);
  y0 = texelIndex(py);
  fx = px - std::floor(px);
  fy = py - std::floor(py);
}

Color BitmapTexture::eval(Vec2 uv) const {
  const Vec3 s = toUV_.point(Vec3(uv.x, uv.y, 0));
  if (!std::isfinite(s.x) || !std::isfinite(s.y)) return Color(0);
  if (filter_ == Filter::Nearest)
    return texel(texelIndex(s.x * float(t_->width)), texelIndex(s.y * float(t_->height)));
  int x0, y0;
  float fx, fy;
  footprint({s.x, s.y}, x0, y0, fx, fy);
  return (texel(x0, y0) * (1 - fx) + texel(x0 + 1, y0) * fx) * (1 - fy) +
         (texel(x0, y0 + 1) * (1 - fx) + texel(x0 + 1, y0 + 1) * fx) * fy;
}

Vec2 BitmapTexture::gradient(Vec2 uv) const {
  // A nearest lookup is flat almost everywhere.
  if (filter_ == Filter::Nearest) return {};
  const Vec3 s = toUV_.point(Vec3(uv.x, uv.y, 0));
  if (!std::isfinite(s.x) || !std::isfinite(s.y)) return {};
  int x0, y0;
  float fx, fy;
  footprint({s.x, s.y}, x0, y0, fx, fy);
  const float f00 = luminance(texel(x0, y0)), f10 = luminance(texel(x0 + 1, y0));
  const float f01 = luminance(texel(x0, y0 + 1)), f11 = luminance(texel(x0 + 1, y0 + 1));
  // Per texel step, then per unit of (transformed) uv, then through to_uv.
  const float dx = ((1 - fy) * (f10 - f00) + fy * (f11 - f01)) * float(t_->width);
  const float dy = ((1 - fx) * (f01 - f00) + fx * (f11 - f10)) * float(t_->height);
  const Vec3 du = toUV_.vector(Vec3(1, 0, 0)), dv = toUV_.vector(Vec3(0, 1, 0));
  return {dx * du.x + dy * du.y, dx * dv.x + dy * dv.y};
}

std::shared_ptr<Texture> createBitmap(const PluginNode& node) {
  namespace fs = std::filesystem;
  const fs::path path =
      node.filePath("filename", "image file", fs::path(node.file).parent_path().string());
  const Property* fp = node.find("filename");
  const std::string f = node.getString("filter_type", "bilinear");
  if (f != "bilinear" && f != "nearest")
    node.fail("filter_type must be bilinear or nearest, not \"" + f + "\"");
  const std::string w = node.getString("wrap_mode", "repeat");
  if (w != "repeat" && w != "mirror" && w != "clamp")
    node.fail("wrap_mode must be repeat, mirror or clamp, not \"" + w + "\"");
  const bool raw = node.getBool("raw", false);
  const std::string fmt = node.getString("format", "auto");
  TexelFormat format = TexelFormat::Auto;
  if (fmt == "variant") {
    format = TexelFormat::Variant;
  } else if (fmt == "float16" || fmt == "fp16") {
    format = TexelFormat::Float16;
  } else if (fmt == "uint8") {
    format = TexelFormat::UInt8;
  } else if (fmt != "auto") {
    node.fail(unknownNameMessage("bitmap format", fmt, {"auto", "variant", "float16", "uint8"}));
  }
  std::shared_ptr<const Texels> texels;
  try {
    texels = loadTexels(path.string(), raw, format);
  } catch (const Error& e) {
    node.fail(*fp, e.what());
  }
  return std::make_shared<BitmapTexture>(
      texels, f == "nearest" ? BitmapTexture::Filter::Nearest : BitmapTexture::Filter::Bilinear,
      w == "repeat"   ? BitmapTexture::Wrap::Repeat
      : w == "mirror" ? BitmapTexture::Wrap::Mirror
                      : BitmapTexture::Wrap::Clamp,
      node.getTransform("to_uv"));
}

}  // namespace kiln
