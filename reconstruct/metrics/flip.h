// The FLIP difference evaluators: LDR-FLIP (Andersson et al., "FLIP: A
// Difference Evaluator for Alternating Images", HPG 2020) and HDR-FLIP
// (Andersson et al., "Visualizing Errors in Rendered High Dynamic Range
// Images", Eurographics 2021), written from the papers' formulas.
//
// LDR-FLIP, per pixel, on sRGB images in [0, 1], viewed at `ppd` pixels per
// degree (default: a 0.7 m wide 4K monitor seen from 0.7 m, 67 ppd):
//   colour:  sRGB -> linear -> XYZ -> YyCxCz (CIELAB's opponent axes without
//            the cube root); each channel convolved with its contrast
//            sensitivity filter, a normalised sum of Gaussians
//            a1 sqrt(pi/b1) exp(-pi^2 r^2/b1) + a2 sqrt(pi/b2) exp(-pi^2 r^2/b2)
//            (r in degrees; A: 1, 0.0047; RG: 1, 0.0053; BY: 34.1, 0.04 and
//            13.5, 0.025); back to linear RGB clamped to [0, 1]; CIELAB with
//            the Hunt adjustment (a, b scaled by L/100); the HyAB distance
//            |dL| + ||(da, db)||, raised to qc = 0.7 and remapped so that
//            [0, pc cmax] -> [0, pt] and [pc cmax, cmax] -> [pt, 1]
//            (pc = 0.4, pt = 0.95, cmax = the exponentiated HyAB distance
//            of green and blue).
//   features: on the normalised achromatic channel (Yy + 16)/116, edges by
//            the first and points by the second derivative of a Gaussian of
//            standard deviation 0.5 * 0.082 ppd (positive and negative
//            weights each normalised to 1); dF = the larger of the
//            differences of the edge and point magnitudes, (dF/sqrt 2)^qf
//            with qf = 0.5.
//   error:   dE_c ^ (1 - dE_f), in [0, 1].
// HDR-FLIP: the per-pixel maximum of LDR-FLIP over exposures 2^e, e stepped
// evenly from the start exposure (the reference's brightest luminance maps to
// 0.85 through the tone curve) to the stop exposure (its median luminance
// maps to 0.85), max(2, ceil(stop - start)) of them, both images tone-mapped
// by the ACES filmic fit (Narkowicz) before sRGB encoding.
#pragma once

#include <vector>

#include "reconstruct/metrics/metrics.h"

namespace kiln {

inline constexpr double kFlipDefaultPPD = 0.7 * 3840 / 0.7 * 3.14159265358979323846 / 180;

// Per-pixel LDR-FLIP of sRGB-encoded images (values in [0, 1]).
std::vector<float> ldrFlipMap(const RGBImage& testSrgb, const RGBImage& refSrgb,
                              double ppd = kFlipDefaultPPD);
// Per-pixel HDR-FLIP of linear images.
std::vector<float> hdrFlipMap(const RGBImage& test, const RGBImage& ref,
                              double ppd = kFlipDefaultPPD);
// The mean of hdrFlipMap over the image (or the mask's pixels).
double hdrFlip(const RGBImage& test, const RGBImage& ref,
               const std::vector<unsigned char>& mask = {});

}  // namespace kiln
