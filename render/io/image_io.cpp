#include "render/io/image_io.h"

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "render/core/error.h"

namespace kiln {

namespace fs = std::filesystem;

namespace {

// A hidden name beside the target, unique per process.
std::string tempNameFor(const std::string& path) {
  const fs::path p(path);
  std::string name(1, '.');
  name.append(p.filename().string());
  name.append(".tmp");
  name.append(std::to_string(getpid()));
  return (p.parent_path() / name).string();
}

void applyMetadata(OIIO::ImageSpec& spec, const RenderMetadata& meta) {
  for (const auto& [k, v] : meta.strings)
    spec.attribute(k.find(':') == std::string::npos ? "kiln:" + k : k, v);
  for (const auto& [k, v] : meta.numbers)
    spec.attribute(k.find(':') == std::string::npos ? "kiln:" + k : k, float(v));
}

// Opens, writes through `body`, closes, renames; removes the temporary on any
// failure so no partial output is left.
template <class Body>
void writeAtomically(const std::string& path, const char* format, OIIO::ImageSpec& spec,
                     Body body) {
  checkWritable(path);
  const std::string tmp = tempNameFor(path);
  auto out = OIIO::ImageOutput::create(format);
  if (!out) throw Error(path, 0, std::string("OpenImageIO cannot write ") + format);
  bool ok = out->open(tmp, spec) && body(*out) && out->close();
  if (!ok) {
    const std::string msg = out->geterror();
    out.reset();
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(path, 0, "cannot write the image: " + msg);
  }
  out.reset();
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path, 0, "cannot move the finished image into place: " + ec.message());
  }
}

}  // namespace

double srgbEncode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}

void writeTextFile(const std::string& path, const std::string& text) {
  checkWritable(path);
  const std::string tmp = tempNameFor(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(path, 0, "cannot write the file");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path, 0, "cannot move the finished file into place: " + ec.message());
  }
}

void checkWritable(const std::string& path) {
  if (path.empty()) throw Error("no output path given; pass -o FILE");
  fs::path p(path);
  fs::path dir = p.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(path, 0, "the folder " + dir.string() + " does not exist; create it first");
  if (fs::is_directory(p, ec)) throw Error(path, 0, "is a folder; give a file name");
  if (access(dir.c_str(), W_OK) != 0)
    throw Error(path, 0, "the folder " + dir.string() + " is not writable");
  if (fs::exists(p, ec) && access(p.c_str(), W_OK) != 0)
    throw Error(path, 0, "the file exists and is not writable");
}

namespace {

// The Film's channels: (name, value index into PixelStats, which statistic).
enum class Stat { Mean, Var, HalfA, HalfB, Count, CountA, CountB, Rejected };
struct FilmChannel {
  std::string name;
  int k;
  Stat s;
};

const std::vector<FilmChannel>& filmChannels() {
  static const std::vector<FilmChannel> chans = [] {
    std::vector<FilmChannel> ch;
    const char* rgb[3] = {"R", "G", "B"};
    const char* xyz[3] = {"X", "Y", "Z"};
    for (int c = 0; c < 3; ++c) ch.push_back({rgb[c], c, Stat::Mean});
    for (int c = 0; c < 3; ++c) ch.push_back({std::string("variance.") + rgb[c], c, Stat::Var});
    for (int c = 0; c < 3; ++c) ch.push_back({std::string("halfA.") + rgb[c], c, Stat::HalfA});
    for (int c = 0; c < 3; ++c) ch.push_back({std::string("halfB.") + rgb[c], c, Stat::HalfB});
    ch.push_back({"spp", 0, Stat::Count});
    // Not in DESIGN.md's table: what continuing a render needs beyond it.
    ch.push_back({"sppHalfA", 0, Stat::CountA});
    ch.push_back({"sppHalfB", 0, Stat::CountB});
    ch.push_back({"sppRejected", 0, Stat::Rejected});
    struct Feature {
      const char* name;
      int first;
      int count;
      const char** comps;
    };
    const char* none[1] = {""};
    const Feature features[] = {{"albedo", 3, 3, rgb},
                                {"N", 6, 3, xyz},
                                {"Z", 9, 1, none},
                                {"emission", kEmissionValue, 3, rgb},
                                {"rest", kRestValue, 3, rgb}};
    for (const Feature& f : features) {
      const std::string base = f.name;
      auto nm = [&](const std::string& layer, int c) {
        const std::string comp = f.comps[c];
        return comp.empty() ? layer : layer + "." + comp;
      };
      const std::pair<const char*, Stat> stats[] = {{"", Stat::Mean},
                                                    {"Variance", Stat::Var},
                                                    {"HalfA", Stat::HalfA},
                                                    {"HalfB", Stat::HalfB}};
      for (const auto& [suffix, st] : stats)
        for (int c = 0; c < f.count; ++c) ch.push_back({nm(base + suffix, c), f.first + c, st});
    }
    return ch;
  }();
  return chans;
}

// Integers are stored in float channels: exact up to 2^24.
constexpr double kMaxExactCount = double(kMaxPixelSamples);

}  // namespace

