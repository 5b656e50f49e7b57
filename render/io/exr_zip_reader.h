// ZIP and ZIPS scanline EXRs of float channels read through OpenEXR's core
// library, their blocks read and inflated in parallel by libdeflate
// (exr_zip.h): the kind of file every stage writes. Other EXRs (tiled, deep,
// multi-part, half floats, other compressions) are OpenEXR's C++ library's.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "render/io/exr_core_file.h"
#include "render/io/exr_zip.h"

namespace kiln {

class ZipExrReader {
 public:
  explicit ZipExrReader(const std::string& path);  // throws kiln::Error
  // A single-part ZIP or ZIPS scanline image of full-resolution FLOAT
  // channels; only then may read() be called.
  bool readable() const { return readable_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<std::string>& channels() const { return channels_; }  // the file's order
  // The string, float, double and int attributes, numbers as text.
  std::map<std::string, std::string> metadata() const;
  // Every block: channel c (the file's order) of pixel i, counted row-major
  // from the data window's corner, to to[c].base[i * to[c].stride]; nowhere
  // where to[c].base is null. Channels may go to one interleaved image or to
  // separate ones (a filter's planes) in one pass over the file. Throws on a
  // damaged block.
  struct Target {
    float* base = nullptr;
    size_t stride = 0;
  };
  void read(const std::vector<Target>& to) const;

  // One thread's block in memory: lines read one at a time (a file passed
  // through into another as it is written) inflate each block once while
  // they go down it.
  struct BlockBuffers {
    int block = -1;
    ExrZipCodec codec;
    std::vector<uint8_t> packed;
    std::vector<float> raw;
  };
  // Line y, counted from the data window's top, as the file stores it:
  // channel c's width() values at [c * width()]. Valid until `t` is used
  // again. Safe from several threads, each with its own buffers.
  const float* line(int y, BlockBuffers& t) const;

 private:
  void decodeBlock(int b, BlockBuffers& t) const;
  std::string path_;
  ExrCoreFile file_;
  bool readable_ = false;
  int width_ = 0, height_ = 0, minY_ = 0, lines_ = 1;
  std::vector<std::string> channels_;
};

}  // namespace kiln
