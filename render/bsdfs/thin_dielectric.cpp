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

bool ThinDielectricBSDF::sample(const Vec3& wo, float uLobe, Vec2, BSDFSample& out, Vec2 uv) const {
  if (wo.z == 0) return false;
  const float R = reflectance(wo.z);
  out.delta = true;
  if (uLobe < R) {
    out.wi = Vec3(-wo.x, -wo.y, wo.z);
    out.weight = tints_.reflect->eval(uv);
    out.pdf = R;
  } else {
    out.wi = -wo;
    out.weight = tints_.transmit->eval(uv);
    out.pdf = 1 - R;
  }
  return out.pdf > 0;
}

std::shared_ptr<BSDF> createThinDielectric(const PluginNode& node) {
  const float in = readIOR(node, "int_ior", "bk7"), ext = readIOR(node, "ext_ior", "air");
  return std::make_shared<ThinDielectricBSDF>(in / ext,
                                              readDielectricTints(node, "a thindielectric"));
}

}  // namespace kiln
