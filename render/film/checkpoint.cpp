#include "render/film/checkpoint.h"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "render/core/binary_io.h"
#include "render/core/error.h"
#include "render/io/image_io.h"

namespace kiln {

namespace {

constexpr char kMagic[8] = {'K', 'I', 'L', 'N', 'C', 'K', 'P', 'T'};
// first index; n, nA, nB, rejected; per value sum, half-A sum (2 words each)
// and sum of squares (3 words), or in their place a retired pixel's record;
// from version 4, before them, what the pixel holds.
constexpr size_t kSumsBytes = kSampleValues * 7 * sizeof(uint64_t);
constexpr size_t kVersion3PixelBytes = sizeof(uint64_t) + 4 * sizeof(uint32_t) + kSumsBytes;
constexpr size_t kBytesPerPixel = kVersion3PixelBytes + sizeof(uint32_t);
constexpr uint32_t kHoldsSums = 0, kHoldsRecord = 1;

}  // namespace

// The file is made and written a band of rows at a time, its checksum
// carried along: a whole film's bytes (kBytesPerPixel each) never exist in
// memory at once beside the film.
uint64_t writeCheckpoint(const Film& film, const CheckpointInfo& info, const std::string& path) {
  uint64_t checksum = fnv1a({});
  writeStreamFile(path, [&](std::ostream& out) {
    BinaryWriter w;
    auto flush = [&] {
      checksum = fnv1a(w.bytes(), checksum);
      out.write(w.bytes().data(), std::streamsize(w.bytes().size()));
      w.bytes().clear();
    };
    w.bytes().append(kMagic, sizeof(kMagic));
    w.put(kCheckpointVersion);
    w.put(uint32_t(film.width()));
    w.put(uint32_t(film.height()));
    w.put(info.seed);
    w.put(int32_t(info.targetSpp));
    w.put(int32_t(info.patternSpp));
    w.put(int32_t(info.maxDepth));
    w.put(info.sceneIdentity);
    w.putString(info.sampler);
    w.putString(info.integrator);
    w.putString(info.scene);
    w.putString(info.part);
    const RecordFormat* format = film.retiring() ? &film.recordFormat() : nullptr;
    w.put(uint32_t(format ? format->channels : 0));
    constexpr int kBand = 64;
    w.reserve(size_t(kBand) * film.width() * kBytesPerPixel);
    for (int y = 0; y < film.height(); ++y) {
      for (int x = 0; x < film.width(); ++x) {
        w.put(film.first(x, y));
        if (film.retired(x, y)) {
          const std::span<const float> rec = film.record(x, y);
          w.put(uint32_t(rec[size_t(format->countAt)]));
          w.put(uint32_t(rec[size_t(format->countAAt)]));
          w.put(uint32_t(rec[size_t(format->countBAt)]));
          w.put(film.rejected(x, y));
          w.put(kHoldsRecord);
          for (float v : rec) w.put(v);
          for (size_t pad = rec.size() * sizeof(float); pad < kSumsBytes; ++pad) w.put(uint8_t(0));
          continue;
        }
        const PixelSums& p = film.sums(x, y);
        w.put(p.n);
        w.put(p.nA);
        w.put(p.nB);
        w.put(film.rejected(x, y));
        w.put(kHoldsSums);
        for (const auto* a : {&p.sum, &p.sumA})
          for (Int128 v : *a) {
            w.put(uint64_t(UInt128(v)));
            w.put(uint64_t(UInt128(v) >> 64));
          }
        for (const UInt192& v : p.sumSq)
          for (uint64_t word : v.w) w.put(word);
      }
      if ((y + 1) % kBand == 0) flush();
    }
    flush();
    w.put(checksum);
    out.write(w.bytes().data(), std::streamsize(w.bytes().size()));
  });
  return checksum;
}

// Read as it is written, a band of rows at a time, the checksum carried
// along; a pixel with impossible counts is reported only once the checksum
// has shown the file intact (a damaged file is called damaged).
Checkpoint readCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path, 0, "cannot open the checkpoint; check the path");
  const std::streamoff fileSize = in.tellg();
  in.seekg(0);
  const size_t size = fileSize > 0 ? size_t(fileSize) : 0;
  auto readBytes = [&](size_t n) {
    std::string b(n, '\0');
    if (!in.read(b.data(), std::streamsize(n))) throw Error(path, 0, "cannot read the checkpoint");
    return b;
  };
  // The header's strings hold at most 2^16 bytes each.
  constexpr size_t kHeaderBytes = 8 + 4 + 8 + 8 + 12 + 8 + 4 * (4 + (1 << 16));
  const std::string head = readBytes(std::min(size, kHeaderBytes));
  if (head.size() < sizeof(kMagic) || std::memcmp(head.data(), kMagic, sizeof(kMagic)) != 0)
    throw Error(path, 0, "is not a kiln checkpoint (no KILNCKPT magic)");
  if (size < sizeof(kMagic) + 8) throw Error(path, 0, "ends early; the checkpoint is truncated");
  const size_t bodySize = size - 8;  // everything before the checksum
  const std::string headBody = head.substr(0, std::min(head.size(), bodySize));
  BinaryReader r(headBody, path, "checkpoint");
  r.get<uint64_t>();  // the magic
  // Version 3 is version 4 without records: every pixel holds its sums.
  const uint32_t version = r.get<uint32_t>();
  if (version != kCheckpointVersion && version != 3)
    throw Error(path, 0,
                "is a version " + std::to_string(version) +
                    " checkpoint; this kiln reads versions 3 "
                    "and " +
                    std::to_string(kCheckpointVersion));
  const size_t pixelBytes = version == 3 ? kVersion3PixelBytes : kBytesPerPixel;
  const uint32_t w = r.get<uint32_t>(), h = r.get<uint32_t>();
  Checkpoint c;
  c.info.seed = r.get<uint64_t>();
  c.info.targetSpp = r.get<int32_t>();
  c.info.patternSpp = r.get<int32_t>();
  c.info.maxDepth = r.get<int32_t>();
  c.info.sceneIdentity = r.get<uint64_t>();
  c.info.sampler = r.getString();
  c.info.integrator = r.getString();
  c.info.scene = r.getString();
  c.info.part = r.getString();
  const uint32_t recordChannels = version == 3 ? 0 : r.get<uint32_t>();
  const size_t pixelsAt = headBody.size() - r.remaining();
  if (w == 0 || h == 0 || w > uint32_t(kMaxImageSide) || h > uint32_t(kMaxImageSide) ||
      bodySize - pixelsAt != size_t(w) * h * pixelBytes ||
      size_t(recordChannels) * sizeof(float) > kSumsBytes)
    throw Error(path, 0,
                "is damaged or truncated: its size does not match a " + std::to_string(w) + "x" +
                    std::to_string(h) + " film");
  uint64_t checksum = fnv1a(headBody.substr(0, pixelsAt));
  c.film = Film(int(w), int(h));
  // Retired pixels hold the channels of the EXR they were written beside.
  if (recordChannels > 0) {
    RecordFormat format = filmRecordFormat();
    if (uint32_t(format.channels) != recordChannels)
      throw Error(path, 0,
                  "holds pixels of " + std::to_string(recordChannels) + " channels, not the " +
                      std::to_string(format.channels) +
                      " this render writes; resume with the --aovs it was started with");
    c.film.startRetiring(std::move(format));
  }
  std::vector<float> record(recordChannels);
  std::string damage;  // the first impossible pixel, if any
  in.seekg(std::streamoff(pixelsAt));
  constexpr uint32_t kBand = 64;
  for (uint32_t y0 = 0; y0 < h; y0 += kBand) {
    const uint32_t y1 = std::min(h, y0 + kBand);
    const std::string band = readBytes(size_t(y1 - y0) * w * pixelBytes);
    checksum = fnv1a(band, checksum);
    BinaryReader pr(band, path, "checkpoint");
    for (uint32_t y = y0; y < y1; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        PixelSums p;
        const uint64_t first = pr.get<uint64_t>();
        p.n = pr.get<uint32_t>();
        p.nA = pr.get<uint32_t>();
        p.nB = pr.get<uint32_t>();
        const uint32_t rejected = pr.get<uint32_t>();
        const uint32_t holds = version == 3 ? kHoldsSums : pr.get<uint32_t>();
        auto damaged = [&](const std::string& what) {
          if (damage.empty())
            damage =
                "is damaged: pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") " + what;
        };
        const bool unknown = holds > kHoldsRecord || (holds == kHoldsRecord && recordChannels == 0);
        if (unknown || p.nA + p.nB != p.n || p.n > kMaxPixelSamples ||
            rejected > kMaxPixelSamples || first > UINT64_MAX / 2) {
          for (size_t skip = 0; skip < kSumsBytes; ++skip) pr.get<uint8_t>();
          damaged(unknown ? "holds neither sums nor a record" : "has impossible sample counts");
          continue;
        }
        if (holds == kHoldsRecord) {
          for (float& v : record) v = pr.get<float>();
          for (size_t pad = record.size() * sizeof(float); pad < kSumsBytes; ++pad)
            pr.get<uint8_t>();
          try {
            c.film.setRetired(int(x), int(y), record, rejected, first);
          } catch (const Error&) {
            damaged("is retired in a block whose other pixels are not");
          }
          continue;
        }
        for (auto* a : {&p.sum, &p.sumA})
          for (Int128& v : *a) {
            const uint64_t lo = pr.get<uint64_t>(), hi = pr.get<uint64_t>();
            v = Int128(UInt128(lo) | (UInt128(hi) << 64));
          }
        for (UInt192& v : p.sumSq)
          for (uint64_t& word : v.w) word = pr.get<uint64_t>();
        try {
          c.film.setPixel(int(x), int(y), p, rejected, first);
        } catch (const Error&) {
          damaged("holds sums in a block of retired pixels");
        }
      }
  }
  uint64_t recorded = 0;
  const std::string tail = readBytes(8);
  std::memcpy(&recorded, tail.data(), 8);
  if (checksum != recorded)
    throw Error(path, 0, "is damaged: its checksum does not match its contents");
  if (!damage.empty()) throw Error(path, 0, damage);
  c.checksum = recorded;
  return c;
}

}  // namespace kiln
