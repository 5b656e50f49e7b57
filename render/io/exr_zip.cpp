#include "render/io/exr_zip.h"

#include <libdeflate.h>

#include <cstring>
#include <new>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace kiln {

namespace {
// libdeflate's level 2: on the films' noisy floats it compresses faster than
// its level 1 and as small as zlib's level 1 (docs/speed.md).
constexpr int kDeflateLevel = 2;
}  // namespace

struct ExrZipCodec::Libdeflate {
  libdeflate_compressor* compressor = libdeflate_alloc_compressor(kDeflateLevel);
  libdeflate_decompressor* decompressor = libdeflate_alloc_decompressor();
  ~Libdeflate() {
    libdeflate_free_compressor(compressor);
    libdeflate_free_decompressor(decompressor);
  }
};

ExrZipCodec::ExrZipCodec() : lib_(std::make_unique<Libdeflate>()) {
  if (!lib_->compressor || !lib_->decompressor) throw std::bad_alloc();
}
ExrZipCodec::~ExrZipCodec() = default;

namespace {
// OpenEXR's two steps before deflating, in one pass: even bytes to the first
// half and odd ones to the second (a float's high bytes, sign and exponent,
// change little between neighbours and end up side by side), each byte then
// replaced by its difference from the one before it in that order, plus 128.
void splitAndPredict(const uint8_t* raw, size_t n, std::vector<uint8_t>& out) {
  out.resize(n);
  if (n == 0) return;
  const size_t half = (n + 1) / 2, pairs = n / 2;
  // The byte before each half's first: none for the first; the first half's
  // last byte for the second.
  uint8_t prevEven = 0, prevOdd = raw[2 * (half - 1)];
  size_t i = 0;
#if defined(__SSE2__)
  const __m128i low = _mm_set1_epi16(0x00ff), bias = _mm_set1_epi8(char(0x80));
  __m128i lastEven = _mm_setzero_si128(), lastOdd = _mm_slli_si128(_mm_cvtsi32_si128(prevOdd), 15);
  for (; i + 16 <= pairs; i += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(raw + 2 * i));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(raw + 2 * i + 16));
    const __m128i even = _mm_packus_epi16(_mm_and_si128(a, low), _mm_and_si128(b, low));
    const __m128i odd = _mm_packus_epi16(_mm_srli_epi16(a, 8), _mm_srli_epi16(b, 8));
    const __m128i beforeEven = _mm_or_si128(_mm_slli_si128(even, 1), _mm_srli_si128(lastEven, 15));
    const __m128i beforeOdd = _mm_or_si128(_mm_slli_si128(odd, 1), _mm_srli_si128(lastOdd, 15));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out.data() + i),
                     _mm_add_epi8(_mm_sub_epi8(even, beforeEven), bias));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out.data() + half + i),
                     _mm_add_epi8(_mm_sub_epi8(odd, beforeOdd), bias));
    lastEven = even;
    lastOdd = odd;
  }
  if (i > 0) {
    prevEven = raw[2 * i - 2];
    prevOdd = raw[2 * i - 1];
  }
#endif
  for (; i < pairs; ++i) {
    out[i] = uint8_t(raw[2 * i] - prevEven + 128);
    out[half + i] = uint8_t(raw[2 * i + 1] - prevOdd + 128);
    prevEven = raw[2 * i];
    prevOdd = raw[2 * i + 1];
  }
  if (n % 2) out[half - 1] = uint8_t(raw[n - 1] - prevEven + 128);
  // The first byte is stored as it is.
  out[0] = raw[0];
}
}  // namespace

const std::vector<uint8_t>& ExrZipCodec::compress(const uint8_t* raw, size_t n) {
  splitAndPredict(raw, n, predicted_);
  std::vector<uint8_t>& out = stored_;
  out.resize(libdeflate_zlib_compress_bound(lib_->compressor, n));
  const size_t size =
      libdeflate_zlib_compress(lib_->compressor, predicted_.data(), n, out.data(), out.size());
  if (size == 0 || size >= n) {
    out.assign(raw, raw + n);
    return out;
  }
  out.resize(size);
  return out;
}

namespace {
// Undoes the predictor in place: each byte becomes the running sum of the
// differences (less 128 each). A prefix sum, so sixteen bytes at a time: the
// sums within a vector by shifted adds, then the carry of the vector before.
void undoPredictor(uint8_t* t, size_t n) {
  size_t i = 0;
  uint8_t carry = 0;
#if defined(__SSE2__)
  const __m128i bias = _mm_set1_epi8(char(0x80));
  for (; i + 16 <= n; i += 16) {
    __m128i v = _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(t + i)), bias);
    v = _mm_add_epi8(v, _mm_slli_si128(v, 1));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 2));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 4));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 8));
    v = _mm_add_epi8(v, _mm_set1_epi8(char(carry)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(t + i), v);
    carry = uint8_t(_mm_extract_epi16(v, 7) >> 8);
  }
#endif
  for (; i < n; ++i) carry = t[i] = uint8_t(carry + t[i] - 128);
}
}  // namespace

bool ExrZipCodec::decompress(const uint8_t* block, size_t size, uint8_t* raw, size_t n) {
  if (size == n) {
    std::memcpy(raw, block, n);
    return true;
  }
  if (size > n) return false;
  predicted_.resize(n);
  size_t got = 0;
  if (libdeflate_zlib_decompress(lib_->decompressor, block, size, predicted_.data(), n, &got) !=
          LIBDEFLATE_SUCCESS ||
      got != n)
    return false;
  // The first byte is stored as it is; the predictor's sums start from it.
  if (n > 0) predicted_[0] = uint8_t(predicted_[0] + 128);
  undoPredictor(predicted_.data(), n);
  // The halves interleaved back: even bytes from the first, odd ones from
  // the second.
  const size_t half = (n + 1) / 2, pairs = n / 2;
  size_t i = 0;
#if defined(__SSE2__)
  for (; i + 16 <= pairs; i += 16) {
    const __m128i even = _mm_loadu_si128(reinterpret_cast<const __m128i*>(predicted_.data() + i));
    const __m128i odd =
        _mm_loadu_si128(reinterpret_cast<const __m128i*>(predicted_.data() + half + i));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(raw + 2 * i), _mm_unpacklo_epi8(even, odd));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(raw + 2 * i + 16), _mm_unpackhi_epi8(even, odd));
  }
#endif
  for (; i < pairs; ++i) {
    raw[2 * i] = predicted_[i];
    raw[2 * i + 1] = predicted_[half + i];
  }
  if (n % 2) raw[n - 1] = predicted_[half - 1];
  return true;
}

}  // namespace kiln
