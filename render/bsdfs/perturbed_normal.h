// The base of BSDFs that only change the shading normal (bumpmap,
// normalmap): every lobe is the nested BSDF's, evaluated in the frame of the
// normal perturbNormal() put into the hit. With use_shadowing_function (the
// default, as Mitsuba's) the hit also carries Estevez et al.'s shadowing
// term, which the integrators apply (render/bsdfs/shadow_terminator.h).
#pragma once

#include "render/bsdfs/nested.h"

namespace kiln {

class PerturbedNormalBSDF : public NestedBSDF {
 public:
  PerturbedNormalBSDF(std::shared_ptr<BSDF> nested, bool shadowing)
      : NestedBSDF(std::move(nested)), shadowing_(shadowing) {}
  bool perturbsNormal() const override { return true; }
  // The irradiance cache's diffuse shortcut assumes the unperturbed frame.
  bool isDiffuse() const override { return false; }

 protected:
  // Puts `n` into hit.ns when it lies on the geometric normal's side (as the
  // shading normal must), mirrored about the old shading normal first when
  // the ray would see it from behind (Mitsuba's flip_invalid_normals); with
  // the shadowing term, keeps the old normal and the term's alpha^2.
  void replaceNormal(Hit& hit, const Vec3& wo, Vec3 n) const;

 private:
  bool shadowing_;
};

// The flags both plugins take: use_shadowing_function (returned; default
// true) and flip_invalid_normals (true only).
bool readPerturbedNormalFlags(const PluginNode& node);

}  // namespace kiln
