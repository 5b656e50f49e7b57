// Per-pixel statistics of the samples: mean, variance of the mean, means of
// the two half buffers, the sample count, and the same for each feature
// (albedo, normal, distance) and for the radiance split into its emission
// and the rest.
//
// A pixel holds exact sums, not running means: each sample value is rounded
// once to a fixed-point integer (2^-32 steps) and the Film adds integers. Sums
// of integers do not depend on the order they were added in, so a Film is
// bitwise the same whatever the thread count, the tile order, the passes or
// the shards its samples came from, and merging films (kiln merge) gives
// bitwise the film of one render with all their samples. Means and variances
// are derived from the sums when asked for. The sums are kept in 64 and 128
// bits while they fit (CompactSums) and in 128 and 192 bits (PixelSums) once
// a pixel's would not, so the film is exact over its whole range and an
// ordinary pixel takes little more than half the wide form's memory.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <tbb/concurrent_vector.h>

#include "render/core/zeroed_allocator.h"
#include "render/integrators/integrator.h"
#include "render/samplers/sampler.h"

namespace kiln {

// The values one sample contributes, in this order: R G B, albedo RGB,
// normal XYZ, distance, emission RGB (PathSample::emission), and the rest
// of the radiance RGB (R G B minus emission), whose own variance the
// filters need for what they smooth.
inline constexpr int kSampleValues = 16;
inline constexpr int kEmissionValue = 10, kRestValue = 13;
// The rest's fixed-point value is the colour's less the emission's (each
// rounded once), so its sums are theirs less the emission's, exactly: a
// film keeps the sums of the values before the rest alone, and the squares
// of all.
inline constexpr int kSummedValues = kRestValue;

// Fixed point of the sums: a value v is stored as round(v * 2^32), so the
// film resolves 2^-33 (1.2e-10) absolutely. A sample with any value beyond
// +-2^51 (2.25e15; radiance 1e12 is well inside) is dropped and counted apart
// from NaN/Inf, so that a fixed-point value fits 84 bits, its square 166, and
// 2^24 squares the 192-bit sum.
inline constexpr int kFixedPointBits = 32;
inline constexpr double kFilmValueLimit = 0x1p51;

// The most samples one pixel holds: what the EXR's float spp channel counts
// exactly.
inline constexpr uint32_t kMaxPixelSamples = 1u << 24;

__extension__ typedef __int128 Int128;
__extension__ typedef unsigned __int128 UInt128;

// An unsigned 192-bit integer, modulo 2^192: the sum of squares.
struct UInt192 {
  uint64_t w[3] = {0, 0, 0};  // little-endian words
  void add(UInt128 v);
  void add(const UInt192& o);
  bool operator==(const UInt192& o) const = default;
};

// The exact state of one pixel.
struct PixelSums {
  uint32_t n = 0, nA = 0, nB = 0;
  std::array<Int128, kSampleValues> sum{}, sumA{};  // fixed point, over all and half A
  std::array<UInt192, kSampleValues> sumSq{};       // squares of the fixed-point values
  void add(const std::array<float, kSampleValues>& v, int half);
  void add(const PixelSums& o);
  bool operator==(const PixelSums& o) const = default;
};

// The same exact state in the narrow form a Film keeps a pixel in while its
// sums fit: 64-bit sums and 128-bit sums of squares, 32 bytes a value instead
// of 56, and the rest's squares alone (its sums are derived). Every ordinary
// pixel fits (a sum reaches 2^63 only past 2^31 in
// value units, a sum of squares 2^128 only past 2^64), so the film takes a
// little over half the memory; a pixel that would overflow moves, whole and
// exact, to a PixelSums of its own (Film::add), so nothing is rounded.
struct CompactSums {
  uint32_t n = 0, nA = 0, nB = 0;
  uint32_t wide = 0;  // 0, or 1 + the index of this pixel's PixelSums in the film's wide table
  std::array<int64_t, kSummedValues> sum{}, sumA{};
  std::array<UInt128, kSampleValues> sumSq{};
  // Adds the sample and returns true, or returns false and changes nothing
  // when a sum would no longer fit.
  bool add(const std::array<float, kSampleValues>& v, int half);
  // False when `s` does not fit the narrow form, or its rest's sums are not
  // the colour's less the emission's (a checkpoint of an earlier version).
  bool assign(const PixelSums& s);
  PixelSums widen() const;
};

// What a pixel's sums mean, in double.
struct PixelStats {
  uint32_t n = 0, nA = 0, nB = 0;
  // Means over all samples and over each half; M2 = sum of squared deviations.
  std::array<double, kSampleValues> mean{}, m2{}, meanA{}, meanB{};

