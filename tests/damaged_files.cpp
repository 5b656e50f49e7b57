#include "tests/damaged_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "render/core/error.h"

namespace kiln::test {

void expectRefused(const FileReader& read, const std::string& dir, const std::string& name,
                   const std::string& content, const std::string& says) {
  const std::string path = (std::filesystem::path(dir) / name).string();
  std::ofstream(path, std::ios::binary) << content;
  try {
    read(path);
    ADD_FAILURE() << name << " was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(says), std::string::npos) << m;
  }
}

void expectDamageRefused(const FileReader& read, const std::string& dir, const std::string& stem,
                         const std::string& ext, const std::string& bytes,
                         const std::string& notOurs) {
  ASSERT_GT(bytes.size(), 16u);
  auto named = [&](const char* kind) { return stem + "-" + kind + "." + ext; };
  expectRefused(read, dir, named("half"), bytes.substr(0, bytes.size() / 2), "truncated");
  expectRefused(read, dir, named("empty"), "", notOurs);
  expectRefused(read, dir, named("foreign"), "NOTAKILN" + bytes.substr(8), notOurs);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  expectRefused(read, dir, named("flipped"), flipped, "checksum");
  std::string version = bytes;
  version[8] = 9;
  expectRefused(read, dir, named("version"), version, "version 9");
}

}  // namespace kiln::test
