// libFuzzer target: arbitrary bytes as the EXR input of `kiln reconstruct`
// (OpenImageIO's reader, the filter inputs, the box and gaussian filters) and
// of `--accumulate` (the film's statistics read back).
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "reconstruct/filters/filter_io.h"
#include "render/core/error.h"
#include "render/io/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = [] {
    char tmpl[] = "/tmp/kiln-fuzz-exr-XXXXXX";
    return std::string(mkdtemp(tmpl)) + "/in.exr";
  }();
  {
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    const kiln::Image img = kiln::readImage(path);
    if (double(img.width) * img.height > 1 << 16) return 0;  // the filters' cost, not bugs
    for (const char* f : {"box", "gaussian"}) {
      try {
        kiln::runFilter(img, f, {}, path);
      } catch (const kiln::Error&) {
      }
    }
    kiln::filmFromImage(img, path);
  } catch (const kiln::Error&) {
  }
  return 0;
}
