// Shared set-up for tests that render: scenes from strings, films, samples.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "reconstruct/metrics/metrics.h"
#include "render/film/film.h"
#include "render/integrators/integrator.h"
#include "render/integrators/renderer.h"
#include "render/scene/scene.h"

namespace kiln::test {

std::unique_ptr<Scene> sceneFromString(const std::string& xml, const SceneOverrides& ov = {});
Film renderScene(const Scene& scene, const std::string& integrator, int spp, int threads = 0,
                 uint64_t seed = 0, const std::string& sampler = "independent");
// A closed cube around the camera (flip_normals) with diffuse albedo a,
// emitting `emit`, at 8x8 pixels.
// `integratorExtra` is XML placed inside the <integrator> element.
std::string furnaceScene(double albedo, double emit, int maxDepth,
                         const std::string& integratorExtra = "");
// A camera inside a closed sphere (flip_normals) of diffuse albedo a emitting
// e, at size x size pixels: L = e / (1 - a) everywhere.
std::string insideSphereScene(double albedo, double emit, int size);
// A camera inside a closed diffuse sphere (albedo 0.5) that emits Le inward,
// on a size x size film: every pixel sees Le / (1 - 0.5) = 2 Le. The sphere
// has radius 2 * scale, its centre at (offset, offset, offset); the camera's
// clipping planes scale with it (Mitsuba's defaults, 0.01 and 1e4, would clip
// a scene of another size, as they should).
std::string emittingSphereAt(double offset, double scale, double Le, int size);
// v with every digit a double holds, for scene XML.
std::string num(double v);
std::string sharedPath(const std::string& rel);  // under ../shared
// A w x h image of the value v in every channel.
RGBImage constantImage(int w, int h, float v);
// The failure message of a test whose shared scene is missing: the tests
// need ../shared beside the checkout and say so rather than skip.
std::string sharedMissing(const std::string& path);

// For comparisons against a full-resolution reference box-downsampled by f:
// the variance of the f x f block mean at block (x, y), channel c, estimated
// from squared differences of horizontally adjacent reference pixels (an
// overestimate where the image has gradients, so conservative).
double referenceBlockVariance(const RGBImage& full, int f, int x, int y, int c);
// Rec. 709 luminance of a reference pixel above `threshold`.
bool brightPixel(const RGBImage& full, int x, int y, double threshold);
// One flag per block (1 = compared): 0 where any full-resolution pixel (x, y)
// of the block has a pixel (u, v) within `ring` for which hit(x, y, u, v).
std::vector<unsigned char> maskBlocksNear(const RGBImage& full, int f, int ring,
                                          const std::function<bool(int, int, int, int)>& hit);

// Double-precision vectors for closed forms.
using D3 = std::array<double, 3>;
D3 sub(D3 a, D3 b);
double dotd(D3 a, D3 b);
D3 crossd(D3 a, D3 b);
D3 unit(D3 a);
// Lambert's formula: the irradiance per unit radiance at x (normal n) from a
// convex polygon `verts` wholly above x's horizon, E = 1/2 |sum_i theta_i (n .
// unit(v_i x v_(i+1)))| (pi times the form factor).
double lambertIrradiance(D3 x, D3 n, const std::vector<D3>& verts);
// A diffuse plane z = 0 (rho 0.6, 20 x 20) under a rectangular light facing
// down at height 1 (radiance 1, 2, 3), after `head` (sensor, integrator);
// the light's corners for lambertIrradiance.
std::string polygonLightScene(const std::string& head);
std::vector<D3> polygonLightCorners();

// A GoogleTest name for an integrator parameter ("emit-reflect" -> "emit_reflect").
std::string integratorParamName(const testing::TestParamInfo<std::string>& info);

}  // namespace kiln::test