Image filmToImage(const Film& film, const RenderMetadata& meta) {
  const std::vector<FilmChannel>& chans = filmChannels();
  const int w = film.width(), h = film.height(), nc = int(chans.size());
  std::vector<float> data(size_t(w) * h * nc);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const PixelStats& p = film.pixel(x, y);
      float* d = &data[(size_t(y) * w + x) * nc];
      for (int c = 0; c < nc; ++c) {
        const FilmChannel& ch = chans[c];
        switch (ch.s) {
          case Stat::Mean:
            d[c] = float(p.mean[ch.k]);
            break;
          case Stat::Var:
            d[c] = float(p.varianceOfMean(ch.k));
            break;
          case Stat::HalfA:
            d[c] = float(p.meanA[ch.k]);
            break;
          case Stat::HalfB:
            d[c] = float(p.meanB[ch.k]);
            break;
          case Stat::Count:
            d[c] = float(p.n);
            break;
          case Stat::CountA:
            d[c] = float(p.nA);
            break;
          case Stat::CountB:
            d[c] = float(p.nB);
            break;
          case Stat::Rejected:
            d[c] = float(film.rejected(x, y));
            break;
        }
      }
    }
  Image img;
  img.width = w;
  img.height = h;
  for (const FilmChannel& c : chans) img.channels.push_back(c.name);
  img.data = std::move(data);
  for (const auto& [k, v] : meta.strings)
    img.metadata[k.find(':') == std::string::npos ? "kiln:" + k : k] = v;
  for (const auto& [k, v] : meta.numbers) {
    std::ostringstream o;
    o << v;
    img.metadata[k.find(':') == std::string::npos ? "kiln:" + k : k] = o.str();
  }
  return img;
}

Film filmFromImage(const Image& img, const std::string& path) {
  const std::vector<FilmChannel>& chans = filmChannels();
  std::vector<int> index;
  for (const FilmChannel& ch : chans) {
    const int i = img.channel(ch.name);
    if (i < 0)
      throw Error(path, 0,
                  "has no channel '" + ch.name +
                      "', so its statistics cannot be continued; pass an EXR that kiln render "
                      "wrote");
    index.push_back(i);
  }
  Film film(img.width, img.height);
  const size_t nc = img.channels.size();
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float* d = &img.data[(size_t(y) * img.width + x) * nc];
      auto count = [&](int c) {
        const float v = d[index[c]];
        if (!(v >= 0 && v <= kMaxExactCount) || v != std::floor(v))
          throw Error(path, 0,
                      "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has " +
                          chans[c].name + " = " + std::to_string(v) +
                          ", not a sample count; the file is corrupt");
        return uint32_t(v);
      };
      PixelStats p;
      uint32_t rejected = 0;
      for (size_t c = 0; c < chans.size(); ++c) {
        const FilmChannel& ch = chans[c];
        if (ch.s == Stat::Count) p.n = count(int(c));
        if (ch.s == Stat::CountA) p.nA = count(int(c));
        if (ch.s == Stat::CountB) p.nB = count(int(c));
        if (ch.s == Stat::Rejected) rejected = count(int(c));
      }
      if (p.nA + p.nB != p.n)
        throw Error(path, 0,
                    "pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                        "): sppHalfA + sppHalfB != spp; the file is corrupt");
      for (size_t c = 0; c < chans.size(); ++c) {
        const FilmChannel& ch = chans[c];
        const double v = d[index[c]];
        if (!std::isfinite(v))
          throw Error(path, 0,
                      "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has " +
                          ch.name + " = " + std::to_string(v) + "; the file is corrupt");
        // Beyond the film's range its sums cannot hold the value (film.h).
        const double limit =
            ch.s == Stat::Var ? kFilmValueLimit * kFilmValueLimit : kFilmValueLimit;
        if (std::abs(v) > limit)
          throw Error(path, 0,
                      "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has " +
                          ch.name + " = " + std::to_string(v) +
                          ", beyond the film's range of +-2^51; it cannot be continued");
        switch (ch.s) {
          case Stat::Mean:
            p.mean[ch.k] = v;
            break;
          case Stat::Var:
            // M2 back from the variance of the mean.
            p.m2[ch.k] = p.n >= 2 ? v * double(p.n) * double(p.n - 1) : 0.0;
            break;
          case Stat::HalfA:
            p.meanA[ch.k] = v;
            break;
          case Stat::HalfB:
            p.meanB[ch.k] = v;
            break;
          default:
            break;
        }
      }
      film.setPixel(x, y, sumsFrom(p), rejected);
    }
  return film;
}

