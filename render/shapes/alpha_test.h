// Mitsuba's mask as Embree sees it: a filter on a masked shape's geometry
// that keeps each candidate hit with the probability the shape's opacity
// gives at its uv, for camera, shadow and every other ray alike.
#pragma once

#include <embree3/rtcore.h>

namespace kiln {

class Shape;

// Installs the filter on g (before rtcCommitGeometry); `shape` must outlive
// the Embree scene, and shape.opacity must be set.
void installAlphaTest(RTCGeometry g, const Shape& shape);

}  // namespace kiln
