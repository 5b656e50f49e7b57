#include "render/io/image_io.h"

#include <tbb/parallel_for.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "render/core/error.h"
#include "render/io/exr_file.h"
#include "render/io/image_decoder.h"
#include "render/io/png_file.h"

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

// A metadata key as the file holds it: "spp" is "kiln:spp"; a key with its
// own namespace ("kiln:x", "oiio:y") is kept.
std::string fileKey(const std::string& k) {
  return k.find(':') == std::string::npos ? "kiln:" + k : k;
}

ExrAttributes attributesOf(const RenderMetadata& meta) {
  ExrAttributes a;
  for (const auto& [k, v] : meta.strings) a.strings[fileKey(k)] = v;
  for (const auto& [k, v] : meta.numbers) a.numbers[fileKey(k)] = v;
  return a;
}

// Writes through `body` to a temporary name, then renames; removes the
// temporary on any failure so no partial output is left.
template <class Body>
void writeAtomically(const std::string& path, Body body) {
  checkWritable(path);
  const std::string tmp = tempNameFor(path);
  try {
    body(tmp);
  } catch (const Error& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    // The error names the temporary file; the user knows the target.
    std::string msg = e.what();
    const size_t at = msg.find(tmp);
    if (at != std::string::npos) msg.replace(at, tmp.size(), path);
    throw Error(msg);
  }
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
  writeStreamFile(path, [&](std::ostream& out) { out << text; });
}

void writeStreamFile(const std::string& path, const std::function<void(std::ostream&)>& body) {
  writeAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    body(out);
    if (!out.flush()) throw Error(path, 0, "cannot write the file");
  });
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
  // Held only with `--aovs all`: the rest's mean and halves, which are the
  // colour's minus the emission's.
  bool derived = false;
};

FilmAovs processAovs = FilmAovs::Stages;

// Every channel a film's EXR can hold, in file order.
const std::vector<FilmChannel>& allFilmChannels() {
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
        for (int c = 0; c < f.count; ++c)
          ch.push_back(
              {nm(base + suffix, c), f.first + c, st, f.first == kRestValue && st != Stat::Var});
    }
    return ch;
  }();
  return chans;
}

// The channels a later stage reads (`--aovs stages`).
const std::vector<FilmChannel>& stageFilmChannels() {
  static const std::vector<FilmChannel> stages = [] {
    std::vector<FilmChannel> ch;
    for (const FilmChannel& c : allFilmChannels())
      if (!c.derived) ch.push_back(c);
    return ch;
  }();
  return stages;
}

// The channels written under the current `--aovs`.
const std::vector<FilmChannel>& filmChannels() {
  return processAovs == FilmAovs::All ? allFilmChannels() : stageFilmChannels();
}

// Integers are stored in float channels: exact up to 2^24.
constexpr double kMaxExactCount = double(kMaxPixelSamples);

// Where each written channel's value lies in a pixel's statistics laid out
// in one row of doubles: means, variances of the mean, half A's and half B's
// means (kSampleValues each), then the counts and the rejected samples.
enum StatsRow : int {
  kMeans = 0,
  kVariances = kSampleValues,
  kHalfAs = 2 * kSampleValues,
  kHalfBs = 3 * kSampleValues,
  kCounts = 4 * kSampleValues,
  kStatsRowSize = kCounts + 4
};
std::vector<int> statsRowIndices(const std::vector<FilmChannel>& chans) {
  std::vector<int> at;
  for (const FilmChannel& ch : chans) switch (ch.s) {
      case Stat::Mean:
        at.push_back(kMeans + ch.k);
        break;
      case Stat::Var:
        at.push_back(kVariances + ch.k);
        break;
      case Stat::HalfA:
        at.push_back(kHalfAs + ch.k);
        break;
      case Stat::HalfB:
        at.push_back(kHalfBs + ch.k);
        break;
      case Stat::Count:
        at.push_back(kCounts);
        break;
      case Stat::CountA:
        at.push_back(kCounts + 1);
        break;
      case Stat::CountB:
        at.push_back(kCounts + 2);
        break;
      case Stat::Rejected:
        at.push_back(kCounts + 3);
        break;
    }
  return at;
}

