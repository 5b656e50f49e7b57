// Mitsuba's `spot` emitter: a point light shining into a cone about its
// local +z (to_world orients it, usually by a lookat), at full intensity
// within beam_width of the axis and falling linearly in angle to zero at
// cutoff_angle. Light subpaths leave it uniformly within the cutoff cone,
// as Mitsuba's do. An optional `texture` is projected along the beam as
// Mitsuba projects it: a direction with local coordinates (x, y, z) (by the
// inverse of to_world, so its x and y axes orient the image) looks the
// texture up at uv = 0.5 + 0.5 (x, y) / (z tan(cutoff_angle)), and the
// intensity is scaled by it.
#pragma once

#include "render/core/math.h"
#include "render/core/transform.h"
#include "render/lights/point_light.h"
#include "render/textures/texture.h"

#include <memory>

namespace kiln {

class SpotLight final : public PointLight {
 public:
  // Angles in degrees, 0 < beamWidth <= cutoff < 180 checked by the reader.
  SpotLight(const Vec3& position, const Vec3& axis, const Color& intensity, double cutoffDegrees,
            double beamWidthDegrees);
  // Projects `texture` through `toWorld`'s orientation (see above).
  void project(std::shared_ptr<const Texture> texture, const Transform& toWorld);
  double pdfEmitDir(const Vec3& w) const override;

 protected:
  Color falloff(const Vec3& w) const override;
  Vec3 sampleDirection(Vec2 u, double& pdf) const override;
  double weightedSolidAngle() const override;

 private:
  Frame frame_;
  double cutoff_, beam_;                    // radians
  double cosCutoff_, cosBeam_;              // their cosines
  double tanCutoff_;                        // the texture's uv scale
  double oneMinusCosCutoff_;                // 1 - cosCutoff_ without cancellation
  std::shared_ptr<const Texture> texture_;  // projected, or null
  Transform toWorld_;                       // whose inverse gives the local direction
};

}  // namespace kiln
