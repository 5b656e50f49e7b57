// An image file's pixels as a decoder gives them, before kiln interprets
// them: shared by the EXR reader and the image-format module (which is built
// by the same compiler, so these types cross its boundary unchanged).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "render/core/zeroed_allocator.h"

namespace kiln {

// An image's interleaved values. Sizing it writes nothing (the zeros come
// from fresh pages), so a large film's pages are first touched by the
// threads that decode into them, not cleared by one thread up front.
using ImageValues = std::vector<float, ZeroedAllocator<float>>;

struct DecodedImage {
  int width = 0, height = 0;
  std::vector<std::string> channels;
  // The file's own sample type: 8-bit and other integer images hold
  // display-referred values (scaled to [0, 1] in `values`), floats linear ones.
  enum class Type { UInt8, Integer, Float } type = Type::Float;
  std::vector<uint8_t> bytes;  // UInt8 images read with keepBytes: interleaved bytes
  ImageValues values;          // otherwise: interleaved values
  std::map<std::string, std::string> metadata;
};

// The decoder a module exports as `kiln_decode_image`: reads any format it
// knows into `out` and returns true, or returns false with `error` set. It
// refuses images larger than `maxSide` on a side or `maxValues` in all before
// allocating them.
using DecodeImageFunction = bool (*)(const std::string& path, bool keepBytes, int maxSide,
                                     double maxValues, DecodedImage& out, std::string& error);

}  // namespace kiln
