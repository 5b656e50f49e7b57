#include "reconstruct/filters/filter_io.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>

#include "render/core/error.h"
#include "render/io/exr_file.h"
#include "render/io/exr_zip_reader.h"

namespace kiln {

std::vector<Plane> planesFromImage(const Image& img,
                                   const std::vector<std::vector<std::string>>& names) {
  std::vector<Plane> planes(names.size());
  // Per plane the image's channel of each of its channels; none when one is
  // missing.
  std::vector<std::vector<int>> index(names.size());
  for (size_t p = 0; p < names.size(); ++p) {
    for (const std::string& n : names[p]) index[p].push_back(img.channel(n));
    if (std::find(index[p].begin(), index[p].end(), -1) != index[p].end()) {
      index[p].clear();
      continue;
    }
    planes[p] = Plane(img.width, img.height, int(names[p].size()));
  }
  // One pass over the interleaved image, rows in parallel: a large film's
  // pixels span several cache lines, which one pass per plane would read
  // again for every plane.
  const size_t nc = img.channels.size();
  tbb::parallel_for(0, img.height, [&](int y) {
    for (size_t p = 0; p < planes.size(); ++p) {
      if (index[p].empty()) continue;
      const int k = int(index[p].size());
      const float* from = img.data.data() + size_t(y) * img.width * nc;
      float* to = planes[p].px(0, y);
      for (int x = 0; x < img.width; ++x, from += nc, to += k)
        for (int c = 0; c < k; ++c) to[c] = from[index[p][c]];
    }
  });
  return planes;
}

bool planeFromImage(const Image& img, const std::vector<std::string>& names, Plane& out) {
  std::vector<Plane> planes = planesFromImage(img, {names});
  if (planes[0].empty() && !names.empty()) return false;
  out = std::move(planes[0]);
  return true;
}

namespace {

// Each filter input and the EXR channels it is made of (DESIGN.md's names).
struct InputSpec {
  const char* input;
  std::vector<std::string> channels;
};
const std::vector<InputSpec>& inputSpecs() {
  static const std::vector<InputSpec> specs = {
      {"color", {"R", "G", "B"}},
      {"variance", {"variance.R", "variance.G", "variance.B"}},
      {"halfA", {"halfA.R", "halfA.G", "halfA.B"}},
      {"halfB", {"halfB.R", "halfB.G", "halfB.B"}},
      {"albedo", {"albedo.R", "albedo.G", "albedo.B"}},
      {"normal", {"N.X", "N.Y", "N.Z"}},
      {"depth", {"Z"}},
      {"spp", {"spp"}},
      {"albedoVariance", {"albedoVariance.R", "albedoVariance.G", "albedoVariance.B"}},
      {"normalVariance", {"NVariance.X", "NVariance.Y", "NVariance.Z"}},
      {"depthVariance", {"ZVariance"}},
      {"albedoHalfA", {"albedoHalfA.R", "albedoHalfA.G", "albedoHalfA.B"}},
      {"albedoHalfB", {"albedoHalfB.R", "albedoHalfB.G", "albedoHalfB.B"}},
      {"normalHalfA", {"NHalfA.X", "NHalfA.Y", "NHalfA.Z"}},
      {"normalHalfB", {"NHalfB.X", "NHalfB.Y", "NHalfB.Z"}},
      {"depthHalfA", {"ZHalfA"}},
      {"depthHalfB", {"ZHalfB"}},
      {"emission", {"emission.R", "emission.G", "emission.B"}},
      {"emissionVariance", {"emissionVariance.R", "emissionVariance.G", "emissionVariance.B"}},
      {"emissionHalfA", {"emissionHalfA.R", "emissionHalfA.G", "emissionHalfA.B"}},
      {"emissionHalfB", {"emissionHalfB.R", "emissionHalfB.G", "emissionHalfB.B"}},
      {"restVariance", {"restVariance.R", "restVariance.G", "restVariance.B"}}};
  return specs;
}

std::vector<std::vector<std::string>> specChannels() {
  std::vector<std::vector<std::string>> channels;
  for (const InputSpec& s : inputSpecs()) channels.push_back(s.channels);
  return channels;
}

// Sets each non-empty plane (inputSpecs() order) as its input and returns
// the names of the inputs left empty.
std::vector<std::string> setFilterPlanes(ReconstructionFilter& f, std::vector<Plane> planes,
                                         const std::string& name) {
  const std::vector<InputSpec>& specs = inputSpecs();
  std::vector<std::string> missing;
  for (size_t i = 0; i < specs.size(); ++i) {
    if (!planes[i].empty()) {
      f.setInput(specs[i].input, std::move(planes[i]));
    } else {
      missing.push_back(specs[i].input);
    }
  }
  if (!f.hasInput("color")) throw Error(name, 0, "has no R, G, B channels to filter");
  if (!f.hasInput("variance")) {
    // Plain colour input (a PNG, JPEG, ...): without a variance the
    // variance-guided filters have nothing to go on, so say what to pass.
    throw Error(name, 0,
                "has no variance.R/G/B channels; filters need the variance of the mean "
                "(render with kiln render, or write those channels)");
  }
  return missing;
}

}  // namespace

std::vector<std::string> setFilterInputs(ReconstructionFilter& f, const Image& img,
                                         const std::string& name) {
  return setFilterPlanes(f, planesFromImage(img, specChannels()), name);
}

namespace {

FilterResult runFilterOn(std::vector<Plane> planes, const std::string& name,
                         const std::vector<std::string>& params, const std::string& nameForErrors,
                         const ProgressCallback& progress, bool relativeError) {
  auto f = createFilter(name);
  f->setRelativeErrorSmoothing(relativeError);
  const std::vector<std::string> missing = setFilterPlanes(*f, std::move(planes), nameForErrors);
  for (const std::string& kv : params) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("--param " + kv + ": write --param key=value (for example --param sigma=2)");
    double v = 0;
    try {
      size_t used = 0;
      v = std::stod(kv.substr(eq + 1), &used);
      if (used != kv.size() - eq - 1) throw std::invalid_argument(kv);
    } catch (const std::exception&) {
      throw Error("--param " + kv + ": the value is not a number");
    }
    f->setParameter(kv.substr(0, eq), v);
  }
  const auto t0 = std::chrono::steady_clock::now();
  f->commit();
  FilterResult r;
  if (!f->execute(progress)) throw Error("the filter was cancelled");
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.outputSeconds = f->outputSeconds();
  r.color = f->output();
  r.error = f->errorEstimate();
  r.emissionError = f->emissionError();
  r.warnings = f->warnings();
  // Say which of the inputs a filter can use the image lacked.
  std::string lacked;
  for (const std::string& m : missing)
    if (m == "halfA" || m == "halfB" || m == "albedo" || m == "normal" || m == "depth")
      lacked += (lacked.empty() ? "" : ", ") + m;
  if (!lacked.empty()) r.warnings.push_back("the input has no " + lacked + "; filtering without");
  return r;
}

}  // namespace

