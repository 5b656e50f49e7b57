#include "render/film/checkpoint.h"

#include "render/core/binary_io.h"
#include "render/core/error.h"
#include "render/io/image_io.h"

namespace kiln {

namespace {

constexpr char kMagic[8] = {'K', 'I', 'L', 'N', 'C', 'K', 'P', 'T'};
// first index; n, nA, nB, rejected; per value sum, half-A sum (2 words each)
// and sum of squares (3 words).
constexpr size_t kBytesPerPixel =
    sizeof(uint64_t) + 4 * sizeof(uint32_t) + kSampleValues * 7 * sizeof(uint64_t);

}  // namespace

uint64_t writeCheckpoint(const Film& film, const CheckpointInfo& info, const std::string& path) {
  BinaryWriter w;
  w.reserve(256 + info.scene.size() + size_t(film.width()) * film.height() * kBytesPerPixel);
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
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x) {
      const PixelSums& p = film.sums(x, y);
      w.put(film.first(x, y));
      w.put(p.n);
      w.put(p.nA);
      w.put(p.nB);
      w.put(film.rejected(x, y));
      for (const auto* a : {&p.sum, &p.sumA})
        for (Int128 v : *a) {
          w.put(uint64_t(UInt128(v)));
          w.put(uint64_t(UInt128(v) >> 64));
        }
      for (const UInt192& v : p.sumSq)
        for (uint64_t word : v.w) w.put(word);
    }
  const uint64_t checksum = fnv1a(w.bytes());
  w.put(checksum);
  writeTextFile(path, w.bytes());
  return checksum;
}

Checkpoint readCheckpoint(const std::string& path) {
  const ChecksummedFile file = readChecksummedFile(path, kMagic, "checkpoint",
                                                   "is not a kiln checkpoint (no KILNCKPT magic)");
  BinaryReader r(file.body, path, "checkpoint");
  r.expectVersion(kCheckpointVersion, "checkpoint");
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
  c.checksum = file.checksum;
  const size_t perPixel = kBytesPerPixel;
  if (w == 0 || h == 0 || w > uint32_t(kMaxImageSide) || h > uint32_t(kMaxImageSide) ||
      r.remaining() != size_t(w) * h * perPixel)
    throw Error(path, 0,
                "is damaged or truncated: its size does not match a " + std::to_string(w) + "x" +
                    std::to_string(h) + " film");
  if (!file.intact()) throw Error(path, 0, "is damaged: its checksum does not match its contents");
  c.film = Film(int(w), int(h));
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      PixelSums p;
      const uint64_t first = r.get<uint64_t>();
      p.n = r.get<uint32_t>();
      p.nA = r.get<uint32_t>();
      p.nB = r.get<uint32_t>();
      const uint32_t rejected = r.get<uint32_t>();
      if (p.nA + p.nB != p.n || p.n > kMaxPixelSamples || rejected > kMaxPixelSamples ||
          first > UINT64_MAX / 2)
        throw Error(path, 0,
                    "is damaged: pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                        ") has impossible sample counts");
      for (auto* a : {&p.sum, &p.sumA})
        for (Int128& v : *a) {
          const uint64_t lo = r.get<uint64_t>(), hi = r.get<uint64_t>();
          v = Int128(UInt128(lo) | (UInt128(hi) << 64));
        }
      for (UInt192& v : p.sumSq)
        for (uint64_t& word : v.w) word = r.get<uint64_t>();
      c.film.setPixel(int(x), int(y), p, rejected, first);
    }
  return c;
}

}  // namespace kiln
