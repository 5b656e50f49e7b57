// The PLY reader: the same mesh written as ASCII, binary little- and
// big-endian reads back identically (polygons fanned, unknown elements and
// properties skipped, any scalar type); damaged files are errors naming the
// file and what is wrong; a ply shape loads through a scene with its
// transform, normals and uvs as Mitsuba reads them.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "render/core/error.h"
#include "render/shapes/ply_reader.h"
#include "render/shapes/shape.h"
#include "tests/render_helpers.h"

namespace kiln::test {
namespace {

const char* kHeader =
    "element vertex 5\nproperty float x\nproperty float y\nproperty double z\n"
    "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
    "property float s\nproperty float t\n"
    "element face 2\nproperty uchar flags\nproperty list uchar uint vertex_indices\n"
    "element edge 1\nproperty int vertex1\nproperty list ushort short extra\n"
    "end_header\n";

struct V {
  float x, y;
  double z;
  float nx, ny, nz;
  unsigned char red;
  float s, t;
};
const V kVerts[5] = {{-1, -1, 0, 0, 0, 1, 9, 0, 0},
                     {1, -1, 0, 0, 0, 1, 9, 1, 0},
                     {1, 1, 0, 0, 0, 1, 9, 1, 1},
                     {-1, 1, 0, 0, 0, 1, 9, 0, 1},
                     {0, 2, 0.5, 0, 0.6f, 0.8f, 9, 0.5f, 1.5f}};

std::string ascii() {
  std::string s = std::string("ply\nformat ascii 1.0\ncomment test\n") + kHeader;
  for (const V& v : kVerts) {
    char line[256];
    std::snprintf(line, sizeof line, "%g %g %g %g %g %g %d %g %g\n", v.x, v.y, v.z, v.nx, v.ny,
                  v.nz, v.red, v.s, v.t);
    s += line;
  }
  s += "7 4 0 1 2 3\n0 3 3 2 4\n";
  s += "5 2 1 2\n";
  return s;
}

template <class T>
void put(std::string& s, T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

std::string binary(bool big) {
  std::string s = std::string("ply\nformat ") +
                  (big ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" + kHeader;
  for (const V& v : kVerts) {
    put(s, v.x, big), put(s, v.y, big), put(s, v.z, big);
    put(s, v.nx, big), put(s, v.ny, big), put(s, v.nz, big);
    put(s, v.red, big), put(s, v.s, big), put(s, v.t, big);
  }
  put<unsigned char>(s, 7, big), put<unsigned char>(s, 4, big);
  for (uint32_t i : {0u, 1u, 2u, 3u}) put(s, i, big);
  put<unsigned char>(s, 0, big), put<unsigned char>(s, 3, big);
  for (uint32_t i : {3u, 2u, 4u}) put(s, i, big);
  put<int32_t>(s, 5, big), put<uint16_t>(s, 2, big), put<int16_t>(s, 1, big),
      put<int16_t>(s, 2, big);
  return s;
}

TEST(Ply, AsciiAndBothBinariesReadTheSameMesh) {
  const PlyMesh a = parsePly(ascii(), "a.ply"), l = parsePly(binary(false), "l.ply"),
                b = parsePly(binary(true), "b.ply");
  // The quad fans into (0 1 2) (0 2 3), then the triangle (3 2 4).
  const std::vector<uint32_t> tris = {0, 1, 2, 0, 2, 3, 3, 2, 4};
  for (const PlyMesh* m : {&a, &l, &b}) {
    EXPECT_EQ(m->triangles, tris);
    ASSERT_EQ(m->positions.size(), 5u);
    ASSERT_EQ(m->normals.size(), 5u);
    ASSERT_EQ(m->uvs.size(), 5u);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(m->positions[size_t(i)], Vec3(kVerts[i].x, kVerts[i].y, float(kVerts[i].z)));
      EXPECT_EQ(m->normals[size_t(i)], Vec3(kVerts[i].nx, kVerts[i].ny, kVerts[i].nz));
      EXPECT_EQ(m->uvs[size_t(i)].x, kVerts[i].s);
      EXPECT_EQ(m->uvs[size_t(i)].y, kVerts[i].t);
    }
  }
}

void expectPlyError(const std::string& bytes, std::initializer_list<std::string> parts) {
  try {
    parsePly(bytes, "bad.ply");
    ADD_FAILURE() << "parsed";
  } catch (const Error& e) {
    for (const std::string& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST(Ply, DamagedFilesAreClearErrors) {
  expectPlyError("PLY\n", {"bad.ply:1:", "not a PLY file"});
  expectPlyError("ply\nformat ascii 1.0\nelement vertex 1\n", {"bad.ply", "no end_header"});
  expectPlyError("ply\nformat fancy 1.0\nend_header\n", {"bad.ply:2:", "unknown PLY format"});
  expectPlyError("ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n",
                 {"bad.ply:4:", "unknown property type \"half\""});
  std::string truncated = binary(false);
  truncated.resize(truncated.size() - 20);
  expectPlyError(truncated, {"bad.ply", "truncated"});
  std::string huge = binary(false);
  huge.replace(huge.find("element vertex 5"), 16, "element vertex 4000000000");
  expectPlyError(huge, {"bad.ply", "more than the file holds"});
  std::string badIndex = ascii();
  badIndex.replace(badIndex.find("0 3 3 2 4"), 9, "0 3 3 2 9");
  expectPlyError(badIndex, {"bad.ply", "face 1 refers to vertex 9"});
  std::string noFaces = ascii();
  noFaces.replace(noFaces.find("element face 2"), 14, "element face 0");
  expectPlyError(noFaces, {"bad.ply", "holds no faces"});
}

// An element without properties holds no bytes, whatever its count: it is
// skipped at once (a fuzzer's input once spent minutes counting 1e17 of them;
// tests/corpus/fuzz-slow-ply.ply).
TEST(Ply, AnElementWithoutPropertiesIsSkippedAtOnce) {
  std::string s = ascii();
  s.replace(s.find("element vertex 5"), 16, "element junk 99999999999999999\nelement vertex 5");
  EXPECT_EQ(parsePly(s, "junk.ply").triangles.size(), 9u);
}

// Through a scene: to_world moves the points, the normals are the file's
// (turned by to_world), the uvs are kept as written (flip_tex_coords false)
// for the texture that reads them.
TEST(Ply, AShapeLoadsWithItsNormalsAndUVs) {
  const std::string dir = testing::TempDir();
  std::ofstream(dir + "/mesh.ply", std::ios::binary) << binary(true);
  auto scene = sceneFromString(R"(<scene version="3.0.0">
<sensor type="perspective"><transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>
<shape type="ply"><string name="filename" value=")" +
                               dir + R"(/mesh.ply"/>
<transform name="to_world"><translate x="10"/></transform>
<bsdf type="diffuse"><texture name="reflectance" type="checkerboard"/></bsdf></shape></scene>)");
  ASSERT_EQ(scene->shapes().size(), 1u);
  const auto* mesh = dynamic_cast<const TriangleMesh*>(scene->shapes()[0].get());
  ASSERT_NE(mesh, nullptr);
  EXPECT_EQ(mesh->triangleCount(), 3u);
  // Camera-relative: the camera at (0, 0, 5) is the origin.
  Ray ray;
  ray.o = Vec3(10.5f, -0.5f, 0);
  ray.d = Vec3(0, 0, -1);
  ray.tmax = 100;
  Hit hit;
  ASSERT_TRUE(scene->intersect(ray, hit));
  EXPECT_NEAR(hit.uv.x, 0.75f, 1e-5f);
  EXPECT_NEAR(hit.uv.y, 0.25f, 1e-5f);
  EXPECT_NEAR(hit.ns.z, 1.0f, 1e-6f);
}

}  // namespace
}  // namespace kiln::test
