#include "render/io/exr_zip_writer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <map>

#include "render/io/exr_core_file.h"
#include "render/io/exr_zip.h"

namespace kiln {

static_assert(std::endian::native == std::endian::little,
              "EXR blocks are little-endian floats, copied as they are in memory");

namespace {

struct ThreadBuffers {
  ExrZipCodec codec;
  std::vector<float> raw;
};

}  // namespace

void writeZipExrFile(const std::string& path, int width, int height,
                     const std::vector<std::string>& channels, const ExrRowFiller& fill,
                     const ExrAttributes& attributes, bool oneLinePerBlock) {
  ExrCoreFile file(path, ExrCoreFile::Mode::Write);
  exr_context_t ctx = file.get();
  int part = 0;
  file.check(exr_add_part(ctx, nullptr, EXR_STORAGE_SCANLINE, &part));
  file.check(exr_initialize_required_attr_simple(
      ctx, part, width, height, oneLinePerBlock ? EXR_COMPRESSION_ZIPS : EXR_COMPRESSION_ZIP));
  for (const std::string& c : channels)
    file.check(exr_result_t(exr_add_channel(ctx, part, c.c_str(), EXR_PIXEL_FLOAT,
                                            EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1)));
  // A key given both as a string and as a number is written as the number.
  for (const auto& [k, v] : attributes.strings)
    if (!attributes.numbers.count(k))
      file.check(exr_attr_set_string(ctx, part, k.c_str(), v.c_str()));
  for (const auto& [k, v] : attributes.numbers)
    file.check(exr_attr_set_float(ctx, part, k.c_str(), float(v)));
  file.check(exr_write_header(ctx));

  // A block holds its lines' channels one after another in the file's
  // (sorted) channel order, each a line of floats.
  const exr_attr_chlist_t* list = nullptr;
  file.check(exr_get_channels(ctx, part, &list));
  std::map<std::string, size_t> given;
  for (size_t c = 0; c < channels.size(); ++c) given[channels[c]] = c;
  std::vector<size_t> order;
  for (int c = 0; c < list->num_channels; ++c) order.push_back(given.at(list->entries[c].name.str));

  const size_t nc = channels.size(), w = size_t(width);
  const int lines = oneLinePerBlock ? 1 : 16;
  // Bands of whole blocks, several per core, compressed in parallel.
  const int band = 128;
  std::vector<float> rows(size_t(band) * w * nc);
  std::vector<std::vector<uint8_t>> blocks(size_t(band / lines));
  tbb::enumerable_thread_specific<ThreadBuffers> buffers;
  for (int y0 = 0; y0 < height; y0 += band) {
    const int y1 = std::min(height, y0 + band);
    fill(y0, y1, rows.data());
    const int count = (y1 - y0 + lines - 1) / lines;
    tbb::parallel_for(0, count, [&](int b) {
      ThreadBuffers& t = buffers.local();
      const int first = y0 + b * lines, last = std::min(y1, first + lines);
      t.raw.resize(size_t(last - first) * w * nc);
      float* to = t.raw.data();
      for (int y = first; y < last; ++y) {
        const float* row = rows.data() + size_t(y - y0) * w * nc;
        for (size_t c : order)
          for (size_t x = 0; x < w; ++x) *to++ = row[x * nc + c];
      }
      const std::vector<uint8_t>& packed = t.codec.compress(
          reinterpret_cast<const uint8_t*>(t.raw.data()), t.raw.size() * sizeof(float));
      blocks[size_t(b)].assign(packed.begin(), packed.end());
    });
    for (int b = 0; b < count; ++b)
      file.check(exr_write_scanline_chunk(ctx, part, y0 + b * lines, blocks[size_t(b)].data(),
                                          blocks[size_t(b)].size()));
  }
  file.finish();
}

}  // namespace kiln