void checkSampleCounts(const Film& film, uint64_t moreSamplesPerPixelAtMost,
                       const std::string& path) {
  uint64_t most = 0;
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x)
      most = std::max(most, film.taken(x, y) - film.first(x, y));
  if (double(most + moreSamplesPerPixelAtMost) > kMaxExactCount)
    throw Error(path, 0,
                "a pixel would hold more than 2^24 samples, which its EXR cannot count exactly; "
                "render fewer samples per pixel");
}

void writeImageEXR(const std::vector<float>& data, int w, int h,
                   const std::vector<std::string>& channels, const std::string& path,
                   const RenderMetadata& meta) {
  OIIO::ImageSpec spec(w, h, int(channels.size()), OIIO::TypeDesc::FLOAT);
  spec.channelnames = channels;
  spec.alpha_channel = -1;
  spec.z_channel = -1;
  spec.attribute("compression", "zip");
  applyMetadata(spec, meta);
  writeAtomically(path, "openexr", spec, [&](OIIO::ImageOutput& out) {
    return out.write_image(OIIO::TypeDesc::FLOAT, data.data());
  });
}

void writeFilmEXR(const Film& film, const std::string& path, const RenderMetadata& meta) {
  const Image img = filmToImage(film, {});
  writeImageEXR(img.data, img.width, img.height, img.channels, path, meta);
}

void writeRGBPNG(const std::vector<float>& rgb, int w, int h, const std::string& path,
                 float exposure) {
  if (rgb.size() != size_t(w) * h * 3) throw Error(path, 0, "image size does not match its pixels");
  const float scale = std::exp2(exposure);
  std::vector<unsigned char> px(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i)
    px[i] = (unsigned char)std::lround(srgbEncode(rgb[i] * scale) * 255.0);
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  writeAtomically(path, "png", spec, [&](OIIO::ImageOutput& out) {
    return out.write_image(OIIO::TypeDesc::UINT8, px.data());
  });
}

void writeFilmPNG(const Film& film, const std::string& path, float exposure) {
  const int w = film.width(), h = film.height();
  std::vector<float> rgb(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(size_t(y) * w + x) * 3 + c] = float(film.pixel(x, y).mean[c]);
  writeRGBPNG(rgb, w, h, path, exposure);
}

void writeSamplesDeepEXR(const Film& film, const std::string& path, const RenderMetadata& meta) {
  if (!film.keepsSamples()) throw Error(path, 0, "the film kept no samples to write");
  const std::vector<std::string> names = {
      "R",          "G",      "B",      "albedo.R", "albedo.G",   "albedo.B",
      "N.X",        "N.Y",    "N.Z",    "Z",        "emission.R", "emission.G",
      "emission.B", "rest.R", "rest.G", "rest.B",   "sampleIndex"};
  const int w = film.width(), h = film.height(), nc = int(names.size());
  OIIO::ImageSpec spec(w, h, nc, OIIO::TypeDesc::FLOAT);
  spec.deep = true;
  spec.channelnames = names;
  spec.channelformats.assign(size_t(nc), OIIO::TypeDesc::FLOAT);
  spec.channelformats.back() = OIIO::TypeDesc::UINT;
  spec.z_channel = 9;
  spec.alpha_channel = -1;
  spec.attribute("compression", "zips");
  applyMetadata(spec, meta);
  OIIO::DeepData dd;
  dd.init(spec);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) dd.set_samples(int64_t(y) * w + x, int(film.samples(x, y).size()));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int64_t p = int64_t(y) * w + x;
      const auto& ss = film.samples(x, y);
      for (int s = 0; s < int(ss.size()); ++s) {
        for (int c = 0; c < kSampleValues; ++c) dd.set_deep_value(p, c, s, ss[s].v[c]);
        dd.set_deep_value(p, kSampleValues, s, uint32_t(ss[s].index));
      }
    }
  writeAtomically(path, "openexr", spec,
                  [&](OIIO::ImageOutput& out) { return out.write_deep_image(dd); });
}

int Image::channel(const std::string& name) const {
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return int(i);
  return -1;
}

