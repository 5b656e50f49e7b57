#include "render/io/image_decoder.h"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>

#include "render/core/error.h"
#include "render/io/exr_file.h"

#ifndef KILN_MODULE_DIR
#error "KILN_MODULE_DIR names the build's folder of kiln_image_formats.so"
#endif

namespace kiln {

namespace fs = std::filesystem;

namespace {

constexpr const char* kModuleName = "kiln_image_formats.so";

// Beside the running binary first (a moved build), then where it was built.
std::vector<fs::path> moduleFolders() {
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path());
  if (dirs.empty() || fs::path(KILN_MODULE_DIR) != dirs.front()) dirs.emplace_back(KILN_MODULE_DIR);
  return dirs;
}

struct Module {
  DecodeImageFunction decode = nullptr;
  std::string error;  // why it could not be loaded
};

const Module& module() {
  static const Module m = [] {
    Module r;
    std::string tried;
    for (const fs::path& dir : moduleFolders()) {
      const fs::path file = dir / kModuleName;
      void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
      const char* why = nullptr;
      if (handle) {
        r.decode = reinterpret_cast<DecodeImageFunction>(dlsym(handle, "kiln_decode_image"));
        if (r.decode) return r;
        why = "has no kiln_decode_image";
      } else {
        why = dlerror();
      }
      tried += (tried.empty() ? "" : "; ") + file.string() + ": " + (why ? why : "not loaded");
    }
    r.error = "kiln reads this format through its module " + std::string(kModuleName) +
              ", which did not load (" + tried + "); rebuild kiln (bash tools/build)";
    return r;
  }();
  return m;
}

}  // namespace

namespace {

// Keeps the channels `only` names, in the image's order.
void keepChannels(DecodedImage& img, const std::vector<std::string>& only) {
  std::vector<size_t> from;
  std::vector<std::string> names;
  for (size_t c = 0; c < img.channels.size(); ++c)
    if (std::find(only.begin(), only.end(), img.channels[c]) != only.end()) {
      from.push_back(c);
      names.push_back(img.channels[c]);
    }
  const size_t nc = img.channels.size(), pixels = size_t(img.width) * size_t(img.height);
  ImageValues values(pixels * from.size());
  for (size_t p = 0; p < pixels; ++p)
    for (size_t k = 0; k < from.size(); ++k)
      values[p * from.size() + k] = img.values[p * nc + from[k]];
  img.values = std::move(values);
  img.channels = std::move(names);
}

DecodedImage decode(const std::string& path, bool keepBytes, const std::vector<std::string>* only) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path, 0, "image not found; check the path");
  if (fs::is_directory(path, ec)) throw Error(path, 0, "cannot read the image: it is a folder");
  // An .exr is read as OpenEXR only: on a damaged file a generic reader would
  // try every format it has (video, GIS, DICOM...), slowly, before failing.
  if (fs::path(path).extension() == ".exr") return readExrFile(path, only);
  const Module& m = module();
  if (!m.decode) throw Error(path, 0, "cannot read the image: " + m.error);
  DecodedImage out;
  std::string error;
  if (!m.decode(path, keepBytes, kMaxImageSide, double(1u << 29), out, error))
    throw Error(path, 0, "cannot read the image: " + error);
  if (only) keepChannels(out, *only);
  return out;
}

}  // namespace

DecodedImage decodeImageFile(const std::string& path, bool keepBytes) {
  return decode(path, keepBytes, nullptr);
}

DecodedImage decodeImageChannels(const std::string& path, const std::vector<std::string>& only) {
  return decode(path, false, &only);
}

}  // namespace kiln
