// Mitsuba's `spot` emitter: a point light shining into a cone about its
// local +z (to_world orients it, usually by a lookat), at full intensity
// within beam_width of the axis and falling linearly in angle to zero at
// cutoff_angle. Light subpaths leave it uniformly within the cutoff cone,
// as Mitsuba's do.
#pragma once

#include "render/core/math.h"
#include "render/lights/point_light.h"

namespace kiln {

class SpotLight final : public PointLight {
 public:
  // Angles in degrees, 0 < beamWidth <= cutoff < 180 checked by the reader.
  SpotLight(const Vec3& position, const Vec3& axis, const Color& intensity, double cutoffDegrees,
            double beamWidthDegrees);
  double pdfEmitDir(const Vec3& w) const override;

 protected:
  float falloff(const Vec3& w) const override;
  Vec3 sampleDirection(Vec2 u, double& pdf) const override;
  double weightedSolidAngle() const override;

 private:
  Frame frame_;
  double cutoff_, beam_;        // radians
  double cosCutoff_, cosBeam_;  // their cosines
  double oneMinusCosCutoff_;    // 1 - cosCutoff_ without cancellation
};

}  // namespace kiln
