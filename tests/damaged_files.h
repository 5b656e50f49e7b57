// Checks that a reader of Kiln's checksummed files (checkpoints, cache
// files) refuses each kind of damage with an error naming the file.
#pragma once

#include <functional>
#include <string>

namespace kiln::test {

using FileReader = std::function<void(const std::string& path)>;

// Writes `content` to `dir`/`name` and expects read() to throw a
// kiln::Error whose message names the file and contains `says`.
void expectRefused(const FileReader& read, const std::string& dir, const std::string& name,
                   const std::string& content, const std::string& says);

// The damages every such file must refuse, from the good file's `bytes`:
// cut to half its length (truncated), empty, a foreign magic and a
// changed format version (byte 8; both `notOurs` and "version 9"), and a
// flipped byte (checksum). Files are named `stem`-KIND.`ext`.
void expectDamageRefused(const FileReader& read, const std::string& dir, const std::string& stem,
                         const std::string& ext, const std::string& bytes,
                         const std::string& notOurs);

}  // namespace kiln::test
