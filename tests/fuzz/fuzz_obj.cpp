// libFuzzer target: an OBJ mesh of arbitrary bytes, loaded through a scene
// that references it (tinyobjloader, then Kiln's triangle checks and Embree).
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "render/core/error.h"
#include "render/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/kiln-fuzz-obj-XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  {
    std::ofstream(dir + "/mesh.obj", std::ios::binary)
        .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  const std::string xml = R"(<scene version="3.0.0">
<sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/>
<integer name="height" value="4"/></film></sensor>
<shape type="obj"><string name="filename" value="mesh.obj"/></shape>
<shape type="rectangle"><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
</scene>)";
  try {
    auto scene = kiln::Scene::fromString(xml, dir, {});
  } catch (const kiln::Error&) {
  }
  return 0;
}