  double varianceOfMean(int k) const { return n >= 2 ? m2[k] / (double(n) * (n - 1)) : 0.0; }
};
PixelStats statsOf(const PixelSums& s);
PixelStats statsOf(const CompactSums& s);  // bitwise statsOf(s.widen())
// The nearest sums to given statistics (a film read back from its EXR floats).
PixelSums sumsFrom(const PixelStats& p);

// What a retired pixel keeps (Film::startRetiring): the floats its EXR
// holds, made from its statistics and rejected count by `fill`, and where
// among them its counts are, so that the film still knows how many samples
// it took.
struct RecordFormat {
  int channels = 0;
  std::function<void(const PixelStats&, uint32_t rejected, float* out)> fill;
  int countAt = -1, countAAt = -1, countBAt = -1;
};

class Film {
 public:
  Film() = default;
  Film(int width, int height, bool keepSamples = false);

  int width() const { return w_; }
  int height() const { return h_; }
  // Returns false (and counts it) when the sample holds a NaN, an Inf or a
  // value beyond kFilmValueLimit (counted in outOfRangeSamples too).
  bool add(int x, int y, uint64_t sampleIndex, const PathSample& s);

  // Both throw for a retired pixel, whose sums are gone (read its record).
  PixelStats pixel(int x, int y) const { return statsOfCell(cell(x, y)); }
  PixelSums sums(int x, int y) const {
    const CompactSums& c = cell(x, y);
    return c.wide ? wide_[c.wide - 1] : c.widen();
  }
  // Pixels whose sums outgrew the narrow form.
  size_t widePixels() const { return wide_.size(); }
  // Samples dropped at this pixel.
  uint32_t rejected(int x, int y) const { return rejected_[size_t(y) * w_ + x]; }
  // Each pixel holds the contiguous sample indices [first, taken): its first
  // index (0 unless the film is a shard), and the next sample's index, so that
  // more passes continue each pixel's sequence (and its half buffers).
  uint64_t first(int x, int y) const { return first_.empty() ? 0 : first_[size_t(y) * w_ + x]; }
  uint64_t taken(int x, int y) const {
    const size_t i = size_t(y) * w_ + x;
    return first(x, y) + uint64_t(retired(x, y) ? retiredCount(x, y) : cell(x, y).n) + rejected_[i];
  }
  // True until a sample is added or a pixel set: every pixel is empty and
  // starts at index 0, so a render need not read (and so touch) its pages.
  bool blank() const { return blank_.load(std::memory_order_relaxed); }
  // Starts an empty pixel at sample index `index` (a shard's range).
  void setFirst(int x, int y, uint64_t index);
  // Restores a pixel's state (a film read back from a file).
  void setPixel(int x, int y, const PixelSums& s, uint32_t rejected, uint64_t first = 0);
  uint64_t rejectedSamples() const;
  // Of the rejected samples, those dropped for a finite value beyond
  // kFilmValueLimit (this film's own adds and merges; not kept by files).
  uint64_t outOfRangeSamples() const { return outOfRange_.load(); }
  uint64_t totalSamples() const;
  // Samples taken over all pixels, kept or dropped.
  uint64_t takenSamples() const { return totalSamples() + rejectedSamples(); }
  // Memory one pixel takes, for refusing a film the machine cannot hold.
  static constexpr size_t kBytesPerPixel =
      sizeof(CompactSums) + sizeof(uint32_t) + sizeof(uint64_t);
  // The same for a film that retires its pixels into records of
  // `recordChannels` floats (startRetiring): the records and the rejected
  // counts; the blocks in flight are a few per thread, whatever the size.
  static constexpr size_t retiringBytesPerPixel(int recordChannels) {
    return size_t(recordChannels) * sizeof(float) + sizeof(uint32_t);
  }

  // Retiring, for a render that gives each pixel all its samples at once
  // and writes only its EXR: the exact sums are then needed only while a
  // pixel takes samples. From startRetiring() (on a blank film without kept
  // samples) the sums are held a block of kBlockSide x kBlockSide pixels at
  // a time (blocks row by row, as the render's tiles), each block's memory
  // taken from a pool when the block is first written; once every pixel of
  // a block has taken its last sample, retireBlock() turns them into their
  // records and returns the memory to the pool. The film then holds its
  // records (what the EXR holds) and the blocks in flight instead of every
  // exact sum.
  static constexpr int kBlockSide = 16;
  void startRetiring(RecordFormat format);
  bool retiring() const { return bool(blocks_); }
  int blocksX() const { return (w_ + kBlockSide - 1) / kBlockSide; }
  int blockCount() const { return blocksX() * ((h_ + kBlockSide - 1) / kBlockSide); }
  // No thread may add to the block's pixels during or after the call.
  void retireBlock(int block);
  bool retired(int x, int y) const;
  std::span<const float> record(int x, int y) const;
  const RecordFormat& recordFormat() const;
  // Restores a retired pixel (a checkpoint's): every pixel of its block
  // must be restored so before the film is read.
  void setRetired(int x, int y, std::span<const float> record, uint32_t rejected,
                  uint64_t first = 0);