namespace {

std::string printable(const std::string& s) {
  std::string o;
  for (unsigned char c : s) o += c >= 0x20 && c < 0x7f ? char(c) : '?';
  return o;
}

// Walks an OpenEXR file's first header (magic, version, then attributes as
// name\0 type\0 int32 size, value, up to an empty name) and refuses one whose
// attribute claims more bytes than the file holds: OpenEXR would allocate
// them first (gigabytes, seconds) and fail only afterwards.
void checkExrHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(1 << 16, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  std::error_code ec;
  const uintmax_t fileSize = fs::file_size(path, ec);
  if (head.size() < 8 || uint8_t(head[0]) != 0x76 || uint8_t(head[1]) != 0x2f ||
      uint8_t(head[2]) != 0x31 || uint8_t(head[3]) != 0x01)
    throw Error(path, 0, "is not an OpenEXR file (no EXR magic number)");
  size_t i = 8;
  auto cstr = [&](const char* what) {
    const size_t end = head.find('\0', i);
    if (end == std::string::npos && head.size() < (1 << 16))
      throw Error(path, 0, "is truncated: its EXR header ends early");
    if (end == std::string::npos || end - i > 255)
      throw Error(path, 0, std::string("has a damaged EXR header (") + what + " runs on)");
    const std::string v = head.substr(i, end - i);
    i = end + 1;
    return v;
  };
  bool channels = false, window = false;
  for (int attributes = 0; attributes < 4096; ++attributes) {
    const std::string name = cstr("an attribute name");
    if (name.empty()) {
      // Every OpenEXR part names its channels and data window.
      if (!channels || !window)
        throw Error(path, 0,
                    std::string("has a damaged EXR header (no ") +
                        (channels ? "dataWindow" : "channels") + " attribute)");
      return;
    }
    const std::string type = cstr("an attribute type");
    if (i + 4 > head.size()) throw Error(path, 0, "is truncated: its EXR header ends early");
    int32_t size;
    std::memcpy(&size, head.data() + i, 4);
    i += 4;
    if (size < 0 || uintmax_t(i) + uintmax_t(size) > fileSize)
      throw Error(path, 0,
                  "has a damaged or truncated EXR header: attribute '" + printable(name) +
                      "' claims " + std::to_string(size) + " bytes, the file holds " +
                      std::to_string(fileSize));
    if (name == "channels") channels = true;
    if (name == "dataWindow" && type == "box2i" && size == 16 && i + 16 <= head.size()) {
      int32_t box[4];
      std::memcpy(box, head.data() + i, 16);
      const double w = double(box[2]) - box[0] + 1, h = double(box[3]) - box[1] + 1;
      // A side longer than 2^16 also makes OpenEXR's line buffers huge
      // (a 16M x 1 window asked for 16 GB); no film here is that wide.
      if (w <= 0 || h <= 0 || w * h > double(1 << 28) || w > kMaxImageSide || h > kMaxImageSide)
        throw Error(path, 0,
                    "has a damaged EXR header: its data window is " + std::to_string(int64_t(w)) +
                        "x" + std::to_string(int64_t(h)) + " pixels");
      window = true;
    }
    i += size_t(size);
    if (i >= head.size()) return;  // a header beyond 64 KiB: leave the rest to OpenEXR
  }
}

}  // namespace

Image readImage(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path, 0, "image not found; check the path");
  // An .exr is read as OpenEXR only: on a damaged file OIIO would otherwise
  // try every reader it has (video, GIS, DICOM...), slowly, before failing.
  std::unique_ptr<OIIO::ImageInput> in;
  if (fs::path(path).extension() == ".exr") {
    checkExrHeader(path);
    in = OIIO::ImageInput::create("openexr");
    OIIO::ImageSpec config;
    if (in && !in->open(path, config)) {
      const std::string why = in->geterror();
      throw Error(path, 0, "cannot read the image: " + why);
    }
  } else {
    in = OIIO::ImageInput::open(path);
  }
  if (!in) throw Error(path, 0, "cannot read the image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.deep) throw Error(path, 0, "is a deep image; this command needs a flat image");
  // A damaged header can claim any size; refuse what no real image here has
  // (the film's own limit) before allocating it.
  const double values = double(spec.width) * spec.height * spec.nchannels;
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
      double(spec.width) * spec.height > double(1 << 28) || values > double(1u << 29) ||
      spec.width > kMaxImageSide || spec.height > kMaxImageSide)
    throw Error(path, 0,
                "claims " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
                    std::to_string(spec.nchannels) +
                    " values, more than kiln reads (2^28 pixels, 65536 on a side); the header "
                    "is damaged or the image too large");
  Image img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.channelnames;
  img.data.resize(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.data.data()))
    throw Error(path, 0, "cannot read the pixels: " + in->geterror());
  for (const auto& p : spec.extra_attribs) img.metadata[p.name().string()] = p.get_string();
  in->close();
  return img;
}

}  // namespace kiln
