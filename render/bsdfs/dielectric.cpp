#include "render/bsdfs/dielectric.h"

#include <map>

#include "render/bsdfs/fresnel.h"
#include "render/scene/scene_xml.h"

namespace kiln {

bool DielectricBSDF::sample(const Vec3& wo, float uLobe, Vec2, BSDFSample& out, Vec2 uv) const {
  const DielectricFresnel f = fresnelDielectric(wo.z, eta_);
  out.delta = true;
  if (uLobe < f.F) {
    out.wi = Vec3(-wo.x, -wo.y, wo.z);
    out.weight = tints_.reflect->eval(uv);
    out.pdf = f.F;
    return true;
  }
  // Snell's law; cosThetaT already lies on the far side.
  out.wi = Vec3(-wo.x * f.etaTI, -wo.y * f.etaTI, f.cosThetaT);
  out.weight = tints_.transmit->eval(uv) * (f.etaTI * f.etaTI);
  out.pdf = 1 - f.F;
  return true;
}

float readIOR(const PluginNode& node, const std::string& name, const std::string& def) {
  // Mitsuba's table of named media (a subset of it).
  static const std::map<std::string, float> table = {{"vacuum", 1.0f},
                                                     {"helium", 1.000036f},
                                                     {"hydrogen", 1.000132f},
                                                     {"air", 1.000277f},
                                                     {"water", 1.3330f},
                                                     {"ethanol", 1.361f},
                                                     {"water ice", 1.31f},
                                                     {"fused quartz", 1.458f},
                                                     {"pyrex", 1.470f},
                                                     {"acrylic glass", 1.49f},
                                                     {"polypropylene", 1.49f},
                                                     {"bk7", 1.5046f},
                                                     {"sodium chloride", 1.544f},
                                                     {"amber", 1.55f},
                                                     {"pet", 1.5750f},
                                                     {"diamond", 2.419f}};
  const Property* p = node.find(name);
  float v;
  if (!p) {
    v = table.at(def);
  } else if (p->kind == Property::Kind::String) {
    auto it = table.find(p->text);
    if (it == table.end()) node.fail(*p, "unknown medium \"" + p->text + "\"; give a number");
    v = it->second;
  } else if (p->kind == Property::Kind::Float || p->kind == Property::Kind::Integer) {
    v = float(p->number);
  } else {
    node.fail(*p, "must be a <float> or the <string> name of a medium");
  }
  if (!(v > 0)) node.fail(*p, "an index of refraction must be positive");
  return v;
}

DielectricTints readDielectricTints(const PluginNode& node, const std::string& what, bool rough) {
  if (rough)
    allowOnlyTextures(
        node, {"specular_reflectance", "specular_transmittance", "alpha", "alpha_u", "alpha_v"},
        what);
  else
    allowOnlyTextures(node, {"specular_reflectance", "specular_transmittance"}, what);
  return DielectricTints(readNonNegativeTexture(node, "specular_reflectance", Color(1)),
                         readNonNegativeTexture(node, "specular_transmittance", Color(1)));
}

std::shared_ptr<BSDF> createDielectric(const PluginNode& node) {
  const float in = readIOR(node, "int_ior", "bk7"), ext = readIOR(node, "ext_ior", "air");
  return std::make_shared<DielectricBSDF>(in / ext, readDielectricTints(node, "a dielectric"));
}

float DielectricBSDF::adjointScale(const Vec3& wo, const Vec3& wi) const {
  if (wo.z * wi.z >= 0) return 1;
  const DielectricFresnel f = fresnelDielectric(wo.z, eta_);
  return 1 / (f.etaTI * f.etaTI);
}

}  // namespace kiln
