#include "render/bsdfs/thin_dielectric.h"

#include <cmath>

#include "render/bsdfs/dielectric.h"
#include "render/bsdfs/fresnel.h"
#include "render/scene/scene_xml.h"

namespace kiln {

float ThinDielectricBSDF::reflectance(float cosTheta) const {
  const float F = fresnelDielectric(std::abs(cosTheta), eta_).F;
  return F < 1 ? F + (1 - F) * (1 - F) * F / (1 - F * F) : 1;
}

bool ThinDielectricBSDF::sample(const Vec3& wo, float uLobe, Vec2, BSDFSample& out, Vec2) const {
  if (wo.z == 0) return false;
  const float R = reflectance(wo.z);
  out.delta = true;
  if (uLobe < R) {
    out.wi = Vec3(-wo.x, -wo.y, wo.z);
    out.weight = r_;
    out.pdf = R;
  } else {
    out.wi = -wo;
    out.weight = t_;
    out.pdf = 1 - R;
  }
  return out.pdf > 0;
}

std::shared_ptr<BSDF> createThinDielectric(const PluginNode& node) {
  for (auto& c : node.children) c->fail("a thindielectric takes no nested plugins here");
  const float in = readIOR(node, "int_ior", "bk7"), ext = readIOR(node, "ext_ior", "air");
  const Color r = node.getRGB("specular_reflectance", Color(1));
  const Color t = node.getRGB("specular_transmittance", Color(1));
  if (minComponent(r) < 0 || minComponent(t) < 0)
    node.fail("specular_reflectance and specular_transmittance must be non-negative");
  return std::make_shared<ThinDielectricBSDF>(in / ext, r, t);
}

}  // namespace kiln