// One pixel's channels, those whose places in the statistics row are `at`,
// from its statistics: laid out once, then gathered (every value, counts
// included, is exact in double, so its float is the one a direct conversion
// gives).
void fillFromStats(const PixelStats& p, uint32_t rejected, const std::vector<int>& at, float* d) {
  double row[kStatsRowSize];
  for (int k = 0; k < kSampleValues; ++k) {
    row[kMeans + k] = p.mean[size_t(k)];
    row[kVariances + k] = p.varianceOfMean(k);
    row[kHalfAs + k] = p.meanA[size_t(k)];
    row[kHalfBs + k] = p.meanB[size_t(k)];
  }
  row[kCounts] = p.n;
  row[kCounts + 1] = p.nA;
  row[kCounts + 2] = p.nB;
  row[kCounts + 3] = rejected;
  for (size_t c = 0; c < at.size(); ++c) d[c] = float(row[at[c]]);
}

// The indices for the channels written under the current `--aovs`.
const std::vector<int>& writtenStatsRowIndices() {
  static const std::vector<int> stagesAt = statsRowIndices(stageFilmChannels()),
                                allAt = statsRowIndices(allFilmChannels());
  return processAovs == FilmAovs::All ? allAt : stagesAt;
}

// One pixel's film channels, in filmChannels() order; a retired pixel's are
// its record, made by the same code when it retired.
void fillFilmPixel(const Film& film, int x, int y, float* d) {
  if (film.retired(x, y)) {
    const std::span<const float> rec = film.record(x, y);
    if (rec.size() != filmChannels().size())
      throw Error("the film's records were made for other --aovs than it is written with");
    std::copy(rec.begin(), rec.end(), d);
    return;
  }
  fillFromStats(film.pixel(x, y), film.rejected(x, y), writtenStatsRowIndices(), d);
}

std::vector<std::string> namesOf(const std::vector<FilmChannel>& chans) {
  std::vector<std::string> names;
  for (const FilmChannel& c : chans) names.push_back(c.name);
  return names;
}

}  // namespace

void setFilmAovs(FilmAovs aovs) {
  processAovs = aovs;
}

RecordFormat filmRecordFormat() {
  const std::vector<FilmChannel>& chans = filmChannels();
  RecordFormat f;
  f.channels = int(chans.size());
  for (size_t c = 0; c < chans.size(); ++c) {
    if (chans[c].s == Stat::Count) f.countAt = int(c);
    if (chans[c].s == Stat::CountA) f.countAAt = int(c);
    if (chans[c].s == Stat::CountB) f.countBAt = int(c);
  }
  f.fill = [&at = writtenStatsRowIndices()](const PixelStats& p, uint32_t rejected, float* out) {
    fillFromStats(p, rejected, at, out);
  };
  return f;
}
FilmAovs filmAovs() {
  return processAovs;
}

namespace {
const FilmChannel* findFilmChannel(const std::string& name) {
  for (const FilmChannel& c : allFilmChannels())
    if (c.name == name) return &c;
  return nullptr;
}
}  // namespace

bool isDerivedFilmChannel(const std::string& name) {
  const FilmChannel* c = findFilmChannel(name);
  return c && c->derived;
}

bool isFilmChannel(const std::string& name) {
  return findFilmChannel(name) != nullptr;
}

