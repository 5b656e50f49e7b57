// A reader for Stanford PLY meshes as Mitsuba 3's `ply` shape reads them:
// ASCII and binary (little- and big-endian) bodies; a "vertex" element with
// x y z, optional nx ny nz and u v (or s t, texture_u texture_v), of any
// scalar type; a "face" element whose vertex_indices (or vertex_index) list
// gives polygons, fanned into triangles; any other element or property
// skipped. Every count and index is checked against the file's size before
// anything is allocated or read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "render/core/math.h"

namespace kiln {

struct PlyMesh {
  std::vector<Vec3> positions, normals;  // normals empty when the file has none
  std::vector<Vec2> uvs;                 // empty when the file has none
  std::vector<uint32_t> triangles;       // 3 vertex indices each
};

// Parses `bytes` (the whole file); throws kiln::Error naming `name` and what
// is wrong (the header line for header errors).
PlyMesh parsePly(const std::string& bytes, const std::string& name);
PlyMesh readPly(const std::string& path);

}  // namespace kiln
