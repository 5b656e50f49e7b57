#include "render/film/film.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "render/core/error.h"

namespace kiln {

namespace {

constexpr double kTwo32 = 4294967296.0;
constexpr double kTwo64 = kTwo32 * kTwo32;

// s rounded to the nearest integer (ties to even, as nearbyint). Every
// ordinary value fits 64 bits, where the rounding is one instruction.
Int128 roundToInteger(double s) {
  if (std::fabs(s) < 0x1p62) return std::llrint(s);
  return Int128(std::nearbyint(s));
}
// v * 2^32 rounded to the nearest integer; |v| <= 2^51, so it fits 84 bits
// (exact in double: a float's 24 bits times a power of two, rounded once).
Int128 toFixed(float v) {
  return roundToInteger(double(v) * kTwo32);
}

// Adds v * 2^64 (a carry into the upper two words).
void addShifted64(UInt192& x, UInt128 v) {
  const UInt128 lo = UInt128(x.w[1]) + uint64_t(v);
  x.w[1] = uint64_t(lo);
  x.w[2] += uint64_t(lo >> 64) + uint64_t(v >> 64);
}

UInt192 negate(UInt192 x) {
  for (uint64_t& w : x.w) w = ~w;
  x.add(UInt128(1));
  return x;
}

// q^2 for q < 2^95, as (hi 2^64 + lo)^2 = lo^2 + 2 lo hi 2^64 + hi^2 2^128.
UInt192 square(UInt128 q) {
  const uint64_t lo = uint64_t(q), hi = uint64_t(q >> 64);
  UInt192 r;
  r.add(UInt128(lo) * lo);
  if (hi == 0) return r;  // every ordinary value
  addShifted64(r, 2 * UInt128(lo) * hi);
  r.w[2] += hi * hi;
  return r;
}

// a * n for a < 2^160, n < 2^32.
UInt192 multiply(const UInt192& a, uint32_t n) {
  UInt192 r;
  r.add(UInt128(a.w[0]) * n);
  addShifted64(r, UInt128(a.w[1]) * n);
  r.w[2] += a.w[2] * n;
  return r;
}

double toDouble(const UInt192& x) {
  return double(x.w[2]) * kTwo64 * kTwo64 + double(x.w[1]) * kTwo64 + double(x.w[0]);
}

UInt192 fromDouble(double x) {  // x >= 0, rounded down to an integer
  UInt192 r;
  // Ordinary squares fit 63 bits, where truncating is rounding down.
  if (x < 0x1p63) {
    r.w[0] = uint64_t(int64_t(x));
    return r;
  }
  const double w2 = std::floor(x / (kTwo64 * kTwo64));
  x -= w2 * kTwo64 * kTwo64;
  const double w1 = std::floor(x / kTwo64);
  x -= w1 * kTwo64;
  r.w[2] = uint64_t(w2);
  r.w[1] = uint64_t(w1);
  r.w[0] = uint64_t(std::floor(x));
  return r;
}

// s = a * n + r with 0 <= r < n (floor division). Sums of ordinary values
// fit 64 bits, whose division is a fraction of the cost of a 128-bit one.
void divideFloor(Int128 s, uint32_t n, Int128& a, Int128& r) {
  if (s >= INT64_MIN && s <= INT64_MAX) {
    const int64_t s64 = int64_t(s);
    a = s64 / int64_t(n);
    r = s64 % int64_t(n);
  } else {
    a = s / n;
    r = s % n;
  }
  if (r < 0) {
    r += n;
    a -= 1;
  }
}

// A mean from the floor quotient a and remainder r of its fixed-point sum
// by the count n, and M2 from the squares about a: the double steps every
// form of the statistics shares, so that they agree bitwise.
double meanFrom(double a, double r, double n) {
  return (a + r / n) / kTwo32;
}
double m2From(double squares, double r, double n) {
  return std::max(0.0, squares - r * r / n) / kTwo64;
}

double meanOf(Int128 s, uint32_t n) {
  if (n == 0) return 0.0;
  Int128 a, r;
  divideFloor(s, n, a, r);
  return meanFrom(double(a), double(r), n);
}

// sumSq - (a^2 n + 2 a r), modulo 2^192, for s = a n + r.
UInt192 squaresAboutMean(const UInt192& sumSq, Int128 a, Int128 r, uint32_t n) {
  // Ordinary pixels (sumSq < 2^126, |a| < 2^47): every term and the result
  // fit a signed 128-bit integer, sign-extended to the same value mod 2^192.
  if (sumSq.w[2] == 0 && (sumSq.w[1] >> 62) == 0 && a > -(Int128(1) << 47) &&
      a < (Int128(1) << 47)) {
    const Int128 d =
        Int128(UInt128(sumSq.w[0]) | (UInt128(sumSq.w[1]) << 64)) - a * a * n - 2 * a * r;
    UInt192 out;
    out.w[0] = uint64_t(UInt128(d));
    out.w[1] = uint64_t(UInt128(d) >> 64);
    out.w[2] = d < 0 ? ~uint64_t(0) : 0;
    return out;
  }
  const UInt128 ua = UInt128(a < 0 ? -a : a);
  UInt192 d = sumSq;
  d.add(negate(multiply(square(ua), n)));
  const Int128 t = 2 * a * r;
  UInt192 tw;
  tw.add(UInt128(t < 0 ? -t : t));
  d.add(t < 0 ? tw : negate(tw));
  return d;
}

// Value k's statistics from its sums, for p.n > 0.
void valueStats(Int128 sum, Int128 sumA, const UInt192& sumSq, int k, PixelStats& p) {
  Int128 a, r;
  divideFloor(sum, p.n, a, r);
  p.mean[k] = meanFrom(double(a), double(r), p.n);
  // sum of (q - mean)^2 = sumSq - sum^2 / n = d - r^2 / n, with d >= r^2 / n.
  p.m2[k] = m2From(toDouble(squaresAboutMean(sumSq, a, r, p.n)), double(r), p.n);
  p.meanA[k] = meanOf(sumA, p.nA);
  p.meanB[k] = meanOf(sum - sumA, p.nB);
}

UInt192 toUInt192(UInt128 v) {
  UInt192 r;
  r.w[0] = uint64_t(v);
  r.w[1] = uint64_t(v >> 64);
  return r;
}

// The rest's value k (kSummedValues <= k < kSampleValues) of an array of
// per-value integers (fixed-point values, their sums or half sums): the
// colour's less the emission's.
template <class Values>
Int128 restFrom(const Values& a, int k) {
  return Int128(a[size_t(k - kRestValue)]) - Int128(a[size_t(k - kRestValue + kEmissionValue)]);
}
void deriveRest(std::array<Int128, kSampleValues>& a) {
  for (int k = kSummedValues; k < kSampleValues; ++k) a[size_t(k)] = restFrom(a, k);
}
bool restIsDerived(const std::array<Int128, kSampleValues>& a) {
  for (int k = kSummedValues; k < kSampleValues; ++k)
    if (a[size_t(k)] != restFrom(a, k)) return false;
  return true;
}

// A sample's fixed-point values, the rest's derived.
std::array<Int128, kSampleValues> fixedValues(const std::array<float, kSampleValues>& v) {
  std::array<Int128, kSampleValues> q;
  for (int k = 0; k < kSummedValues; ++k) q[size_t(k)] = toFixed(v[size_t(k)]);
  deriveRest(q);
  return q;
}

template <class Sums>
PixelStats countsOf(const Sums& s) {
  PixelStats p;
  p.n = s.n;
  p.nA = s.nA;
  p.nB = s.nB;
  return p;
}

// floor(s / n) and s mod n through a reciprocal: for |s| < 2^51 the rounded
// product s * (1 / n) is within one of s / n, so one correction step makes
// the quotient exact, at a fraction of the cost of an integer division.
constexpr int64_t kReciprocalLimit = int64_t(1) << 51;

struct Divisor {
  int64_t n;
  double inverse;
  explicit Divisor(uint32_t count) : n(count), inverse(1.0 / count) {}