Image filmToImage(const Film& film, const RenderMetadata& meta) {
  const std::vector<FilmChannel>& chans = filmChannels();
  const int w = film.width(), h = film.height(), nc = int(chans.size());
  ImageValues data(size_t(w) * h * nc);
  // Rows in parallel: deriving the statistics from the exact sums is most of
  // the cost of writing a large film.
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) fillFilmPixel(film, x, y, &data[(size_t(y) * w + x) * nc]);
  });
  Image img;
  img.width = w;
  img.height = h;
  img.channels = namesOf(chans);
  img.data = std::move(data);
  for (const auto& [k, v] : meta.strings) img.metadata[fileKey(k)] = v;
  for (const auto& [k, v] : meta.numbers) {
    std::ostringstream o;
    o << v;
    img.metadata[fileKey(k)] = o.str();
  }
  return img;
}

namespace {
// Row y of filmFromImage: the film's pixels from the image's channels
// (`index` per film channel, -1 where not written).
void fillFilmRow(Film& film, const Image& img, const std::vector<int>& index,
                 const std::vector<FilmChannel>& chans, size_t nc, int y, const std::string& path) {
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
      if (index[c] < 0) {
        // Not written (`--aovs stages`): the colour's less the emission's.
        const int k = ch.k - kRestValue;
        if (ch.s == Stat::Mean) p.mean[ch.k] = p.mean[k] - p.mean[kEmissionValue + k];
        if (ch.s == Stat::HalfA) p.meanA[ch.k] = p.meanA[k] - p.meanA[kEmissionValue + k];
        if (ch.s == Stat::HalfB) p.meanB[ch.k] = p.meanB[k] - p.meanB[kEmissionValue + k];
        continue;
      }
      const double v = d[index[c]];
      if (!std::isfinite(v))
        throw Error(path, 0,
                    "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has " + ch.name +
                        " = " + std::to_string(v) + "; the file is corrupt");
      // Beyond the film's range its sums cannot hold the value (film.h).
      const double limit = ch.s == Stat::Var ? kFilmValueLimit * kFilmValueLimit : kFilmValueLimit;
      if (std::abs(v) > limit)
        throw Error(path, 0,
                    "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has " + ch.name +
                        " = " + std::to_string(v) +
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
}
}  // namespace

Film filmFromImage(const Image& img, const std::string& path) {
  const std::vector<FilmChannel>& chans = allFilmChannels();
  std::vector<int> index;
  for (const FilmChannel& ch : chans) {
    const int i = img.channel(ch.name);
    if (i < 0 && !ch.derived)
      throw Error(path, 0,
                  "has no channel '" + ch.name +
                      "', so its statistics cannot be continued; pass an EXR that kiln render "
                      "wrote");
    index.push_back(i);
  }
  Film film(img.width, img.height);
  const size_t nc = img.channels.size();
  // Rows in parallel, each stopping at its first bad pixel; the error
  // reported is the first in row order, as a serial read would find it.
  std::vector<std::exception_ptr> failed(size_t(img.height));
  tbb::parallel_for(0, img.height, [&](int y) {
    try {
      fillFilmRow(film, img, index, chans, nc, y, path);
    } catch (...) {
      failed[size_t(y)] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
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

void writeImageEXR(std::span<const float> data, int w, int h,
                   const std::vector<std::string>& channels, const std::string& path,
                   const RenderMetadata& meta) {
  writeAtomically(path, [&](const std::string& tmp) {
    writeExrFile(tmp, w, h, channels, data, attributesOf(meta), exrCompression());
  });
}

void writeImageEXR(const ExrRowFiller& fill, int w, int h, const std::vector<std::string>& channels,
                   const std::string& path, const RenderMetadata& meta) {
  writeAtomically(path, [&](const std::string& tmp) {
    writeExrFile(tmp, w, h, channels, fill, attributesOf(meta), exrCompression());
  });
}

void writeFilmEXR(const Film& film, const std::string& path, const RenderMetadata& meta,
                  const std::vector<ExtraChannels>& extra) {
  const std::vector<FilmChannel>& chans = filmChannels();
  const int w = film.width(), h = film.height();
  std::vector<std::string> names = namesOf(chans);
  for (const ExtraChannels& e : extra) {
    if (e.values.size() != size_t(w) * h * e.names.size())
      throw Error(path, 0, "extra channels do not fit the film");
    names.insert(names.end(), e.names.begin(), e.names.end());
  }
  const size_t nc = names.size();
  const auto fill = [&](int y0, int y1, float* out) {
    tbb::parallel_for(y0, y1, [&](int y) {
      for (int x = 0; x < w; ++x) {
        float* d = out + (size_t(y - y0) * w + x) * nc;
        fillFilmPixel(film, x, y, d);
        d += chans.size();
        for (const ExtraChannels& e : extra) {
          const size_t k = e.names.size();
          std::copy_n(&e.values[(size_t(y) * w + x) * k], k, d);
          d += k;
        }
      }
    });
  };
  writeImageEXR(fill, w, h, names, path, meta);
}

void writeRGBPNG(std::span<const float> rgb, int w, int h, const std::string& path,
                 float exposure) {
  if (rgb.size() != size_t(w) * h * 3) throw Error(path, 0, "image size does not match its pixels");
  const float scale = std::exp2(exposure);
  std::vector<uint8_t> px(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i)
    px[i] = uint8_t(std::lround(srgbEncode(rgb[i] * scale) * 255.0));
  writeAtomically(path, [&](const std::string& tmp) { writePngFile(tmp, w, h, px); });
}

void writeFilmPNG(const Film& film, const std::string& path, float exposure) {
  const int w = film.width(), h = film.height();
  std::vector<float> rgb(size_t(w) * h * 3);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      float* out = &rgb[(size_t(y) * w + x) * 3];
      // A record's first channels are R, G, B, the means' floats.
      if (film.retired(x, y)) {
        std::copy_n(film.record(x, y).data(), 3, out);
        continue;
      }
      const PixelStats p = film.pixel(x, y);
      for (int c = 0; c < 3; ++c) out[c] = float(p.mean[c]);
    }
  });
  writeRGBPNG(rgb, w, h, path, exposure);
}

void writeSamplesDeepEXR(const Film& film, const std::string& path, const RenderMetadata& meta) {
  if (!film.keepsSamples()) throw Error(path, 0, "the film kept no samples to write");
  const std::vector<std::string> names = {
      "R",          "G",      "B",      "albedo.R", "albedo.G",   "albedo.B",
      "N.X",        "N.Y",    "N.Z",    "Z",        "emission.R", "emission.G",
      "emission.B", "rest.R", "rest.G", "rest.B",   "sampleIndex"};
  DeepSamples deep;
  deep.width = film.width();
  deep.height = film.height();
  deep.channels = names;
  for (int y = 0; y < deep.height; ++y)
    for (int x = 0; x < deep.width; ++x) {
      const auto& ss = film.samples(x, y);
      deep.counts.push_back(uint32_t(ss.size()));
      for (const Film::StoredSample& s : ss) {
        deep.values.insert(deep.values.end(), s.v.begin(), s.v.end());
        deep.indices.push_back(uint32_t(s.index));
      }
    }
  writeAtomically(path,
                  [&](const std::string& tmp) { writeDeepExrFile(tmp, deep, attributesOf(meta)); });
}

int Image::channel(const std::string& name) const {
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return int(i);
  return -1;
}

namespace {
Image imageOf(DecodedImage d) {
  Image img;
  img.width = d.width;
  img.height = d.height;
  img.channels = std::move(d.channels);
  img.data = std::move(d.values);
  img.metadata = std::move(d.metadata);
  return img;
}
}  // namespace

Image readImage(const std::string& path) {
  return imageOf(decodeImageFile(path, false));
}

Image readImageChannels(const std::string& path, const std::vector<std::string>& channels) {
  return imageOf(decodeImageChannels(path, channels));
}

}  // namespace kiln
