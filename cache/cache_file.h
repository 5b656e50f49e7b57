// Persistence: `kiln cache build` writes a .kic file and `kiln render --cache`
// reads it, so that renders and shards share one cache.
//
// Format (version 1, little-endian): the 8 bytes "KILNICAC"; uint32 version;
// uint64 scene identity; uint32 width, height; int32 max depth, spp; uint64
// seed; the settings (float kappa, min weight, min and max radius in pixels;
// int32 hemisphere rays; uint32 radius rule); the bounds (6 floats); uint64
// record count; per record: p, n, E (9 floats), R, pixel size, the
// translational then rotational gradients (18 floats), uint32 pixel; last, a
// uint64 FNV-1a hash of every byte before it.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "cache/irradiance_cache.h"
#include "render/scene/scene_sources.h"

namespace kiln {

inline constexpr uint32_t kCacheFileVersion = 2;

struct CacheFileInfo {
  uint64_t sceneIdentity = 0;
  int width = 0, height = 0, maxDepth = -1, spp = 0;
  uint64_t seed = 0;
  // The files the scene read and their hashes (sourcesManifest), so that a
  // stale cache's message names what changed.
  std::string sources;
};

// What a cache (or a checkpoint) depends on: the bytes of the scene file and
// of every file it names (scene_sources.h), the -D parameters, the
// resolution (the pixel clamp) and max_depth.
uint64_t sceneIdentity(const std::string& scenePath,
                       const std::map<std::string, std::string>& defines, int width, int height,
                       int maxDepth);
// The same from the scene's sources already read (sceneSources).
uint64_t sceneIdentity(const std::vector<SourceFile>& sources,
                       const std::map<std::string, std::string>& defines, int width, int height,
                       int maxDepth);

// Atomic (temporary file, then rename). Throws kiln::Error naming the path.
void writeCacheFile(const IrradianceCache& cache, const CacheFileInfo& info,
                    const std::string& path);

struct LoadedCache {
  std::shared_ptr<IrradianceCache> cache;
  CacheFileInfo info;
};
// Throws kiln::Error naming the path and what is wrong (not a cache file,
// another version, truncated, damaged).
LoadedCache readCacheFile(const std::string& path);

// Throws when the cache was built for another scene, parameters, resolution
// or max_depth, saying to rebuild it and naming the files whose contents
// changed.
void checkCacheMatches(const CacheFileInfo& file, const CacheFileInfo& now,
                       const std::string& path);

}  // namespace kiln
