// Shared set-up for tests that render: scenes from strings, films, samples.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "film.h"
#include "integrator.h"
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

// A GoogleTest name for an integrator parameter ("emit-reflect" -> "emit_reflect").
std::string integratorParamName(const testing::TestParamInfo<std::string>& info);

}  // namespace kiln::test
