// An OpenEXR core-library context (openexr.h) for one file, whose failures
// become kiln::Error naming the file and OpenEXR's message.
#pragma once

#include <OpenEXR/openexr.h>

#include <string>

namespace kiln {

class ExrCoreFile {
 public:
  enum class Mode { Read, Write };
  ExrCoreFile(const std::string& path, Mode mode);
  ~ExrCoreFile();
  ExrCoreFile(const ExrCoreFile&) = delete;
  ExrCoreFile& operator=(const ExrCoreFile&) = delete;

  exr_context_t get() const { return ctx_; }
  // Throws kiln::Error unless `r` is success.
  void check(exr_result_t r) const;
  // Writes what is left (the chunk offsets) and closes the file.
  void finish();

 private:
  std::string path_, message_;
  Mode mode_;
  exr_context_t ctx_ = nullptr;
};

}  // namespace kiln
