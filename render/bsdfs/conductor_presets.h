// Mitsuba 3's named conductor materials (`<string name="material"
// value="Au"/>`) as linear-sRGB complex indices of refraction.
#pragma once

#include <string>
#include <vector>

#include "render/core/math.h"

namespace kiln {

struct ConductorPreset {
  const char* name;
  Color eta, k;
};

// The preset of that name (Mitsuba's spelling, case-sensitive), or nullptr.
const ConductorPreset* findConductorPreset(const std::string& name);
std::vector<std::string> conductorPresetNames();

}  // namespace kiln
