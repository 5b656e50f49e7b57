// OpenEXR files through the OpenEXR library itself (not OpenImageIO, whose
// hundreds of format libraries would load with every kiln command): flat
// float images with named channels, deep per-sample images, and the header
// check that refuses a damaged file before OpenEXR allocates what it claims.
//
// Compression runs on OpenEXR's thread pool, one worker per core, so writing
// and reading a large film use every core, not one.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "render/io/decoded_image.h"

namespace kiln {

// Lossless compressions a film may be written with (OpenEXR's names).
// `zip` (16-line blocks) is the default: docs/speed.md has the measurements.
enum class ExrCompression { None, Rle, Zips, Zip, Piz };
ExrCompression exrCompressionNamed(const std::string& name);  // throws kiln::Error
std::vector<std::string> exrCompressionNames();
// What this process's flat EXRs are written with (`--exr-compression`).
void setExrCompression(ExrCompression c);
ExrCompression exrCompression();

// Header attributes as kiln keeps them: strings, and numbers (written as
// float attributes, as files of earlier kiln versions hold them).
struct ExrAttributes {
  std::map<std::string, std::string> strings;
  std::map<std::string, double> numbers;
};

// Writes `data` (channels.size() interleaved floats per pixel, row-major) to
// `path` as written; no atomic rename here (image_io does that). Throws
// kiln::Error.
void writeExrFile(const std::string& path, int width, int height,
                  const std::vector<std::string>& channels, std::span<const float> data,
                  const ExrAttributes& attributes, ExrCompression compression);
// The same, with the pixels made a band of rows at a time: `fill(y0, y1, out)`
// writes rows [y0, y1) interleaved into `out`, so that an image computed from
// something else (the film's sums) never exists whole in memory.
using ExrRowFiller = std::function<void(int y0, int y1, float* out)>;
void writeExrFile(const std::string& path, int width, int height,
                  const std::vector<std::string>& channels, const ExrRowFiller& fill,
                  const ExrAttributes& attributes, ExrCompression compression);

// One deep scanline image: per pixel a list of samples, each of
// channels.size() - 1 float values and one uint value (the last channel).
struct DeepSamples {
  int width = 0, height = 0;
  std::vector<std::string> channels;  // the float channels, then the uint one
  std::vector<uint32_t> counts;       // samples per pixel, row-major
  std::vector<float> values;          // per sample, channels.size() - 1 floats
  std::vector<uint32_t> indices;      // per sample, the uint channel
};
void writeDeepExrFile(const std::string& path, const DeepSamples& deep,
                      const ExrAttributes& attributes);

// A flat image read back: every channel as float (`values`, interleaved), and
// every string and number attribute as a string ("kiln:spp" -> "32"). Checks
// the header first (checkExrHeader). Throws kiln::Error naming `path`.
// With `only`, just those of the file's channels that it names are kept: the
// others are decoded (they share the file's blocks) but never stored.
DecodedImage readExrFile(const std::string& path, const std::vector<std::string>* only = nullptr);

// The order readExrFile gives a file's channels in: layer by layer, the
// unnamed layer first, R, G, B, A before the rest of each.
std::vector<std::string> exrReadingOrder(std::vector<std::string> names);

// Refuses a file that is not OpenEXR, or whose header is truncated or claims
// more bytes or pixels than a real file here holds.
void checkExrHeader(const std::string& path);

// The longest side kiln reads from an image or a checkpoint: a damaged header
// claiming more is refused before anything is allocated.
inline constexpr int kMaxImageSide = 1 << 16;
// Throws kiln::Error when an image of this size is more than kiln reads.
void checkExrImageSize(const std::string& path, int64_t width, int64_t height, size_t channels);
// An attribute's number as the shortest text that reads back to it.
std::string exrNumberText(float v);
std::string exrNumberText(double v);

}  // namespace kiln
