// The base of BSDFs that only change the shading normal (bumpmap,
// normalmap): every lobe is the nested BSDF's, evaluated in the frame of the
// normal perturbNormal() put into the hit. Mitsuba's shadow-terminator
// softening (use_shadowing_function, Chiang et al. 2019) is not applied:
// Kiln's BSDFs see only local directions.
#pragma once

#include "render/bsdfs/nested.h"

namespace kiln {

class PerturbedNormalBSDF : public NestedBSDF {
 public:
  using NestedBSDF::NestedBSDF;
  bool perturbsNormal() const override { return true; }
  // The irradiance cache's diffuse shortcut assumes the unperturbed frame.
  bool isDiffuse() const override { return false; }

 protected:
  // Puts `n` into hit.ns when it lies on the geometric normal's side (as the
  // shading normal must), mirrored about the old shading normal first when
  // the ray would see it from behind (Mitsuba's flip_invalid_normals).
  static void replaceNormal(Hit& hit, const Vec3& wo, Vec3 n);
};

// The flags both plugins take: use_shadowing_function (accepted, see above)
// and flip_invalid_normals (true only).
void readPerturbedNormalFlags(const PluginNode& node);

}  // namespace kiln