  void divideFloor(int64_t s, int64_t& a, int64_t& r) const {
    if (s <= -kReciprocalLimit || s >= kReciprocalLimit) {
      a = s / n;
      r = s % n;
    } else {
      a = int64_t(double(s) * inverse);
      r = s - a * n;
      if (r >= n) {
        ++a;
        r -= n;
      }
    }
    if (r < 0) {
      --a;
      r += n;
    }
  }
  // meanOf(s, n).
  double mean(int64_t s) const {
    int64_t a, r;
    divideFloor(s, a, r);
    return meanFrom(double(a), double(r), double(n));
  }
};

// statsOf for a compact pixel whose sums lie within +-2^51 and whose squares'
// sums below 2^126 (every ordinary pixel): the same integers and the same
// double operations as valueStats, so bitwise its result, with the divisions
// by the counts done through reciprocals and the sums in 64 bits. Returns
// false, with p unchanged, for any other pixel.
bool ordinaryStats(const CompactSums& s, PixelStats& p) {
  for (int k = 0; k < kSummedValues; ++k)
    if (s.sum[k] <= -kReciprocalLimit || s.sum[k] >= kReciprocalLimit ||
        s.sumA[k] <= -kReciprocalLimit || s.sumA[k] >= kReciprocalLimit)
      return false;
  for (int k = 0; k < kSampleValues; ++k)
    if ((uint64_t(s.sumSq[k] >> 64) >> 62) != 0) return false;
  const Divisor all(s.n), halfA(s.nA ? s.nA : 1), halfB(s.nB ? s.nB : 1);
  const double n = double(s.n);
  for (int k = 0; k < kSampleValues; ++k) {
    // The rest's sums (the colour's less the emission's) lie within +-2^52.
    const int64_t sum = k < kSummedValues ? s.sum[k] : int64_t(restFrom(s.sum, k));
    const int64_t sumA = k < kSummedValues ? s.sumA[k] : int64_t(restFrom(s.sumA, k));
    int64_t a, r;
    all.divideFloor(sum, a, r);
    p.mean[k] = meanFrom(double(a), double(r), n);
    // The squares about a (squaresAboutMean): never negative and below 2^127,
    // with every term of the difference within a signed 128-bit integer.
    const UInt128 d =
        UInt128(Int128(s.sumSq[k]) - Int128(a) * a * int64_t(s.n) - 2 * Int128(a) * r);
    const double squares = double(uint64_t(d >> 64)) * kTwo64 + double(uint64_t(d));
    p.m2[k] = m2From(squares, double(r), n);
    p.meanA[k] = s.nA ? halfA.mean(sumA) : 0.0;
    p.meanB[k] = s.nB ? halfB.mean(sum - sumA) : 0.0;
  }
  return true;
}

}  // namespace

void UInt192::add(UInt128 v) {
  const UInt128 lo = UInt128(w[0]) + uint64_t(v);
  w[0] = uint64_t(lo);
  addShifted64(*this, (lo >> 64) + (v >> 64));
}

void UInt192::add(const UInt192& o) {
  add(UInt128(o.w[0]) | (UInt128(o.w[1]) << 64));
  w[2] += o.w[2];
}

void PixelSums::add(const std::array<float, kSampleValues>& v, int half) {
  ++n;
  ++(half == 0 ? nA : nB);
  const std::array<Int128, kSampleValues> fixed = fixedValues(v);
  for (int k = 0; k < kSampleValues; ++k) {
    const Int128 q = fixed[size_t(k)];
    sum[k] += q;
    if (half == 0) sumA[k] += q;
    sumSq[k].add(square(UInt128(q < 0 ? -q : q)));
  }
}

void PixelSums::add(const PixelSums& o) {
  n += o.n;
  nA += o.nA;
  nB += o.nB;
  for (int k = 0; k < kSampleValues; ++k) {
    sum[k] += o.sum[k];
    sumA[k] += o.sumA[k];
    sumSq[k].add(o.sumSq[k]);
  }
}

PixelStats statsOf(const PixelSums& s) {
  PixelStats p = countsOf(s);
  if (s.n == 0) return p;
  for (int k = 0; k < kSampleValues; ++k) valueStats(s.sum[k], s.sumA[k], s.sumSq[k], k, p);
  return p;
}

PixelStats statsOf(const CompactSums& s) {
  PixelStats p = countsOf(s);
  if (s.n == 0) return p;
  if (ordinaryStats(s, p)) return p;
  for (int k = 0; k < kSummedValues; ++k)
    valueStats(s.sum[k], s.sumA[k], toUInt192(s.sumSq[k]), k, p);
  for (int k = kSummedValues; k < kSampleValues; ++k)
    valueStats(restFrom(s.sum, k), restFrom(s.sumA, k), toUInt192(s.sumSq[k]), k, p);
  return p;
}

bool CompactSums::add(const std::array<float, kSampleValues>& v, int half) {
  std::array<int64_t, kSummedValues> s, sa;
  std::array<UInt128, kSampleValues> sq;
  std::array<int64_t, kSampleValues> q;
  for (int k = 0; k < kSummedValues; ++k) {
    const Int128 fixed = toFixed(v[k]);
    if (fixed <= -(Int128(1) << 62) || fixed >= (Int128(1) << 62)) return false;
    q[size_t(k)] = int64_t(fixed);
    if (__builtin_add_overflow(sum[k], q[size_t(k)], &s[k])) return false;
    sa[k] = sumA[k];
    if (half == 0 && __builtin_add_overflow(sumA[k], q[size_t(k)], &sa[k])) return false;
  }
  // Both terms lie within +-2^62, so the rest's value fits.
  for (int k = kSummedValues; k < kSampleValues; ++k) q[size_t(k)] = int64_t(restFrom(q, k));
  for (int k = 0; k < kSampleValues; ++k) {
    const int64_t v64 = q[size_t(k)];
    const uint64_t m = v64 < 0 ? uint64_t(0) - uint64_t(v64) : uint64_t(v64);
    if (__builtin_add_overflow(sumSq[k], UInt128(m) * m, &sq[k])) return false;
  }
  sum = s;
  sumA = sa;
  sumSq = sq;
  ++n;
  ++(half == 0 ? nA : nB);
  return true;
}

bool CompactSums::assign(const PixelSums& s) {
  for (int k = 0; k < kSampleValues; ++k)
    if (s.sumSq[k].w[2] != 0) return false;
  for (int k = 0; k < kSummedValues; ++k)
    if (s.sum[k] < INT64_MIN || s.sum[k] > INT64_MAX || s.sumA[k] < INT64_MIN ||
        s.sumA[k] > INT64_MAX)
      return false;
  if (!restIsDerived(s.sum) || !restIsDerived(s.sumA)) return false;
  n = s.n;
  nA = s.nA;
  nB = s.nB;
  wide = 0;
  for (int k = 0; k < kSummedValues; ++k) {
    sum[k] = int64_t(s.sum[k]);
    sumA[k] = int64_t(s.sumA[k]);
  }
  for (int k = 0; k < kSampleValues; ++k)
    sumSq[k] = UInt128(s.sumSq[k].w[0]) | (UInt128(s.sumSq[k].w[1]) << 64);
  return true;
}

PixelSums CompactSums::widen() const {
  PixelSums s;
  s.n = n;
  s.nA = nA;
  s.nB = nB;
  for (int k = 0; k < kSummedValues; ++k) {
    s.sum[k] = sum[k];
    s.sumA[k] = sumA[k];
  }
  deriveRest(s.sum);
  deriveRest(s.sumA);
  for (int k = 0; k < kSampleValues; ++k) s.sumSq[k] = toUInt192(sumSq[k]);
  return s;
}

PixelSums sumsFrom(const PixelStats& p) {
  PixelSums s;
  s.n = p.n;
  s.nA = p.nA;
  s.nB = p.nB;
  for (int k = 0; k < kSummedValues; ++k) {
    const Int128 sumA = roundToInteger(p.meanA[k] * p.nA * kTwo32);
    const Int128 sumB = roundToInteger(p.meanB[k] * p.nB * kTwo32);
    s.sumA[k] = sumA;
    s.sum[k] = p.nA + p.nB == p.n ? sumA + sumB : roundToInteger(p.mean[k] * p.n * kTwo32);
  }
  // The rest's sums are the colour's less the emission's, as a film's are.
  deriveRest(s.sum);
  deriveRest(s.sumA);
  if (p.n == 0) return s;
  for (int k = 0; k < kSampleValues; ++k) {
    Int128 a, r;
    divideFloor(s.sum[k], p.n, a, r);
    // sumSq = a^2 n + 2 a r + (M2 2^64 + r^2 / n): the inverse of statsOf.
    const UInt192 zero;
    const UInt192 base = negate(squaresAboutMean(zero, a, r, p.n));
    s.sumSq[k] = fromDouble(std::max(0.0, p.m2[k]) * kTwo64 + double(r) * double(r) / p.n);
    s.sumSq[k].add(base);
  }
  return s;
}

// A retiring film's state. Each block's sums are kBlockSide^2 pixels, row
// by row (an edge block's spare pixels stay empty), null until first
// written.
struct Film::Blocks {
  static constexpr size_t kBlockPixels = size_t(kBlockSide) * kBlockSide;
  RecordFormat format;
  std::vector<std::atomic<CompactSums*>> live;
  std::vector<uint8_t> retired;  // per block; each written by one thread
  std::mutex m;                  // for the pool and the blocks' first writes
  std::vector<CompactSums*> pool;
  std::vector<float, ZeroedAllocator<float>> records;  // format.channels a pixel
  std::atomic<uint64_t> retiredSamples{0};

