// An OpenEXR core-library context (openexr.h) for one file, whose failures
// become kiln::Error naming the file and OpenEXR's message.
#pragma once

#include <OpenEXR/openexr.h>

#include <mutex>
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
  // Throws kiln::Error unless `r` is success. Safe from several threads
  // reading one file's blocks at once.
  void check(exr_result_t r) const;
  // The core library's message for the last failure (its error callback).
  void keep(const char* message);
  // Writes what is left (the chunk offsets) and closes the file.
  void finish();

 private:
  std::string path_, message_;
  mutable std::mutex messageMutex_;
  Mode mode_;
  exr_context_t ctx_ = nullptr;
};

}  // namespace kiln