FilterResult runFilter(const Image& img, const std::string& name,
                       const std::vector<std::string>& params, const std::string& nameForErrors,
                       const ProgressCallback& progress, bool relativeError) {
  return runFilterOn(planesFromImage(img, specChannels()), name, params, nameForErrors, progress,
                     relativeError);
}

FilterInputFile::FilterInputFile(const std::string& path) : path_(path) {
  if (std::filesystem::path(path).extension() == ".exr" && std::filesystem::exists(path)) {
    checkExrHeader(path);
    auto file = std::make_unique<ZipExrReader>(path);
    if (file->readable()) {
      checkExrImageSize(path, file->width(), file->height(), file->channels().size());
      width_ = file->width();
      height_ = file->height();
      channels_ = exrReadingOrder(file->channels());
      metadata_ = file->metadata();
      // Each spec's plane, where the file has all its channels, filled
      // straight from the file's blocks.
      const auto specs = specChannels();
      planes_.resize(specs.size());
      std::vector<ZipExrReader::Target> to(file->channels().size());
      for (size_t p = 0; p < specs.size(); ++p) {
        std::vector<size_t> at;
        for (const std::string& n : specs[p]) {
          const auto it = std::find(file->channels().begin(), file->channels().end(), n);
          if (it == file->channels().end()) break;
          at.push_back(size_t(it - file->channels().begin()));
        }
        if (at.size() != specs[p].size()) continue;
        planes_[p] = Plane(width_, height_, int(at.size()));
        for (size_t c = 0; c < at.size(); ++c) to[at[c]] = {planes_[p].data.data() + c, at.size()};
      }
      file->read(to);
      file_ = std::move(file);
      return;
    }
  }
  image_ = readImage(path);
  width_ = image_.width;
  height_ = image_.height;
  channels_ = image_.channels;
  metadata_ = image_.metadata;
  planes_ = planesFromImage(image_, specChannels());
}

FilterInputFile::~FilterInputFile() = default;

FilterResult runFilter(FilterInputFile& in, const std::string& name,
                       const std::vector<std::string>& params, const ProgressCallback& progress) {
  if (in.planes_.empty()) throw Error(in.path_, 0, "the filter's inputs were taken already");
  return runFilterOn(std::move(in.planes_), name, params, in.path_, progress, false);
}

void setChannels(Image& img, const std::vector<std::string>& names, const Plane& p) {
  if (p.width != img.width || p.height != img.height || p.channels != int(names.size()))
    throw Error("a plane does not fit the image it is written into");
  std::vector<int> idx;
  std::vector<std::string> added;
  for (const std::string& n : names) {
    int i = img.channel(n);
    if (i < 0) {
      i = int(img.channels.size() + added.size());
      added.push_back(n);
    }
    idx.push_back(i);
  }
  if (!added.empty()) {
    const size_t oldNc = img.channels.size(), nc = oldNc + added.size();
    ImageValues data(size_t(img.width) * img.height * nc);
    // An image without channels yet has no data to copy (nor an element to
    // point at).
    if (oldNc > 0)
      for (size_t px = 0; px < size_t(img.width) * img.height; ++px)
        std::copy_n(img.data.data() + px * oldNc, oldNc, data.data() + px * nc);
    img.data = std::move(data);
    img.channels.insert(img.channels.end(), added.begin(), added.end());
  }
  const size_t nc = img.channels.size();
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (size_t c = 0; c < idx.size(); ++c)
        img.data[(size_t(y) * img.width + x) * nc + size_t(idx[c])] = p.at(x, y, int(c));
}

