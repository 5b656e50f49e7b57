#include "cache/cache_file.h"

#include <cmath>
#include <type_traits>

#include "render/core/binary_io.h"
#include "render/core/error.h"
#include "render/io/image_io.h"

namespace kiln {

namespace {

constexpr char kMagic[8] = {'K', 'I', 'L', 'N', 'I', 'C', 'A', 'C'};

// Records go to the file as they lie in memory: 30 four-byte fields in the
// order the format lists, no padding.
static_assert(sizeof(IrradianceRecord) == 30 * 4 && sizeof(Vec3) == 12 &&
                  std::is_trivially_copyable_v<IrradianceRecord>,
              "a record is written as its bytes");

}  // namespace

uint64_t sceneIdentity(const std::string& scenePath,
                       const std::map<std::string, std::string>& defines, int width, int height,
                       int maxDepth) {
  return sceneIdentity(sceneSources(scenePath, defines), defines, width, height, maxDepth);
}

uint64_t sceneIdentity(const std::vector<SourceFile>& sources,
                       const std::map<std::string, std::string>& defines, int width, int height,
                       int maxDepth) {
  uint64_t h = sourcesHash(sources);
  for (const auto& [k, v] : defines) h = fnv1a(k + "=" + v + ";", h);
  return fnv1a(
      std::to_string(width) + "x" + std::to_string(height) + "d" + std::to_string(maxDepth), h);
}

void writeCacheFile(const IrradianceCache& cache, const CacheFileInfo& info,
                    const std::string& path) {
  BinaryWriter w;
  w.bytes().append(kMagic, sizeof(kMagic));
  w.put(kCacheFileVersion);
  w.put(info.sceneIdentity);
  w.putString(info.sources);
  w.put(uint32_t(info.width));
  w.put(uint32_t(info.height));
  w.put(int32_t(info.maxDepth));
  w.put(int32_t(info.spp));
  w.put(info.seed);
  const CacheSettings& s = cache.settings();
  w.put(s.kappa);
  w.put(s.minWeight);
  w.put(s.minRadiusPixels);
  w.put(s.maxRadiusPixels);
  w.put(int32_t(s.hemisphereRays));
  w.put(uint32_t(s.radius));
  w.put(cache.boundsLo());
  w.put(cache.boundsHi());
  w.put(uint64_t(cache.records().size()));
  for (const IrradianceRecord& r : cache.records()) w.put(r);
  w.put(fnv1a(w.bytes()));
  writeTextFile(path, w.bytes());
}

LoadedCache readCacheFile(const std::string& path) {
  const ChecksummedFile file = readChecksummedFile(
      path, kMagic, "cache file",
      "is not a kiln irradiance cache (no KILNICAC magic); build one with kiln cache build");
  BinaryReader r(file.body, path, "cache file");
  r.expectVersion(kCacheFileVersion, "cache", "rebuild it with kiln cache build");
  LoadedCache out;
  CacheFileInfo& info = out.info;
  info.sceneIdentity = r.get<uint64_t>();
  info.sources = r.getString(1u << 28);  // a line per file the scene reads
  info.width = int(r.get<uint32_t>());
  info.height = int(r.get<uint32_t>());
  info.maxDepth = r.get<int32_t>();
  info.spp = r.get<int32_t>();
  info.seed = r.get<uint64_t>();
  CacheSettings s;
  s.kappa = r.get<float>();
  s.minWeight = r.get<float>();
  s.minRadiusPixels = r.get<float>();
  s.maxRadiusPixels = r.get<float>();
  s.hemisphereRays = r.get<int32_t>();
  const uint32_t radius = r.get<uint32_t>();
  const Vec3 lo = r.get<Vec3>(), hi = r.get<Vec3>();
  const uint64_t count = r.get<uint64_t>();
  if (count > r.remaining() / sizeof(IrradianceRecord) ||
      r.remaining() != count * sizeof(IrradianceRecord))
    throw Error(path, 0,
                "is damaged or truncated: its size does not match its " + std::to_string(count) +
                    " records");
  if (!file.intact()) throw Error(path, 0, "is damaged: its checksum does not match its contents");
  if (!(s.kappa > 0) || !(s.minWeight >= 0) || radius > 1 || !isFinite(lo) || !isFinite(hi))
    throw Error(path, 0, "holds invalid cache settings; rebuild it with kiln cache build");
  s.radius = CacheSettings::Radius(radius);
  std::vector<IrradianceRecord> records(count);
  for (IrradianceRecord& rec : records) {
    rec = r.get<IrradianceRecord>();
    bool finite = std::isfinite(rec.R) && std::isfinite(rec.pixelSize) && isFinite(rec.p) &&
                  isFinite(rec.n) && isFinite(rec.E);
    for (int c = 0; c < 3; ++c) finite = finite && isFinite(rec.gradT[c]) && isFinite(rec.gradR[c]);
    if (!(rec.R > 0) || !finite)
      throw Error(path, 0, "holds an invalid record; rebuild it with kiln cache build");
  }
  out.cache = std::make_shared<IrradianceCache>(s, lo, hi);
  out.cache->restore(std::move(records));
  return out;
}

void checkCacheMatches(const CacheFileInfo& file, const CacheFileInfo& now,
                       const std::string& path) {
  auto stale = [&](const std::string& what) {
    throw Error(path, 0,
                "was built for " + what +
                    "; rebuild it with kiln cache build and this render's scene options");
  };
  if (file.width != now.width || file.height != now.height)
    stale(std::to_string(file.width) + "x" + std::to_string(file.height) + ", not " +
          std::to_string(now.width) + "x" + std::to_string(now.height));
  if (file.maxDepth != now.maxDepth)
    stale("max_depth " + std::to_string(file.maxDepth) + ", not " + std::to_string(now.maxDepth));
  if (file.sceneIdentity != now.sceneIdentity) {
    const std::string changed =
        sourcesChanged(parseManifest(file.sources), parseManifest(now.sources));
    if (!changed.empty()) stale("other scene contents (" + changed + ")");
    stale(
        "another scene, other -D parameters, or other contents of a file the scene reads "
        "(the scene's identity covers the XML and every mesh, image and texture it names)");
  }
}

}  // namespace kiln
