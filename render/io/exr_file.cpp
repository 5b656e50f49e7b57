#include "render/io/exr_file.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "render/core/error.h"
#include "render/core/plugin_table.h"
#include "render/io/exr_zip_reader.h"
#include "render/io/exr_zip_writer.h"

namespace kiln {

namespace fs = std::filesystem;

namespace {

// One OpenEXR worker per core, set once before the first file.
void useEveryCore() {
  static std::once_flag once;
  std::call_once(once, [] {
    Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
  });
}

struct CompressionName {
  const char* name;
  ExrCompression value;
  Imf::Compression imf;
};
constexpr CompressionName kCompressions[] = {
    {"zip", ExrCompression::Zip, Imf::ZIP_COMPRESSION},
    {"zips", ExrCompression::Zips, Imf::ZIPS_COMPRESSION},
    {"piz", ExrCompression::Piz, Imf::PIZ_COMPRESSION},
    {"rle", ExrCompression::Rle, Imf::RLE_COMPRESSION},
    {"none", ExrCompression::None, Imf::NO_COMPRESSION},
};

Imf::Compression imfCompression(ExrCompression c) {
  for (const CompressionName& n : kCompressions)
    if (n.value == c) return n.imf;
  return Imf::ZIP_COMPRESSION;
}

std::atomic<ExrCompression> processCompression{ExrCompression::Zip};

// A key given both as a string (passed through from an input file) and as a
// number (recomputed) is written as the number.
void insertAttributes(Imf::Header& header, const ExrAttributes& a) {
  for (const auto& [k, v] : a.strings)
    if (!a.numbers.count(k)) header.insert(k, Imf::StringAttribute(v));
  for (const auto& [k, v] : a.numbers) header.insert(k, Imf::FloatAttribute(float(v)));
}

// The layer of "albedoHalfA.R" is "albedoHalfA"; of "spp", "".
std::string layerOf(const std::string& name) {
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? std::string() : name.substr(0, dot);
}

std::string printable(const std::string& s) {
  std::string o;
  for (unsigned char c : s) o += c >= 0x20 && c < 0x7f ? char(c) : '?';
  return o;
}

// The channels of `names` that `only` lists (all of them without it), in
// their order.
std::vector<std::string> kept(std::vector<std::string> names,
                              const std::vector<std::string>* only) {
  if (only)
    std::erase_if(names, [&](const std::string& n) {
      return std::find(only->begin(), only->end(), n) == only->end();
    });
  return names;
}

// The files kiln writes (ZIP or ZIPS floats) through the faster reader;
// false, having read nothing, for any other kind.
bool readZipExr(const std::string& path, const std::vector<std::string>* only, DecodedImage& img) {
  const ZipExrReader file(path);
  if (!file.readable()) return false;
  checkExrImageSize(path, file.width(), file.height(), file.channels().size());
  img.width = file.width();
  img.height = file.height();
  img.channels = kept(exrReadingOrder(file.channels()), only);
  img.values = ImageValues(size_t(img.width) * size_t(img.height) * img.channels.size());
  const size_t nc = img.channels.size();
  std::vector<ZipExrReader::Target> to(file.channels().size());
  for (size_t c = 0; c < to.size(); ++c) {
    const auto at = std::find(img.channels.begin(), img.channels.end(), file.channels()[c]);
    if (at != img.channels.end()) to[c] = {img.values.data() + (at - img.channels.begin()), nc};
  }
  if (nc > 0) file.read(to);
  img.metadata = file.metadata();
  return true;
}

}  // namespace

namespace {
template <class T>
std::string shortestText(T v) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}
}  // namespace

std::string exrNumberText(float v) {
  return shortestText(v);
}
std::string exrNumberText(double v) {
  return shortestText(v);
}

void checkExrImageSize(const std::string& path, int64_t w, int64_t h, size_t channels) {
  const double values = double(w) * double(h) * double(channels);
  if (w <= 0 || h <= 0 || channels == 0 || double(w) * h > double(1 << 28) ||
      values > double(1u << 29) || w > kMaxImageSide || h > kMaxImageSide)
    throw Error(path, 0,
                "claims " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                    std::to_string(channels) +
                    " values, more than kiln reads (2^28 pixels, 65536 on a side); the header "
                    "is damaged or the image too large");
}

ExrCompression exrCompressionNamed(const std::string& name) {
  for (const CompressionName& n : kCompressions)
    if (name == n.name) return n.value;
  throw Error("unknown EXR compression '" + name + "'; choose one of " +
              joinNames(exrCompressionNames()));
}

