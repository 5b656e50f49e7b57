// Filter inputs from any EXR with DESIGN.md's channel names, and the filtered
// EXR written back with the input's AOVs and metadata.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "reconstruct/filters/filter.h"
#include "render/io/image_io.h"

namespace kiln {

// The named channels of `img` as one plane; false when one is missing.
bool planeFromImage(const Image& img, const std::vector<std::string>& names, Plane& out);
// Several planes at once, each empty when one of its channels is missing.
std::vector<Plane> planesFromImage(const Image& img,
                                   const std::vector<std::vector<std::string>>& names);

// Sets every input the image provides and returns the names of those it
// lacked (e.g. "halfA", "albedo").
std::vector<std::string> setFilterInputs(ReconstructionFilter& f, const Image& img,
                                         const std::string& nameForErrors);

struct FilterResult {
  Plane color, error;
  Plane emissionError;       // ReconstructionFilter::emissionError()
  double seconds = 0;        // output and error estimate
  double outputSeconds = 0;  // the output alone
  std::vector<std::string> warnings;
};
// Creates the filter, sets the image's inputs and the parameters
// ("key=value" strings), runs it. Throws kiln::Error on bad names or input.
// `relativeError`: the error estimate smoothed relative to the colour
// (ReconstructionFilter::setRelativeErrorSmoothing), as adaptive sampling
// reads it.
FilterResult runFilter(const Image& img, const std::string& filter,
                       const std::vector<std::string>& params, const std::string& nameForErrors,
                       const ProgressCallback& progress = {}, bool relativeError = false);

class ZipExrReader;

// A filter's input file for `kiln reconstruct`. Where it is a ZIP or ZIPS
// float EXR (what every stage writes), the filter's planes are filled
// straight from its blocks, and the output's pass-through channels are read
// from it again as the output is written, so the image of all its channels,
// the largest buffer a large frame's reconstruction would hold, never is.
// Any other image is read whole. Throws kiln::Error naming the path.
class FilterInputFile {
 public:
  explicit FilterInputFile(const std::string& path);
  ~FilterInputFile();
  FilterInputFile(const FilterInputFile&) = delete;
  FilterInputFile& operator=(const FilterInputFile&) = delete;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  friend FilterResult runFilter(FilterInputFile& in, const std::string& filter,
                                const std::vector<std::string>& params,
                                const ProgressCallback& progress);
  friend void writeFilteredEXR(const FilterInputFile& in, const Plane& color, const Plane& error,
                               const std::string& path,
                               const std::map<std::string, std::string>& meta);
  std::string path_;
  int width_ = 0, height_ = 0;
  std::vector<std::string> channels_;  // in reading order
  std::map<std::string, std::string> metadata_;
  std::vector<Plane> planes_;           // until runFilter takes them
  std::unique_ptr<ZipExrReader> file_;  // a ZIP or ZIPS file, read again for writing
  Image image_;                         // any other, whole
};
// runFilter() on the file's planes, which the filter takes (once).
FilterResult runFilter(FilterInputFile& in, const std::string& filter,
                       const std::vector<std::string>& params,
                       const ProgressCallback& progress = {});
// writeFilteredEXR() with the file's channels passed through.
void writeFilteredEXR(const FilterInputFile& in, const Plane& color, const Plane& error,
                      const std::string& path, const std::map<std::string, std::string>& meta);

// Overwrites the named channels of `img` with the plane's, appending those it
// lacks.
void setChannels(Image& img, const std::vector<std::string>& names, const Plane& p);

// Writes the filtered colour as R,G,B with every other channel of `img` kept,
// plus `error.R/G/B` (the filter's MSE estimate), atomically.
void writeFilteredEXR(const Image& img, const Plane& color, const Plane& error,
                      const std::string& path, const std::map<std::string, std::string>& meta);

}  // namespace kiln
