#include "render/film/sample_map.h"

#include <cmath>
#include <stdexcept>

#include "render/core/error.h"
#include "render/io/image_io.h"

namespace kiln {

uint64_t SampleMap::total() const {
  uint64_t t = 0;
  for (uint32_t s : samples) t += s;
  return t;
}

void writeSampleMap(const SampleMap& map, const std::string& path) {
  if (map.samples.size() != size_t(map.width) * map.height)
    throw Error(path, 0, "the sample map's size does not match its pixels");
  std::vector<float> data(map.samples.begin(), map.samples.end());
  RenderMetadata meta;
  meta.numbers["sampleMapVersion"] = kSampleMapVersion;
  meta.numbers["budget"] = map.budget;
  meta.strings["filmSamples"] = std::to_string(map.filmSamples);
  meta.strings["estimator"] = map.estimator;
  writeImageEXR(data, map.width, map.height, {"samples"}, path, meta);
}

SampleMap readSampleMap(const std::string& path) {
  const Image img = readImage(path);
  auto attr = [&](const std::string& key) -> const std::string& {
    auto it = img.metadata.find(key);
    if (it == img.metadata.end())
      throw Error(path, 0,
                  "has no '" + key + "' attribute: not a sample map; write one with kiln adapt");
    return it->second;
  };
  SampleMap map;
  map.width = img.width;
  map.height = img.height;
  try {
    const double version = std::stod(attr("kiln:sampleMapVersion"));
    if (version != kSampleMapVersion)
      throw Error(path, 0,
                  "is a version " + attr("kiln:sampleMapVersion") +
                      " sample map; this kiln reads version " + std::to_string(kSampleMapVersion));
    map.filmSamples = std::stoull(attr("kiln:filmSamples"));
    map.budget = std::stod(attr("kiln:budget"));
  } catch (const std::logic_error&) {
    throw Error(path, 0, "has a malformed kiln: attribute; write the map again with kiln adapt");
  }
  map.estimator = attr("kiln:estimator");
  const int c = img.channel("samples");
  if (c < 0 || img.channels.size() != 1)
    throw Error(path, 0, "must hold exactly one channel, 'samples'");
  map.samples.resize(size_t(img.width) * img.height);
  for (size_t i = 0; i < map.samples.size(); ++i) {
    const float v = img.data[i];
    if (!(v >= 0 && v <= float(1 << 24)) || v != std::floor(v))
      throw Error(path, 0,
                  "pixel (" + std::to_string(i % img.width) + ", " + std::to_string(i / img.width) +
                      ") asks for " + std::to_string(v) +
                      " samples, not a whole number in [0, 2^24]; the map is corrupt");
    map.samples[i] = uint32_t(v);
  }
  return map;
}

}  // namespace kiln