std::vector<std::string> exrCompressionNames() {
  std::vector<std::string> names;
  for (const CompressionName& n : kCompressions) names.push_back(n.name);
  return names;
}

void setExrCompression(ExrCompression c) {
  processCompression = c;
}
ExrCompression exrCompression() {
  return processCompression;
}

namespace {

Imf::Header flatHeader(int width, int height, const std::vector<std::string>& channels,
                       const ExrAttributes& attributes, ExrCompression compression) {
  Imf::Header header(width, height);
  header.compression() = imfCompression(compression);
  for (const std::string& c : channels) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
  insertAttributes(header, attributes);
  return header;
}

// Slices over interleaved floats whose pixel (x0, y0) is at `pixels`.
Imf::FrameBuffer interleavedSlices(const std::vector<std::string>& channels, int width,
                                   const float* pixels, int x0, int y0) {
  const size_t nc = channels.size();
  const size_t xStride = sizeof(float) * nc, yStride = xStride * size_t(width);
  char* base =
      (char*)pixels - ptrdiff_t(x0) * ptrdiff_t(xStride) - ptrdiff_t(y0) * ptrdiff_t(yStride);
  Imf::FrameBuffer fb;
  for (size_t c = 0; c < nc; ++c)
    fb.insert(channels[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xStride, yStride));
  return fb;
}

}  // namespace

void writeExrFile(const std::string& path, int width, int height,
                  const std::vector<std::string>& channels, std::span<const float> data,
                  const ExrAttributes& attributes, ExrCompression compression) {
  if (data.size() != size_t(width) * height * channels.size())
    throw Error(path, 0, "image size does not match its pixels");
  if (compression == ExrCompression::Zip || compression == ExrCompression::Zips) {
    const size_t rowValues = size_t(width) * channels.size();
    writeZipExrFile(
        path, width, height, channels,
        [&](int y0, int y1, float* out) {
          std::copy(data.begin() + ptrdiff_t(size_t(y0) * rowValues),
                    data.begin() + ptrdiff_t(size_t(y1) * rowValues), out);
        },
        attributes, compression == ExrCompression::Zips);
    return;
  }
  useEveryCore();
  try {
    Imf::OutputFile file(path.c_str(), flatHeader(width, height, channels, attributes, compression),
                         Imf::globalThreadCount());
    file.setFrameBuffer(interleavedSlices(channels, width, data.data(), 0, 0));
    file.writePixels(height);
  } catch (const std::exception& e) {
    throw Error(path, 0, std::string("cannot write the image: ") + e.what());
  }
}

void writeExrFile(const std::string& path, int width, int height,
                  const std::vector<std::string>& channels, const ExrRowFiller& fill,
                  const ExrAttributes& attributes, ExrCompression compression) {
  if (compression == ExrCompression::Zip || compression == ExrCompression::Zips)
    return writeZipExrFile(path, width, height, channels, fill, attributes,
                           compression == ExrCompression::Zips);
  useEveryCore();
  // Bands of whole blocks (RLE's one line, PIZ's 32), a few per core, so that
  // OpenEXR compresses a band's blocks in parallel. ZIP and ZIPS went to
  // writeZipExrFile above.
  const int band = 128;
  std::vector<float> rows(size_t(band) * size_t(width) * channels.size());
  try {
    Imf::OutputFile file(path.c_str(), flatHeader(width, height, channels, attributes, compression),
                         Imf::globalThreadCount());
    for (int y0 = 0; y0 < height; y0 += band) {
      const int y1 = std::min(height, y0 + band);
      fill(y0, y1, rows.data());
      file.setFrameBuffer(interleavedSlices(channels, width, rows.data(), 0, y0));
      file.writePixels(y1 - y0);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path, 0, std::string("cannot write the image: ") + e.what());
  }
}

