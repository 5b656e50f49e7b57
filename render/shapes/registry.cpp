// The shape table: one row per Mitsuba 3 shape plugin Kiln reads. What every
// shape takes (to_world, flip_normals, a nested BSDF, an area emitter) is
// read here.
#include <memory>

#include "render/lights/area.h"
#include "render/lights/emitter.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"

namespace kiln {

namespace {

std::vector<ParameterSpec> withShared(const std::vector<ParameterSpec>& own) {
  return withParameters(
      {{"to_world", "transform", "identity", "", "places the shape"},
       {"flip_normals", "boolean", "false", "", "turn the shape's normals inward"}},
      own);
}

const std::vector<ParameterSpec> kMeshFileParameters = {
    {"filename", "string", "(required)", "", "the mesh file, relative to the scene"},
    {"face_normals", "boolean", "false", "", "ignore the file's vertex normals"},
    {"flip_tex_coords", "boolean", "true", "", "v -> 1 - v on the texture coordinates"}};

// An area emitter nested in a shape; one that emits nothing is no light.
void readAreaEmitter(const PluginNode& c, Shape& shape) {
  if (c.type != "area") c.fail("only \"area\" emitters can be attached to a shape");
  allowOnlyTextures(c, {"radiance"}, "an area emitter");
  if (auto texture = readEmissionTexture(c, "radiance")) {
    c.checkAllRead();
    if (texture->maxValue() > 0) shape.areaLight = std::make_shared<AreaLight>(shape, texture);
    return;
  }
  const Color radiance = readEmission(c, "radiance");
  c.checkAllRead();
  if (!isBlack(radiance)) shape.areaLight = std::make_shared<AreaLight>(shape, radiance);
}

}  // namespace

const PluginTable<ShapeFactory>& shapeTable() {
  static const PluginTable<ShapeFactory> table(
      "shape type",
      {
          {{"rectangle", "the square [-1, 1]^2 in z = 0, facing +z", withShared({})},
           createRectangle},
          {{"cube", "the cube [-1, 1]^3", withShared({})}, createCube},
          {{"sphere", "an analytic sphere",
            withShared({{"center", "point", "0, 0, 0", "", "the centre before to_world"},
                        {"radius", "float", "1", "> 0", "the radius before to_world"}})},
           createSphere},
          {{"disk", "an analytic disk: the unit disk in z = 0, facing +z", withShared({})},
           createDisk},
          {{"obj", "a Wavefront OBJ triangle mesh", withShared(kMeshFileParameters)}, createObj},
          {{"ply", "a Stanford PLY triangle mesh (ASCII or binary)",
            withShared(
                {{"filename", "string", "(required)", "", "the mesh file"},
                 {"face_normals", "boolean", "false", "", "ignore the file's vertex normals"},
                 {"flip_tex_coords", "boolean", "false", "",
                  "v -> 1 - v on the texture coordinates"}})},
           createPly},
          {{"shapegroup",
            "shapes kept out of the scene, to be placed by instances (top level, with an id)",
            {{"(shape)", "shape", "", "one or more nested shapes", "what is instanced"}}},
           nullptr},
          {{"instance",
            "a shapegroup placed by a transform (Embree instancing: stored once, traced "
            "anywhere)",
            {{"(ref)", "shapegroup", "", "one <ref> to a shapegroup", "what is placed"},
             {"to_world", "transform", "identity", "", "places it"}}},
           nullptr},
      });
  return table;
}

namespace {
// Whether a texture is nested anywhere under `node` (its BSDF, a referenced
// one, masks, bump and normal maps, a textured emitter).
bool holdsTexture(const PluginNode& node) {
  for (const auto& c : node.children)
    if (c->tag == "texture" || holdsTexture(*c)) return true;
  return false;
}
}  // namespace

std::shared_ptr<Shape> createShape(const PluginNode& node, const std::string& directory,
                                   ShapeStats& stats, const Transform& worldShift) {
  const ShapeContext ctx{directory, worldShift * node.getTransform("to_world"),
                         node.getBool("flip_normals", false), stats};
  const auto& entry = shapeTable().find(node.type, node.file, node.line);
  if (!entry.create)
    node.fail("a " + node.type +
              " belongs at the top level of the scene (Kiln instances one level)");
  std::shared_ptr<Shape> shape = entry.create(node, ctx);
  shape->id = node.id;
  int emitters = 0;
  for (auto& c : node.children) {
    if (c->tag == "bsdf") {
      if (shape->bsdf) c->fail("a shape takes at most one BSDF");
      shape->bsdf = createBSDF(*c);
    } else if (c->tag == "emitter") {
      if (emitters++) c->fail("a shape takes at most one emitter");
      readAreaEmitter(*c, *shape);
    } else {
      c->fail("<" + c->tag + "> cannot be nested in a shape");
    }
  }
  if (shape->isEmitter() && !(shape->area() > 0))
    node.fail("an emitting shape needs at least one non-degenerate triangle");
  // Mitsuba's default material.
  if (!shape->bsdf) shape->bsdf = std::make_shared<DiffuseBSDF>(Color(0.5f));
  shape->perturbsNormal = shape->bsdf->perturbsNormal();
  shape->anisotropic = shape->bsdf->isAnisotropic();
  shape->opacity = shape->bsdf->opacity();
  if (shape->opacity && shape->isEmitter())
    node.fail(
        "a masked shape cannot emit (light sampling would pick points the mask cuts "
        "away); give the light its own shape without the mask");
  if (auto* mesh = dynamic_cast<TriangleMesh*>(shape.get());
      mesh && !shape->anisotropic && !holdsTexture(node))
    mesh->dropUVs();
  node.checkAllRead();
  return shape;
}

}  // namespace kiln