  Blocks(int w, int h, int count, RecordFormat f)
      : format(std::move(f)),
        live(size_t(count)),
        retired(size_t(count), 0),
        records(size_t(w) * h * size_t(format.channels)) {}
  Blocks(const Blocks& o)
      : format(o.format),
        live(o.live.size()),
        retired(o.retired),
        records(o.records),
        retiredSamples(o.retiredSamples.load()) {
    for (size_t b = 0; b < live.size(); ++b)
      if (const CompactSums* c = o.live[b].load()) {
        CompactSums* d = allocate();
        std::memcpy(static_cast<void*>(d), c, bytes());
        live[b].store(d);
      }
  }
  Blocks& operator=(const Blocks&) = delete;
  ~Blocks() {
    for (auto& block : live) std::free(block.load());
    for (CompactSums* c : pool) std::free(c);
  }

  size_t bytes() const { return kBlockPixels * sizeof(CompactSums); }
  // Zeroed by the system: an all-zero CompactSums is an empty pixel.
  CompactSums* allocate() const {
    void* p = std::calloc(kBlockPixels, sizeof(CompactSums));
    if (!p) throw std::bad_alloc();
    return static_cast<CompactSums*>(p);
  }
  CompactSums* acquire(size_t block) {
    std::lock_guard<std::mutex> lock(m);
    CompactSums* c = live[block].load(std::memory_order_relaxed);
    if (c) return c;
    if (pool.empty()) {
      c = allocate();
    } else {
      c = pool.back();
      pool.pop_back();
    }
    live[block].store(c, std::memory_order_release);
    return c;
  }
};

Film::Film(int width, int height, bool keepSamples)
    : w_(width),
      h_(height),
      keep_(keepSamples),
      px_(size_t(width) * height),
      rejected_(size_t(width) * height) {
  if (keep_) stored_.resize(size_t(width) * height);
}

bool Film::add(int x, int y, uint64_t sampleIndex, const PathSample& s) {
  const size_t i = size_t(y) * w_ + x;
  // Written once: after the first sample every thread only reads it.
  if (blank_.load(std::memory_order_relaxed)) blank_.store(false, std::memory_order_relaxed);
  const Color rest = s.L - s.emission;
  const std::array<float, kSampleValues> v = {s.L.x,        s.L.y,      s.L.z,        s.albedo.x,
                                              s.albedo.y,   s.albedo.z, s.normal.x,   s.normal.y,
                                              s.normal.z,   s.depth,    s.emission.x, s.emission.y,
                                              s.emission.z, rest.x,     rest.y,       rest.z};
  bool finite = true, inRange = true;
  for (float f : v) {
    finite = finite && std::isfinite(f);
    inRange = inRange && std::fabs(f) <= kFilmValueLimit;
  }
  if (!finite || !inRange) {
    ++rejected_[i];
    if (finite) outOfRange_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const int half = halfOfSample(sampleIndex);
  CompactSums& c = writableCell(x, y);
  // Only this thread adds to this pixel, so no other can promote it meanwhile.
  if (c.wide == 0 && !c.add(v, half)) promote(c, c.widen());
  if (c.wide != 0) {
    wide_[c.wide - 1].add(v, half);
    ++c.n;
    ++(half == 0 ? c.nA : c.nB);
  }
  if (keep_) stored_[i].push_back({v, sampleIndex});
  return true;
}

void Film::promote(CompactSums& c, const PixelSums& s) {
  c.wide = uint32_t(wide_.push_back(s) - wide_.begin()) + 1;
}

void Film::setFirst(int x, int y, uint64_t index) {
  if (index != 0) blank_.store(false);
  if (first_.empty()) {
    if (index == 0) return;
    first_.assign(size_t(w_) * h_, 0);
  }
  first_[size_t(y) * w_ + x] = index;
}

void Film::setPixel(int x, int y, const PixelSums& s, uint32_t rejected, uint64_t first) {
  const size_t i = size_t(y) * w_ + x;
  blank_.store(false);
  CompactSums& c = writableCell(x, y);
  if (c.wide != 0)
    wide_[c.wide - 1] = s;
  else if (!c.assign(s))
    promote(c, s);
  c.n = s.n;
  c.nA = s.nA;
  c.nB = s.nB;
  rejected_[i] = rejected;
  setFirst(x, y, first);
}

void Film::merge(const Film& o) {
  *this = mergeFilms({this, &o}, {"the film", "the other film"});
}

Film mergeFilms(const std::vector<const Film*>& parts, const std::vector<std::string>& names) {
  if (parts.empty()) throw Error("no films to merge");
  FilmMerger m;
  for (size_t k = 0; k < parts.size(); ++k) m.add(*parts[k], names[k]);
  return m.finish();
}

void FilmMerger::add(const Film& part, const std::string& name) {
  const int w = part.width(), h = part.height();
  if (names_.empty()) {
    out_ = Film(w, h, part.keepsSamples());
  } else if (w != out_.width() || h != out_.height()) {
    throw Error(name + " is " + std::to_string(w) + "x" + std::to_string(h) + " but " + names_[0] +
                " is " + std::to_string(out_.width()) + "x" + std::to_string(out_.height()) +
                "; merge only shards of one render");
  }
  names_.push_back(name);
  keep_ = keep_ && part.keepsSamples();
  out_.outOfRange_ += part.outOfRangeSamples();
  std::vector<Span>& spans = spans_.emplace_back(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      spans[i] = {part.first(x, y), part.taken(x, y)};
      if (spans[i].end == spans[i].first) continue;
      PixelSums sums = part.sums(x, y);
      if (names_.size() > 1) sums.add(out_.sums(x, y));
      out_.setPixel(x, y, sums, out_.rejected(x, y) + part.rejected(x, y));
      if (keep_) {
        const auto& src = part.samples(x, y);
        auto& dst = out_.stored_[i];
        dst.insert(dst.end(), src.begin(), src.end());
      }
    }
}

Film FilmMerger::finish() {
  if (names_.empty()) throw Error("no films to merge");
  const int w = out_.width(), h = out_.height();
  struct Range {
    uint64_t first, end;
    size_t part;
  };
  std::vector<Range> ranges;
  auto span = [](uint64_t a, uint64_t b) {
    return "[" + std::to_string(a) + ", " + std::to_string(b) + ")";
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      ranges.clear();
      uint64_t lowest = UINT64_MAX;
      for (size_t k = 0; k < spans_.size(); ++k) {
        const Span& s = spans_[k][i];
        lowest = std::min(lowest, s.first);
        if (s.end > s.first) ranges.push_back({s.first, s.end, k});
      }
      std::sort(ranges.begin(), ranges.end(),
                [](const Range& a, const Range& b) { return a.first < b.first; });
      const std::string where = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "): ";
      for (size_t r = 1; r < ranges.size(); ++r) {
        const Range &a = ranges[r - 1], &b = ranges[r];
        if (b.first < a.end)
          throw Error(where + names_[b.part] + " holds samples " + span(b.first, b.end) +
                      ", which overlap " + names_[a.part] + "'s " + span(a.first, a.end) +
                      "; merge each shard once, and only shards of disjoint sample ranges");
        if (b.first > a.end)
          throw Error(where + "no film holds samples " + span(a.end, b.first) + " (between " +
                      names_[a.part] + " and " + names_[b.part] + "); a shard is missing");
      }
      out_.setFirst(x, y, ranges.empty() ? lowest : ranges[0].first);
      if (keep_)
        // Added part by part: in the order of the samples' indices, as one
        // render would have kept them.
        std::stable_sort(out_.stored_[i].begin(), out_.stored_[i].end(),
                         [](const Film::StoredSample& a, const Film::StoredSample& b) {
                           return a.index < b.index;
                         });
    }
  if (!keep_) {
    out_.keep_ = false;
    out_.stored_.clear();
  }
  spans_.clear();
  return std::move(out_);
}

uint64_t Film::rejectedSamples() const {
  uint64_t r = 0;
  for (uint32_t v : rejected_) r += v;
  return r;
}

uint64_t Film::totalSamples() const {
  uint64_t r = 0;
  for (const auto& p : px_) r += p.n;
  if (blocks_) {
    const Blocks& b = *blocks_.p;
    r += b.retiredSamples.load();
    for (const auto& block : b.live)
      if (const CompactSums* c = block.load(std::memory_order_acquire))
        for (size_t i = 0; i < b.kBlockPixels; ++i) r += c[i].n;
  }
  return r;
}

Film::BlocksPtr::BlocksPtr() = default;
Film::BlocksPtr::BlocksPtr(const BlocksPtr& o)
    : p(o.p ? std::make_unique<Blocks>(*o.p) : nullptr) {}
Film::BlocksPtr::BlocksPtr(BlocksPtr&& o) noexcept = default;
Film::BlocksPtr& Film::BlocksPtr::operator=(const BlocksPtr& o) {
  if (this != &o) p = o.p ? std::make_unique<Blocks>(*o.p) : nullptr;
  return *this;
}
Film::BlocksPtr& Film::BlocksPtr::operator=(BlocksPtr&& o) noexcept = default;
Film::BlocksPtr::~BlocksPtr() = default;

namespace {
const CompactSums kEmptyPixel{};

Error retiredPixelError(int x, int y) {
  return Error("film pixel (" + std::to_string(x) + ", " + std::to_string(y) +
               ") is retired: only its record is kept");
}
}  // namespace

const CompactSums& Film::blockCell(int x, int y) const {
  const size_t b = blockOf(x, y);
  if (blocks_.p->retired[b]) throw retiredPixelError(x, y);
  const CompactSums* c = blocks_.p->live[b].load(std::memory_order_acquire);
  return c ? c[inBlock(x, y)] : kEmptyPixel;
}

CompactSums& Film::writableBlockCell(int x, int y) {
  Blocks& blocks = *blocks_.p;
  const size_t b = blockOf(x, y);
  if (blocks.retired[b]) throw retiredPixelError(x, y);
  CompactSums* c = blocks.live[b].load(std::memory_order_acquire);
  if (!c) c = blocks.acquire(b);
  return c[inBlock(x, y)];
}

void Film::startRetiring(RecordFormat format) {
  if (!blank() || keep_ || !first_.empty() || retiring())
    throw Error("only a blank film that keeps no samples can retire its pixels");
  if (format.channels <= 0 || !format.fill || format.countAt < 0 || format.countAAt < 0 ||
      format.countBAt < 0 || format.countAt >= format.channels ||
      format.countAAt >= format.channels || format.countBAt >= format.channels)
    throw Error("a film's record format needs its channels, a fill and where the counts are");
  blocks_.p = std::make_unique<Blocks>(w_, h_, blockCount(), std::move(format));
  px_ = {};
}

void Film::retireBlock(int block) {
  Blocks& blocks = *blocks_.p;
  const size_t b = size_t(block);
  if (blocks.retired[b]) return;
  const int x0 = (block % blocksX()) * kBlockSide, y0 = (block / blocksX()) * kBlockSide;
  const int x1 = std::min(w_, x0 + kBlockSide), y1 = std::min(h_, y0 + kBlockSide);
  const size_t nc = size_t(blocks.format.channels);
  CompactSums* c = blocks.live[b].load(std::memory_order_acquire);
  uint64_t samples = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const CompactSums& p = c ? c[inBlock(x, y)] : kEmptyPixel;
      const PixelStats stats = statsOfCell(p);
      const size_t i = size_t(y) * w_ + x;
      blocks.format.fill(stats, rejected_[i], &blocks.records[i * nc]);
      samples += stats.n;
    }
  blocks.retired[b] = 1;
  blocks.retiredSamples += samples;
  if (!c) return;
  // Cleared here, by the thread that finished the block, so that the next
  // block starts from an empty one without new pages from the system.
  std::memset(static_cast<void*>(c), 0, blocks.bytes());
  std::lock_guard<std::mutex> lock(blocks.m);
  blocks.live[b].store(nullptr, std::memory_order_relaxed);
  blocks.pool.push_back(c);
}

bool Film::retired(int x, int y) const {
  return blocks_ && blocks_.p->retired[blockOf(x, y)] != 0;
}

std::span<const float> Film::record(int x, int y) const {
  if (!retired(x, y))
    throw Error("film pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                ") has no record: it is not retired");
  const size_t nc = size_t(blocks_.p->format.channels);
  return {&blocks_.p->records[(size_t(y) * w_ + x) * nc], nc};
}

const RecordFormat& Film::recordFormat() const {
  if (!blocks_) throw Error("the film does not retire its pixels");
  return blocks_.p->format;
}

uint32_t Film::retiredCount(int x, int y) const {
  return uint32_t(record(x, y)[size_t(blocks_.p->format.countAt)]);
}

void Film::setRetired(int x, int y, std::span<const float> rec, uint32_t rejected, uint64_t first) {
  Blocks& blocks = *blocks_.p;
  if (rec.size() != size_t(blocks.format.channels))
    throw Error("a retired pixel's record has " + std::to_string(rec.size()) + " values, not " +
                std::to_string(blocks.format.channels));
  const size_t i = size_t(y) * w_ + x, b = blockOf(x, y);
  if (blocks.live[b].load()) throw Error("a block of the film is both retired and in flight");
  blank_.store(false);
  std::copy(rec.begin(), rec.end(), &blocks.records[i * rec.size()]);
  blocks.retired[b] = 1;
  blocks.retiredSamples += uint64_t(rec[size_t(blocks.format.countAt)]);
  rejected_[i] = rejected;
  setFirst(x, y, first);
}

}  // namespace kiln
