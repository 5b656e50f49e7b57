// Reads any image file kiln takes as input (textures, references, plain
// colour images): OpenEXR through the OpenEXR library, every other format
// through the image-formats module (image_formats_module.cpp), loaded on the
// first such file.
#pragma once

#include <string>
#include <vector>

#include "render/io/decoded_image.h"

namespace kiln {

// Throws kiln::Error naming `path` when the file is missing, damaged, larger
// than kiln reads (kMaxImageSide, 2^29 values), or when the module cannot be
// loaded (naming the folders searched).
DecodedImage decodeImageFile(const std::string& path, bool keepBytes);
// The same with only the channels `only` names (those the file has): an EXR's
// others are never stored; another format's are dropped once decoded.
DecodedImage decodeImageChannels(const std::string& path, const std::vector<std::string>& only);

}  // namespace kiln
