#include "render/bsdfs/bsdf.h"

#include "render/core/warp.h"
#include "render/scene/scene_xml.h"
#include "render/shapes/shape.h"

namespace kiln {

Color DiffuseBSDF::eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  if (wo.z <= 0 || wi.z <= 0) return Color(0);
  return r_->eval(uv) * (kInvPi * wi.z);
}

float DiffuseBSDF::pdf(const Vec3& wo, const Vec3& wi, Vec2) const {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  return cosineHemispherePdf(wi);
}

bool DiffuseBSDF::sample(const Vec3& wo, float, Vec2 u, BSDFSample& out, Vec2 uv) const {
  if (wo.z <= 0) return false;
  out.wi = squareToCosineHemisphere(u);
  out.pdf = cosineHemispherePdf(out.wi);
  if (out.pdf <= 0) return false;
  out.weight = r_->eval(uv);  // (r/pi * cos) / (cos/pi)
  out.delta = false;
  return true;
}

namespace {
Vec3 flipZ(const Vec3& v) {
  return {v.x, v.y, -v.z};
}
}  // namespace

Color TwoSidedBSDF::eval(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  if (wo.z >= 0) return front_->eval(wo, wi, uv);
  return back_->eval(flipZ(wo), flipZ(wi), uv);
}

float TwoSidedBSDF::pdf(const Vec3& wo, const Vec3& wi, Vec2 uv) const {
  if (wo.z >= 0) return front_->pdf(wo, wi, uv);
  return back_->pdf(flipZ(wo), flipZ(wi), uv);
}

bool TwoSidedBSDF::sample(const Vec3& wo, float uLobe, Vec2 u, BSDFSample& out, Vec2 uv) const {
  if (wo.z >= 0) return front_->sample(wo, uLobe, u, out, uv);
  if (!back_->sample(flipZ(wo), uLobe, u, out, uv)) return false;
  out.wi = flipZ(out.wi);
  return true;
}

void TwoSidedBSDF::perturbNormal(Hit& hit, const Vec3& wo) const {
  (dot(wo, hit.ns) >= 0 ? front_ : back_)->perturbNormal(hit, wo);
}

Color TwoSidedBSDF::albedo(const Vec3& wo, Vec2 uv) const {
  return wo.z >= 0 ? front_->albedo(wo, uv) : back_->albedo(flipZ(wo), uv);
}

std::shared_ptr<BSDF> createDiffuse(const PluginNode& node) {
  auto r = readReflectanceTexture(node, "reflectance", Color(0.5f));
  allowOnlyTextures(node, {"reflectance"}, "a diffuse BSDF");
  return std::make_shared<DiffuseBSDF>(r);
}

std::shared_ptr<BSDF> createTwoSided(const PluginNode& node) {
  auto nested = node.childrenWithTag("bsdf");
  if (nested.empty() || nested.size() > 2 || nested.size() != node.children.size())
    node.fail("twosided needs one or two nested <bsdf> elements");
  auto front = createBSDF(*nested[0]);
  auto back = nested.size() == 2 ? createBSDF(*nested[1]) : front;
  if (front->opacity() != back->opacity())
    node.fail("twosided's front and back have different masks; put one mask around the twosided");
  return std::make_shared<TwoSidedBSDF>(front, back);
}

}  // namespace kiln
