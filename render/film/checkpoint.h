// A render's exact state: every pixel's exact sums, counts and sample range
// (the EXR's float channels would round them), and what the render was asked
// to do. An interrupted render writes it as OUT.exr.ckpt to resume with a
// result bitwise identical to an uninterrupted render; a shard and kiln merge
// write it as OUT.exr.kfilm, so that merged shards are bitwise one render.
//
// Format (version 4, little-endian): the 8 bytes "KILNCKPT"; uint32 version;
// uint32 width, height; uint64 seed; int32 target spp, sampler pattern spp,
// max depth; uint64 scene identity (see sceneIdentity in cache_file.h); four
// strings (uint32 length, bytes): sampler, integrator, scene path, part;
// uint32 the channels of a retired pixel's record (0: the film retires
// none); then per pixel, row-major: uint64 first sample index; uint32 n, nA,
// nB, rejected; uint32 what the pixel holds (0: sums, 1: its record); then
// for sums, for each of the 16 sample values the fixed-point sum and half-A
// sum (int128 as two uint64, low first) and the sum of squares (three
// uint64, low first), or for a record, its floats (the channels of the EXR
// written beside, Film::startRetiring) and zeros to the same length; last, a
// uint64 FNV-1a hash of every byte before it, so a truncated or damaged file
// is refused. Version 3, still read, is version 4 without the record
// channels and without what each pixel holds: every pixel holds sums.
#pragma once

#include <cstdint>
#include <string>

#include "render/film/film.h"

namespace kiln {

inline constexpr uint32_t kCheckpointVersion = 4;

struct CheckpointInfo {
  uint64_t seed = 0;
  int targetSpp = 0, patternSpp = 0, maxDepth = -1;
  std::string sampler, integrator, scene;
  uint64_t sceneIdentity = 0;  // the scene file's bytes, -D parameters, resolution, depth
  // What part of a render the film is: "" for a whole render, "I/N" for a
  // shard, "A-B" for a sample range, "merged" for kiln merge's output.
  std::string part;
};

// Atomic (temporary file, then rename). Throws kiln::Error naming the path.
// Returns the file's checksum, which the EXR written with it records.
uint64_t writeCheckpoint(const Film& film, const CheckpointInfo& info, const std::string& path);

struct Checkpoint {
  Film film;
  CheckpointInfo info;
  uint64_t checksum = 0;
};
// Throws kiln::Error naming the path and what is wrong.
Checkpoint readCheckpoint(const std::string& path);

}  // namespace kiln
