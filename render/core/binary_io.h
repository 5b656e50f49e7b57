// Little-endian binary files with a trailing checksum: the checkpoint and the
// irradiance cache file write and read their fields through these.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "render/core/error.h"

namespace kiln {

// FNV-1a, 64 bits: the trailing checksum that refuses a damaged file.
inline uint64_t fnv1a(const std::string& bytes, uint64_t h = 0xcbf29ce484222325ULL) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

class BinaryWriter {
 public:
  template <class T>
  void put(const T& v) {
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void putString(const std::string& s) {
    put(uint32_t(s.size()));
    buf_.append(s);
  }
  std::string& bytes() { return buf_; }
  void reserve(size_t n) { buf_.reserve(n); }

 private:
  std::string buf_;
};

// Reads fields in order; running out of bytes throws kiln::Error naming the
// file and calling it a truncated `kind` ("checkpoint", "cache file").
class BinaryReader {
 public:
  BinaryReader(const std::string& bytes, const std::string& path, const std::string& kind)
      : b_(bytes), path_(path), kind_(kind) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // `limit`: the longest string a sound file holds (a larger length means damage).
  std::string getString(uint32_t limit = 1 << 16) {
    const uint32_t n = get<uint32_t>();
    if (n > limit)
      throw Error(
          path_, 0,
          "holds a string of " + std::to_string(n) + " bytes; the " + kind_ + " is damaged");
    need(n);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  size_t remaining() const { return b_.size() - pos_; }
  // Skips the magic and reads the version every such file starts with; any
  // version but `expected` is an error (`fix`, when given, says what to do).
  void expectVersion(uint32_t expected, const std::string& what, const std::string& fix = "") {
    get<uint64_t>();  // the magic, checked by readChecksummedFile
    const uint32_t version = get<uint32_t>();
    if (version != expected)
      throw Error(path_, 0,
                  "is a version " + std::to_string(version) + " " + what +
                      "; this kiln reads version " + std::to_string(expected) +
                      (fix.empty() ? "" : "; " + fix));
  }

 private:
  void need(size_t n) const {
    if (b_.size() - pos_ < n) throw Error(path_, 0, "ends early; the " + kind_ + " is truncated");
  }
  const std::string& b_;
  const std::string& path_;
  std::string kind_;
  size_t pos_ = 0;
};

// The whole file; throws kiln::Error naming it when it cannot be opened
// ("cannot open the <kind>").
inline std::string readBinaryFile(const std::string& path, const std::string& kind) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path, 0, "cannot open the " + kind + "; check the path");
  const std::streamoff size = in.tellg();
  std::string bytes(size > 0 ? size_t(size) : 0, '\0');
  in.seekg(0);
  if (!in.read(bytes.data(), std::streamsize(bytes.size())))
    throw Error(path, 0, "cannot read the " + kind);
  return bytes;
}

// A file that starts with an 8-byte magic and ends with the FNV-1a checksum of
// every byte before it (the checkpoint, the irradiance cache file).
struct ChecksummedFile {
  std::string body;  // everything but the checksum, the magic included
  uint64_t checksum = 0;
  bool intact() const { return fnv1a(body) == checksum; }
};
// Throws, naming the file, when it cannot be opened, lacks `magic` (`notOurs`
// says what it is not) or is too short to hold the checksum. The caller checks
// intact() after its own size checks, so that a truncated file is called
// truncated rather than damaged.
inline ChecksummedFile readChecksummedFile(const std::string& path, const char (&magic)[8],
                                           const std::string& kind, const std::string& notOurs) {
  std::string bytes = readBinaryFile(path, kind);
  if (bytes.size() < sizeof(magic) || std::memcmp(bytes.data(), magic, sizeof(magic)) != 0)
    throw Error(path, 0, notOurs);
  if (bytes.size() < sizeof(magic) + 8)
    throw Error(path, 0, "ends early; the " + kind + " is truncated");
  ChecksummedFile f;
  std::memcpy(&f.checksum, bytes.data() + bytes.size() - 8, 8);
  f.body = std::move(bytes);
  f.body.resize(f.body.size() - 8);
  return f;
}

}  // namespace kiln
