#include "reconstruct/filters/filter_io.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "render/core/error.h"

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

std::vector<std::string> setFilterInputs(ReconstructionFilter& f, const Image& img,
                                         const std::string& name) {
  struct Spec {
    const char* input;
    std::vector<std::string> channels;
  };
  const std::vector<Spec> specs = {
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
  std::vector<std::vector<std::string>> channels;
  for (const Spec& s : specs) channels.push_back(s.channels);
  std::vector<Plane> planes = planesFromImage(img, channels);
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

FilterResult runFilter(const Image& img, const std::string& name,
                       const std::vector<std::string>& params, const std::string& nameForErrors,
                       const ProgressCallback& progress, bool relativeError) {
  auto f = createFilter(name);
  f->setRelativeErrorSmoothing(relativeError);
  const std::vector<std::string> missing = setFilterInputs(*f, img, nameForErrors);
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

void writeFilteredEXR(const Image& img, const Plane& color, const Plane& error,
                      const std::string& path, const std::map<std::string, std::string>& meta) {
  if (!color.sameSize(error) || color.width != img.width || color.height != img.height ||
      color.channels != 3 || error.channels != 3)
    throw Error("a plane does not fit the image it is written into");
  // Each output channel's source: values[pixel * stride], the input's own
  // channel or a component of the filtered colour or its error. The filtered
  // colour replaces R, G, B; error.R/G/B are added unless present.
  struct Source {
    const float* values;
    size_t stride;
  };
  const size_t inNc = img.channels.size();
  // The input's channels pass through, but for those only `--aovs all` keeps.
  std::vector<std::string> names;
  std::vector<Source> source;
  for (size_t c = 0; c < inNc; ++c)
    if (filmAovs() == FilmAovs::All || !isDerivedFilmChannel(img.channels[c])) {
      names.push_back(img.channels[c]);
      source.push_back({img.data.data() + c, inNc});
    }
  auto place = [&](const std::string& name, const Plane& p, int c) {
    const Source s{p.data.data() + c, 3};
    const auto at = std::find(names.begin(), names.end(), name);
    if (at != names.end()) {
      source[size_t(at - names.begin())] = s;
    } else {
      names.push_back(name);
      source.push_back(s);
    }
  };
  const char* rgb[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) place(rgb[c], color, c);
  for (int c = 0; c < 3; ++c) place(std::string("error.") + rgb[c], error, c);
  const size_t nc = names.size();
  const int w = img.width;
  // Streamed a band of rows at a time: the input is never copied whole. The
  // input's other channels pass through; the non-finite values among them
  // (the filter replaced and reported them) do not.
  const ExrRowFiller fill = [&](int y0, int y1, float* out) {
    tbb::parallel_for(y0, y1, [&](int y) {
      for (int x = 0; x < w; ++x) {
        const size_t px = size_t(y) * w + x;
        float* o = out + (size_t(y - y0) * w + x) * nc;
        for (size_t c = 0; c < nc; ++c) {
          const float v = source[c].values[px * source[c].stride];
          o[c] = std::isfinite(v) ? v : 0.0f;
        }
      }
    });
  };
  RenderMetadata md;
  for (const auto& [k, v] : img.metadata)
    if (k.rfind("kiln:", 0) == 0) md.strings[k] = v;
  for (const auto& [k, v] : meta) md.strings[k] = v;
  writeImageEXR(fill, img.width, img.height, names, path, md);
}

}  // namespace kiln
