#include "render/io/exr_core_file.h"

#include "render/core/error.h"

namespace kiln {

namespace {
// The core library reports through a callback (by default, to stderr); the
// last message is kept for the Error thrown.
void keepMessage(exr_const_context_t ctxt, exr_result_t code, const char* message) {
  void* user = nullptr;
  if (exr_get_user_data(ctxt, &user) == EXR_ERR_SUCCESS && user)
    static_cast<ExrCoreFile*>(user)->keep(message ? message : exr_get_default_error_message(code));
}
}  // namespace

ExrCoreFile::ExrCoreFile(const std::string& path, Mode mode) : path_(path), mode_(mode) {
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = keepMessage;
  init.user_data = this;
  check(mode == Mode::Read ? exr_start_read(&ctx_, path.c_str(), &init)
                           : exr_start_write(&ctx_, path.c_str(), EXR_WRITE_FILE_DIRECTLY, &init));
}

ExrCoreFile::~ExrCoreFile() {
  if (ctx_) exr_finish(&ctx_);
}

void ExrCoreFile::keep(const char* message) {
  const std::lock_guard<std::mutex> lock(messageMutex_);
  message_ = message;
}

void ExrCoreFile::check(exr_result_t r) const {
  if (r == EXR_ERR_SUCCESS) return;
  std::string message;
  {
    const std::lock_guard<std::mutex> lock(messageMutex_);
    message = message_.empty() ? exr_get_default_error_message(r) : message_;
  }
  throw Error(
      path_, 0,
      std::string(mode_ == Mode::Read ? "cannot read the image: " : "cannot write the image: ") +
          message);
}

void ExrCoreFile::finish() {
  const exr_result_t r = exr_finish(&ctx_);
  ctx_ = nullptr;
  check(r);
}

}  // namespace kiln
