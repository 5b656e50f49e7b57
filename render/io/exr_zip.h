// OpenEXR's ZIP and ZIPS block codec, with libdeflate in place of zlib.
//
// A ZIP block is a chunk's bytes split into its even and its odd bytes, each
// byte then replaced by its difference from the one before (plus 128), and
// the whole compressed as a zlib stream (OpenEXR's ImfZip). libdeflate writes
// and reads the same zlib streams faster than zlib does (docs/speed.md), so
// Kiln's stage files go through this codec and any OpenEXR reader still reads
// them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace kiln {

// One thread's compressor and buffers; not shared between threads.
class ExrZipCodec {
 public:
  ExrZipCodec();
  ~ExrZipCodec();
  ExrZipCodec(const ExrZipCodec&) = delete;
  ExrZipCodec& operator=(const ExrZipCodec&) = delete;

  // The block of `raw` (n bytes) as OpenEXR stores it: the compressed bytes,
  // or `raw` itself where compression would not make it smaller (a reader
  // tells the two apart by the size). Valid until the next call.
  const std::vector<uint8_t>& compress(const uint8_t* raw, size_t n);
  // The inverse: a stored block of `size` bytes into the `n` bytes of `raw`.
  // False when the block is not one (damaged, or of another size).
  bool decompress(const uint8_t* block, size_t size, uint8_t* raw, size_t n);

 private:
  struct Libdeflate;
  std::unique_ptr<Libdeflate> lib_;
  // The bytes split and predicted (what is deflated), and a block as stored.
  std::vector<uint8_t> predicted_, stored_;
};

}  // namespace kiln
