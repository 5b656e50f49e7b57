// Shared set-up for tests that render: scenes from strings, films, samples.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>

#include "film.h"
#include "integrator.h"
#include "metrics.h"
#include "renderer.h"
#include "scene.h"

namespace kiln::test {

std::unique_ptr<Scene> sceneFromString(const std::string& xml, const SceneOverrides& ov = {});
Film renderScene(const Scene& scene, const std::string& integrator, int spp, int threads = 0,
                 uint64_t seed = 0, const std::string& sampler = "independent");
// A closed cube around the camera (flip_normals) with diffuse albedo a,
// emitting `emit`, at 8x8 pixels.
// `integratorExtra` is XML placed inside the <integrator> element.
std::string furnaceScene(double albedo, double emit, int maxDepth,
                         const std::string& integratorExtra = "");
std::string sharedPath(const std::string& rel);  // under ../shared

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

// A GoogleTest name for an integrator parameter ("emit-reflect" -> "emit_reflect").
std::string integratorParamName(const testing::TestParamInfo<std::string>& info);

}  // namespace kiln::test