namespace {

// Where row y of the input's channels is: channel k's value at pixel x at
// base[offset[k] + x * pixelStride].
struct InputRow {
  const float* base;
  size_t pixelStride;
};
using InputRows = std::function<InputRow(int y, ZipExrReader::BlockBuffers& buffers)>;

void writeFiltered(const std::vector<std::string>& inChannels, const std::vector<size_t>& offset,
                   const std::map<std::string, std::string>& inMetadata, int width, int height,
                   const InputRows& rows, const Plane& color, const Plane& error,
                   const std::string& path, const std::map<std::string, std::string>& meta) {
  if (!color.sameSize(error) || color.width != width || color.height != height ||
      color.channels != 3 || error.channels != 3)
    throw Error("a plane does not fit the image it is written into");
  // Each output channel's source: the input's channel k (`plane` null), or
  // component k of the filtered colour or its error. The filtered colour
  // replaces R, G, B; error.R/G/B are added unless present.
  struct Source {
    const Plane* plane;
    size_t k;
  };
  // The input's channels pass through, but for those only `--aovs all` keeps.
  std::vector<std::string> names;
  std::vector<Source> source;
  for (size_t c = 0; c < inChannels.size(); ++c)
    if (filmAovs() == FilmAovs::All || !isDerivedFilmChannel(inChannels[c])) {
      names.push_back(inChannels[c]);
      source.push_back({nullptr, c});
    }
  auto place = [&](const std::string& name, const Plane& p, size_t c) {
    const Source s{&p, c};
    const auto at = std::find(names.begin(), names.end(), name);
    if (at != names.end()) {
      source[size_t(at - names.begin())] = s;
    } else {
      names.push_back(name);
      source.push_back(s);
    }
  };
  const char* rgb[3] = {"R", "G", "B"};
  for (size_t c = 0; c < 3; ++c) place(rgb[c], color, c);
  for (size_t c = 0; c < 3; ++c) place(std::string("error.") + rgb[c], error, c);
  const size_t nc = names.size();
  const int w = width;
  tbb::enumerable_thread_specific<ZipExrReader::BlockBuffers> buffers;
  // Streamed a band of rows at a time: the input is never copied whole. The
  // input's other channels pass through; the non-finite values among them
  // (the filter replaced and reported them) do not.
  const ExrRowFiller fill = [&](int y0, int y1, float* out) {
    tbb::parallel_for(y0, y1, [&](int y) {
      const InputRow in = rows(y, buffers.local());
      for (int x = 0; x < w; ++x) {
        const size_t px = size_t(y) * w + x;
        float* o = out + (size_t(y - y0) * w + x) * nc;
        for (size_t c = 0; c < nc; ++c) {
          const Source& s = source[c];
          const float v = s.plane ? s.plane->data[px * 3 + s.k]
                                  : in.base[offset[s.k] + size_t(x) * in.pixelStride];
          o[c] = std::isfinite(v) ? v : 0.0f;
        }
      }
    });
  };
  RenderMetadata md;
  for (const auto& [k, v] : inMetadata)
    if (k.rfind("kiln:", 0) == 0) md.strings[k] = v;
  for (const auto& [k, v] : meta) md.strings[k] = v;
  writeImageEXR(fill, width, height, names, path, md);
}

}  // namespace

void writeFilteredEXR(const Image& img, const Plane& color, const Plane& error,
                      const std::string& path, const std::map<std::string, std::string>& meta) {
  const size_t nc = img.channels.size();
  std::vector<size_t> offset(nc);
  for (size_t c = 0; c < nc; ++c) offset[c] = c;
  const InputRows rows = [&](int y, ZipExrReader::BlockBuffers&) {
    return InputRow{img.data.data() + size_t(y) * size_t(img.width) * nc, nc};
  };
  writeFiltered(img.channels, offset, img.metadata, img.width, img.height, rows, color, error, path,
                meta);
}

void writeFilteredEXR(const FilterInputFile& in, const Plane& color, const Plane& error,
                      const std::string& path, const std::map<std::string, std::string>& meta) {
  if (!in.file_) {
    writeFilteredEXR(in.image_, color, error, path, meta);
    return;
  }
  // The file's lines hold each channel's row one after another, in the
  // file's order; the input's channels are in reading order.
  const ZipExrReader& file = *in.file_;
  std::vector<size_t> offset;
  for (const std::string& n : in.channels_)
    offset.push_back(size_t(std::find(file.channels().begin(), file.channels().end(), n) -
                            file.channels().begin()) *
                     size_t(in.width_));
  const InputRows rows = [&](int y, ZipExrReader::BlockBuffers& b) {
    return InputRow{file.line(y, b), 1};
  };
  writeFiltered(in.channels_, offset, in.metadata_, in.width_, in.height_, rows, color, error, path,
                meta);
}

}  // namespace kiln
