// The image formats beyond OpenEXR (PNG, JPEG, HDR, TIFF, ...) through
// OpenImageIO, built as a module that kiln loads only when it first reads
// such a file: OpenImageIO brings some 250 shared libraries, whose loading
// would otherwise cost every kiln command a third of a second at start.
#include <OpenImageIO/imageio.h>

#include "render/io/decoded_image.h"

extern "C" bool kiln_decode_image(const std::string& path, bool keepBytes, int maxSide,
                                  double maxValues, kiln::DecodedImage& out, std::string& error) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    error = OIIO::geterror();
    return false;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.deep) {
    error = "is a deep image; a flat image is needed";
    return false;
  }
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.width > maxSide ||
      spec.height > maxSide || double(spec.width) * spec.height * spec.nchannels > maxValues) {
    error = "claims " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + "x" +
            std::to_string(spec.nchannels) + " values, more than kiln reads";
    return false;
  }
  out.width = spec.width;
  out.height = spec.height;
  out.channels = spec.channelnames;
  const auto base = spec.format.basetype;
  out.type = base == OIIO::TypeDesc::UINT8 ? kiln::DecodedImage::Type::UInt8
             : base == OIIO::TypeDesc::HALF || base == OIIO::TypeDesc::FLOAT ||
                     base == OIIO::TypeDesc::DOUBLE
                 ? kiln::DecodedImage::Type::Float
                 : kiln::DecodedImage::Type::Integer;
  const size_t count = size_t(spec.width) * spec.height * spec.nchannels;
  bool ok;
  if (keepBytes && out.type == kiln::DecodedImage::Type::UInt8) {
    out.bytes.resize(count);
    ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, out.bytes.data());
  } else {
    out.values.resize(count);
    ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, out.values.data());
  }
  if (!ok) {
    error = "cannot decode the pixels: " + in->geterror();
    return false;
  }
  for (const auto& p : spec.extra_attribs) out.metadata[p.name().string()] = p.get_string();
  in->close();
  return true;
}
