// Spectra as Mitsuba 3's RGB variants read them. Kiln renders in linear
// sRGB; a scene's wavelength:value spectrum becomes one RGB when it is read.
#pragma once

#include <vector>

#include "render/core/math.h"

namespace kiln {

// CIE XYZ to linear sRGB (D65 white), the matrix Mitsuba uses.
Color xyzToLinearSRGB(const Vec3& xyz);

// How a spectrum is used, which decides its conversion (Mitsuba's rules):
// emitted radiance is integrated as it is; anything else (reflectances,
// tints, indices of refraction) is seen under D65.
enum class SpectrumUse { Emission, Surface };

// The piecewise-linear spectrum through (wavelengths[i], values[i]) in nm
// (increasing, at least two; zero outside their range), integrated against
// the CIE 1931 observer by Mitsuba's 1000-point rule over 360-830 nm, then
// XYZ to linear sRGB. Normalised so that a flat spectrum of 1 has Y = 1
// (for Surface, under D65 normalised the same way, so a flat reflectance of
// 1 is white). The result is not clamped.
Color spectrumToRGB(const std::vector<double>& wavelengths, const std::vector<double>& values,
                    SpectrumUse use);

}  // namespace kiln