  // One entry per accepted sample when keepSamples was set: the values and the
  // sample index.
  struct StoredSample {
    std::array<float, kSampleValues> v;
    uint64_t index;
  };
  bool keepsSamples() const { return keep_; }
  const std::vector<StoredSample>& samples(int x, int y) const {
    return stored_[size_t(y) * w_ + x];
  }

  // Adds `other`'s samples; per pixel the two ranges must be adjacent (or one
  // empty). Throws kiln::Error naming the pixel otherwise.
  void merge(const Film& other);

 private:
  friend class FilmMerger;
  int w_ = 0, h_ = 0;
  bool keep_ = false;
  // Zeroed by the system, not cleared up front: a large film's pages are
  // first touched by the threads that render into them.
  // px_[i].n, nA and nB are the pixel's counts in either form.
  std::vector<CompactSums, ZeroedAllocator<CompactSums>> px_;
  // While retiring: the blocks' sums, the pool and the records (film.cpp),
  // copied whole with the film.
  struct Blocks;
  struct BlocksPtr {
    std::unique_ptr<Blocks> p;
    BlocksPtr();
    BlocksPtr(const BlocksPtr& o);
    BlocksPtr(BlocksPtr&& o) noexcept;
    BlocksPtr& operator=(const BlocksPtr& o);
    BlocksPtr& operator=(BlocksPtr&& o) noexcept;
    ~BlocksPtr();
    explicit operator bool() const { return bool(p); }
  } blocks_;
  const CompactSums& cell(int x, int y) const {
    return blocks_ ? blockCell(x, y) : px_[size_t(y) * w_ + x];
  }
  CompactSums& writableCell(int x, int y) {
    return blocks_ ? writableBlockCell(x, y) : px_[size_t(y) * w_ + x];
  }
  const CompactSums& blockCell(int x, int y) const;
  CompactSums& writableBlockCell(int x, int y);
  size_t blockOf(int x, int y) const {
    return size_t(y / kBlockSide) * size_t(blocksX()) + size_t(x / kBlockSide);
  }
  static size_t inBlock(int x, int y) {
    return size_t(y % kBlockSide) * kBlockSide + size_t(x % kBlockSide);
  }
  uint32_t retiredCount(int x, int y) const;
  PixelStats statsOfCell(const CompactSums& c) const {
    return c.wide ? statsOf(wide_[c.wide - 1]) : statsOf(c);
  }
  // The pixels that left the narrow form; a pixel is only ever added to by
  // one thread at a time, but different threads may append here at once.
  tbb::concurrent_vector<PixelSums> wide_;
  // Moves the pixel c to the wide table, holding s.
  void promote(CompactSums& c, const PixelSums& s);
  std::vector<uint32_t, ZeroedAllocator<uint32_t>> rejected_;  // per pixel: no shared counter
  std::vector<uint64_t> first_;  // empty while every pixel starts at 0
  std::vector<std::vector<StoredSample>> stored_;
  // Rare enough that threads may share it; copied as its value.
  struct Counter : std::atomic<uint64_t> {
    Counter() : std::atomic<uint64_t>(0) {}
    Counter(const Counter& o) : std::atomic<uint64_t>(o.load()) {}
    Counter& operator=(const Counter& o) {
      store(o.load());
      return *this;
    }
  } outOfRange_;
  struct Flag : std::atomic<bool> {
    Flag() : std::atomic<bool>(true) {}
    Flag(const Flag& o) : std::atomic<bool>(o.load()) {}
    Flag& operator=(const Flag& o) {
      store(o.load());
      return *this;
    }
  } blank_;
};

// The film of all `parts`' samples: per pixel, the parts' ranges sorted by
// their first index must follow one another with no gap and no overlap. Throws
// kiln::Error naming the pixel and the parts (by `names`) otherwise, or when
// the sizes differ.
Film mergeFilms(const std::vector<const Film*>& parts, const std::vector<std::string>& names);

// The same, one part at a time: each part's sums go into the merged film as
// it is added, and of the part only its per-pixel sample range (16 bytes a
// pixel) is kept, so a caller need hold one part beside the merged film, not
// all of them. The sums are integers, so the order of the parts changes
// nothing; finish() checks the ranges as mergeFilms does.
class FilmMerger {
 public:
  // Throws when the part's size differs from the first's.
  void add(const Film& part, const std::string& name);
  Film finish();

 private:
  struct Span {
    uint64_t first, end;
  };
  Film out_;
  bool keep_ = true;
  std::vector<std::string> names_;
  std::vector<std::vector<Span>> spans_;  // per part, per pixel
};

}  // namespace kiln
