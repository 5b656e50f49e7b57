// ZIP and ZIPS scanline EXRs written through OpenEXR's core library, their
// blocks compressed in parallel by libdeflate (exr_zip.h) rather than by
// OpenEXR's zlib: the films every stage writes, in the same format.
#pragma once

#include <string>
#include <vector>

#include "render/io/exr_file.h"

namespace kiln {

// As writeExrFile with ExrCompression::Zip (16 lines a block) or, with
// `oneLinePerBlock`, ExrCompression::Zips. Throws kiln::Error.
void writeZipExrFile(const std::string& path, int width, int height,
                     const std::vector<std::string>& channels, const ExrRowFiller& fill,
                     const ExrAttributes& attributes, bool oneLinePerBlock);

}  // namespace kiln