void writeDeepExrFile(const std::string& path, const DeepSamples& deep,
                      const ExrAttributes& attributes) {
  const int w = deep.width, h = deep.height;
  const size_t nf = deep.channels.size() - 1;
  useEveryCore();
  try {
    Imf::Header header(w, h);
    header.compression() = Imf::ZIPS_COMPRESSION;
    header.setType(Imf::DEEPSCANLINE);
    for (size_t c = 0; c < nf; ++c)
      header.channels().insert(deep.channels[c], Imf::Channel(Imf::FLOAT));
    header.channels().insert(deep.channels.back(), Imf::Channel(Imf::UINT));
    insertAttributes(header, attributes);
    // Per pixel and channel, a pointer to the channel's value in the pixel's
    // first sample; a pixel's samples follow one another at sampleStride.
    const size_t pixels = size_t(w) * h;
    std::vector<std::vector<char*>> pointers(nf + 1, std::vector<char*>(pixels));
    size_t first = 0;
    for (size_t p = 0; p < pixels; ++p) {
      for (size_t c = 0; c < nf; ++c) pointers[c][p] = (char*)(deep.values.data() + first * nf + c);
      pointers[nf][p] = (char*)(deep.indices.data() + first);
      first += deep.counts[p];
    }
    // OpenEXR's slices take non-const pointers; writing only reads them.
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, (char*)deep.counts.data(), sizeof(uint32_t),
                                         sizeof(uint32_t) * size_t(w)));
    for (size_t c = 0; c <= nf; ++c)
      fb.insert(deep.channels[c],
                Imf::DeepSlice(c < nf ? Imf::FLOAT : Imf::UINT, (char*)pointers[c].data(),
                               sizeof(char*), sizeof(char*) * size_t(w),
                               c < nf ? sizeof(float) * nf : sizeof(uint32_t)));
    Imf::DeepScanLineOutputFile file(path.c_str(), header, Imf::globalThreadCount());
    file.setFrameBuffer(fb);
    file.writePixels(h);
  } catch (const std::exception& e) {
    throw Error(path, 0, std::string("cannot write the deep image: ") + e.what());
  }
}

// Channels in the order OpenImageIO gives them (and earlier kiln files were
// read in): layer by layer, the unnamed layer first, and in each layer R, G,
// B, A before the rest, which keep the file's (alphabetical) order.
std::vector<std::string> exrReadingOrder(std::vector<std::string> names) {
  auto rank = [](const std::string& n) {
    const std::string c = n.substr(n.rfind('.') == std::string::npos ? 0 : n.rfind('.') + 1);
    static const char* first[] = {"R", "G", "B", "A"};
    for (int i = 0; i < 4; ++i)
      if (c == first[i]) return i;
    return 4;
  };
  std::stable_sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
    const std::string la = layerOf(a), lb = layerOf(b);
    if (la != lb) return la < lb;
    return rank(a) < rank(b);
  });
  return names;
}

DecodedImage readExrFile(const std::string& path, const std::vector<std::string>* only) {
  checkExrHeader(path);
  DecodedImage img;
  img.type = DecodedImage::Type::Float;
  if (readZipExr(path, only, img)) return img;
  useEveryCore();
  try {
    Imf::InputFile file(path.c_str(), Imf::globalThreadCount());
    const Imf::Header& header = file.header();
    if (header.hasType() && Imf::isDeepData(header.type()))
      throw Error(path, 0, "is a deep image; this command needs a flat image");
    const Imath::Box2i dw = header.dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    std::vector<std::string> names;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      const Imf::Channel& ch = it.channel();
      if (ch.xSampling != 1 || ch.ySampling != 1)
        throw Error(path, 0,
                    "channel '" + printable(it.name()) +
                        "' is subsampled; kiln reads images with every channel at full "
                        "resolution");
      names.push_back(it.name());
    }
    checkExrImageSize(path, w, h, names.size());
    img.width = int(w);
    img.height = int(h);
    img.channels = kept(exrReadingOrder(names), only);
    const size_t nc = img.channels.size();
    img.values = ImageValues(size_t(w) * size_t(h) * nc);
    if (nc > 0) {
      const Imf::FrameBuffer fb =
          interleavedSlices(img.channels, int(w), img.values.data(), dw.min.x, dw.min.y);
      file.setFrameBuffer(fb);
      file.readPixels(dw.min.y, dw.max.y);
    }
    for (auto it = header.begin(); it != header.end(); ++it) {
      const Imf::Attribute& a = it.attribute();
      if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&a))
        img.metadata[it.name()] = s->value();
      else if (auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a))
        img.metadata[it.name()] = exrNumberText(f->value());
      else if (auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&a))
        img.metadata[it.name()] = exrNumberText(d->value());
      else if (auto* i = dynamic_cast<const Imf::IntAttribute*>(&a))
        img.metadata[it.name()] = std::to_string(i->value());
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path, 0, std::string("cannot read the image: ") + e.what());
  }
  return img;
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

}  // namespace kiln
