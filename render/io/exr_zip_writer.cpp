#include "render/io/exr_zip_writer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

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
  std::vector<float> row, raw;  // one row as `fill` makes it; a block's rows as stored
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
  for (int c = 0; c < list->num_channels; ++c) {
    const exr_attr_string_t& name = list->entries[c].name;
    order.push_back(given.at(std::string(name.str, size_t(name.length))));
  }

  const size_t nc = channels.size(), w = size_t(width);
  const int lines = oneLinePerBlock ? 1 : 16;
  // Work goes in groups of 16 rows (one ZIP block, or sixteen ZIPS blocks):
  // made by `fill` a row at a time, packed and compressed in parallel,
  // written in order, so that no thread waits for a whole band to finish
  // and only the compressed blocks wait in the slots. A group's slot is free
  // again once the group `slots` before it has been written.
  constexpr int kGroup = 16;
  struct Group {
    int y0 = 0, y1 = 0;
    std::vector<std::vector<uint8_t>> blocks;
  };
  const size_t slots = 2 * size_t(tbb::this_task_arena::max_concurrency()) + 2;
  std::vector<Group> groups(slots);
  tbb::enumerable_thread_specific<ThreadBuffers> buffers;
  int next = 0;
  tbb::parallel_pipeline(
      slots,
      tbb::make_filter<void, Group*>(tbb::filter_mode::serial_in_order,
                                     [&](tbb::flow_control& fc) -> Group* {
                                       if (next * kGroup >= height) {
                                         fc.stop();
                                         return nullptr;
                                       }
                                       Group* g = &groups[size_t(next) % slots];
                                       g->y0 = next * kGroup;
                                       g->y1 = std::min(height, g->y0 + kGroup);
                                       ++next;
                                       return g;
                                     }) &
          tbb::make_filter<Group*, Group*>(
              tbb::filter_mode::parallel,
              [&](Group* g) {
                ThreadBuffers& t = buffers.local();
                t.row.resize(w * nc);
                g->blocks.resize(size_t((g->y1 - g->y0 + lines - 1) / lines));
                for (size_t b = 0; b < g->blocks.size(); ++b) {
                  const int first = g->y0 + int(b) * lines, last = std::min(g->y1, first + lines);
                  t.raw.resize(size_t(last - first) * w * nc);
                  float* to = t.raw.data();
                  for (int y = first; y < last; ++y, to += w * nc) {
                    fill(y, y + 1, t.row.data());
                    const float* row = t.row.data();
                    // A run of pixels at a time, whose channels stay in the
                    // first-level cache while each goes to its own row.
                    constexpr size_t kRun = 32;
                    for (size_t x0 = 0; x0 < w; x0 += kRun) {
                      const size_t x1 = std::min(w, x0 + kRun);
                      for (size_t j = 0; j < nc; ++j) {
                        const size_t c = order[j];
                        float* out = to + j * w;
                        for (size_t x = x0; x < x1; ++x) out[x] = row[x * nc + c];
                      }
                    }
                  }
                  const std::vector<uint8_t>& packed = t.codec.compress(
                      reinterpret_cast<const uint8_t*>(t.raw.data()), t.raw.size() * sizeof(float));
                  g->blocks[b].assign(packed.begin(), packed.end());
                }
                return g;
              }) &
          tbb::make_filter<Group*, void>(tbb::filter_mode::serial_in_order, [&](Group* g) {
            for (size_t b = 0; b < g->blocks.size(); ++b)
              file.check(exr_write_scanline_chunk(ctx, part, g->y0 + int(b) * lines,
                                                  g->blocks[b].data(), g->blocks[b].size()));
          }));
  file.finish();
}

}  // namespace kiln
