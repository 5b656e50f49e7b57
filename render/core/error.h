// One exception type for every user-facing failure, carrying the place it came
// from so the CLI can print `kiln: error: FILE:LINE: message`.
#pragma once

#include <stdexcept>
#include <string>

namespace kiln {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  Error(const std::string& file, int line, const std::string& message)
      : std::runtime_error(where(file, line) + message) {}

  static std::string where(const std::string& file, int line) {
    if (file.empty()) return "";
    if (line <= 0) return file + ": ";
    return file + ":" + std::to_string(line) + ": ";
  }
};

}  // namespace kiln
