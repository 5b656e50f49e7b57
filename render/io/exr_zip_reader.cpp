#include "render/io/exr_zip_reader.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <bit>
#include <cstring>
#include <exception>

#include "render/core/error.h"
#include "render/io/exr_file.h"
#include "render/io/exr_zip.h"

namespace kiln {

static_assert(std::endian::native == std::endian::little,
              "EXR blocks are little-endian floats, copied as they are in memory");

ZipExrReader::ZipExrReader(const std::string& path)
    : path_(path), file_(path, ExrCoreFile::Mode::Read) {
  exr_context_t ctx = file_.get();
  int parts = 0;
  exr_storage_t storage;
  exr_compression_t compression;
  if (exr_get_count(ctx, &parts) != EXR_ERR_SUCCESS || parts != 1 ||
      exr_get_storage(ctx, 0, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE ||
      exr_get_compression(ctx, 0, &compression) != EXR_ERR_SUCCESS ||
      (compression != EXR_COMPRESSION_ZIP && compression != EXR_COMPRESSION_ZIPS))
    return;
  const exr_attr_chlist_t* list = nullptr;
  exr_attr_box2i_t window;
  int32_t lines = 0;
  if (exr_get_channels(ctx, 0, &list) != EXR_ERR_SUCCESS || !list ||
      exr_get_data_window(ctx, 0, &window) != EXR_ERR_SUCCESS ||
      exr_get_scanlines_per_chunk(ctx, 0, &lines) != EXR_ERR_SUCCESS || lines < 1)
    return;
  for (int c = 0; c < list->num_channels; ++c) {
    const exr_attr_chlist_entry_t& e = list->entries[c];
    if (e.pixel_type != EXR_PIXEL_FLOAT || e.x_sampling != 1 || e.y_sampling != 1) return;
    channels_.emplace_back(e.name.str, size_t(e.name.length));
  }
  width_ = int(int64_t(window.max.x) - window.min.x + 1);
  height_ = int(int64_t(window.max.y) - window.min.y + 1);
  minY_ = window.min.y;
  lines_ = lines;
  readable_ = !channels_.empty() && width_ > 0 && height_ > 0;
}

std::map<std::string, std::string> ZipExrReader::metadata() const {
  std::map<std::string, std::string> m;
  int32_t count = 0;
  file_.check(exr_get_attribute_count(file_.get(), 0, &count));
  for (int32_t i = 0; i < count; ++i) {
    const exr_attribute_t* a = nullptr;
    file_.check(exr_get_attribute_by_index(file_.get(), 0, EXR_ATTR_LIST_FILE_ORDER, i, &a));
    const std::string name(a->name, a->name_length);
    if (a->type == EXR_ATTR_STRING)
      m[name] = std::string(a->string->str, size_t(a->string->length));
    else if (a->type == EXR_ATTR_FLOAT)
      m[name] = exrNumberText(a->f);
    else if (a->type == EXR_ATTR_DOUBLE)
      m[name] = exrNumberText(a->d);
    else if (a->type == EXR_ATTR_INT)
      m[name] = std::to_string(a->i);
  }
  return m;
}

void ZipExrReader::decodeBlock(int b, BlockBuffers& t) const {
  const size_t nc = channels_.size(), w = size_t(width_);
  const int y0 = b * lines_, y1 = std::min(height_, y0 + lines_);
  const size_t n = size_t(y1 - y0) * w * nc * sizeof(float);
  exr_chunk_info_t info;
  file_.check(exr_read_scanline_chunk_info(file_.get(), 0, minY_ + y0, &info));
  if (info.unpacked_size != n || info.packed_size > n)
    throw Error(path_, 0,
                "cannot read the image: block " + std::to_string(b) +
                    " does not hold its lines' pixels; the file is damaged");
  t.packed.resize(size_t(info.packed_size));
  file_.check(exr_read_chunk(file_.get(), 0, &info, t.packed.data()));
  t.raw.resize(n / sizeof(float));
  if (!t.codec.decompress(t.packed.data(), t.packed.size(),
                          reinterpret_cast<uint8_t*>(t.raw.data()), n))
    throw Error(path_, 0,
                "cannot read the image: block " + std::to_string(b) +
                    " does not inflate to its pixels; the file is damaged");
  t.block = b;
}

void ZipExrReader::read(const std::vector<Target>& to) const {
  tbb::enumerable_thread_specific<BlockBuffers> buffers;
  const size_t nc = channels_.size(), w = size_t(width_);
  const int blocks = (height_ + lines_ - 1) / lines_;
  // Each block stops at its first failure; the error reported is the first
  // block's, as a serial read would find it.
  std::vector<std::exception_ptr> failed(static_cast<size_t>(blocks));
  tbb::parallel_for(0, blocks, [&](int b) {
    try {
      BlockBuffers& t = buffers.local();
      decodeBlock(b, t);
      // Per line, each channel's values one after another.
      const float* from = t.raw.data();
      for (int y = b * lines_; y < std::min(height_, (b + 1) * lines_); ++y)
        for (size_t c = 0; c < nc; ++c, from += w) {
          if (!to[c].base) continue;
          float* row = to[c].base + size_t(y) * w * to[c].stride;
          for (size_t x = 0; x < w; ++x) row[x * to[c].stride] = from[x];
        }
    } catch (...) {
      failed[size_t(b)] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
}

const float* ZipExrReader::line(int y, BlockBuffers& t) const {
  const int b = y / lines_;
  if (t.block != b) decodeBlock(b, t);
  return t.raw.data() + size_t(y - b * lines_) * size_t(width_) * channels_.size();
}

}  // namespace kiln
