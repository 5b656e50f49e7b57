// The sample map: how many more samples each pixel gets in the next pass, the
// file `kiln adapt` writes and `kiln render --sample-map` reads.
//
// Format (version 1): a flat OpenEXR file (magic 76 2f 31 01) holding one
// float channel `samples` whose values are whole numbers in [0, 2^24], and the
// header attributes `kiln:sampleMapVersion` (1), `kiln:filmSamples` (the
// samples the film it was planned for had taken in all, as a decimal string,
// so a map is never applied to another film), `kiln:budget` (the average spp
// the film reaches with it) and `kiln:estimator`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace kiln {

inline constexpr int kSampleMapVersion = 1;

struct SampleMap {
  int width = 0, height = 0;
  std::vector<uint32_t> samples;  // row-major
  uint64_t filmSamples = 0;
  double budget = 0;
  std::string estimator;

  uint64_t total() const;
};

// Atomic, like every output. Throws kiln::Error naming the path.
void writeSampleMap(const SampleMap& map, const std::string& path);
// Throws kiln::Error naming the path and what is wrong: not an EXR, another
// version, no `samples` channel, a value that is not a sample count.
SampleMap readSampleMap(const std::string& path);

}  // namespace kiln
