#include "render/io/png_file.h"

#include <png.h>

#include "render/core/error.h"

namespace kiln {

void writePngFile(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
  if (rgb.size() != size_t(width) * height * 3)
    throw Error(path, 0, "image size does not match its pixels");
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(width);
  image.height = png_uint_32(height);
  image.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&image, path.c_str(), 0, rgb.data(), 0, nullptr)) {
    const std::string why = image.message;
    png_image_free(&image);
    throw Error(path, 0, "cannot write the image: " + why);
  }
}

}  // namespace kiln
