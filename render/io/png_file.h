// 8-bit RGB PNG files through libpng.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace kiln {

// Writes `rgb` (3 bytes per pixel, row-major) to `path` as given; no atomic
// rename here (image_io does that). Throws kiln::Error naming the path.
void writePngFile(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);

}  // namespace kiln
