#include "render/textures/texture.h"

#include <cmath>

#include "render/scene/scene_xml.h"

namespace kiln {

bool CheckerboardTexture::firstColourAt(Vec2 uv) const {
  const Vec3 t = toUV_.point(Vec3(uv.x, uv.y, 0));
  const float u = t.x - std::floor(t.x), v = t.y - std::floor(t.y);
  return (u > 0.5f) == (v > 0.5f);
}

Color CheckerboardTexture::eval(Vec2 uv) const {
  return firstColourAt(uv) ? c0_ : c1_;
}

float CheckerboardTexture::evalScalar(Vec2 uv) const {
  return luminance(firstColourAt(uv) ? c1_ : c0_);
}

std::shared_ptr<Texture> createRawConstant(const PluginNode& node) {
  const Property* p = node.find("value");
  if (!p) node.fail("rawconstant needs a value (a <float> or a <vector>)");
  const Color c = p->kind == Property::Kind::Vector ? Color(node.getVector("value", Vec3(0)))
                                                    : Color(float(node.getFloat("value", 0)));
  if (!isFinite(c)) node.fail(*p, "the value must be finite");
  return std::make_shared<ConstantTexture>(c);
}

std::shared_ptr<Texture> createCheckerboard(const PluginNode& node) {
  return std::make_shared<CheckerboardTexture>(node.getRGB("color0", Color(0.4f)),
                                               node.getRGB("color1", Color(0.2f)),
                                               node.getTransform("to_uv"));
}

std::shared_ptr<Texture> readReflectanceTexture(const PluginNode& owner, const std::string& name,
                                                Color def) {
  auto t = readTexture(owner, name, def);
  if (t->minValue() < 0 || t->maxValue() > 1)
    owner.fail(name + " must lie in [0, 1] (energy conservation)");
  return t;
}

std::shared_ptr<Texture> readNonNegativeTexture(const PluginNode& owner, const std::string& name,
                                                Color def) {
  auto t = readTexture(owner, name, def);
  if (t->minValue() < 0) owner.fail(name + " must be non-negative");
  return t;
}

void allowOnlyTextures(const PluginNode& owner, std::initializer_list<const char*> names,
                       const std::string& what) {
  for (auto& c : owner.children) {
    bool ok = false;
    for (const char* n : names) ok |= c->tag == "texture" && c->name == n;
    if (ok) continue;
    std::string list;
    for (const char* n : names) list += std::string(list.empty() ? "" : ", ") + n;
    c->fail(what + " takes only textures named " + list);
  }
}

bool hasNestedTexture(const PluginNode& owner, const std::string& name) {
  for (auto& c : owner.children)
    if (c->tag == "texture" && c->name == name) return true;
  return false;
}

std::shared_ptr<Texture> readTexture(const PluginNode& owner, const std::string& name, Color def) {
  for (auto& c : owner.children)
    if (c->tag == "texture" && c->name == name) {
      if (owner.has(name)) owner.fail("\"" + name + "\" is given both as a value and a texture");
      return createTexture(*c);
    }
  return std::make_shared<ConstantTexture>(owner.getRGB(name, def));
}

}  // namespace kiln
