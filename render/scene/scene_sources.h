// The files a scene is made of: its XML and every file a plugin names with a
// `filename` string (meshes, environment maps, textures), each with a hash of
// its bytes. A cache, checkpoint or film made from a scene records them, so
// one made from other content is refused with the name of what changed
// rather than reused without a word.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace kiln {

struct SourceFile {
  std::string name;   // as the scene names it (the XML: its file name)
  uint64_t hash = 0;  // FNV-1a of the bytes; 0 when the file cannot be read
};

// The scene at `scenePath` (with `-D` defines applied, which may name the
// files) and every file it names. Throws kiln::Error for a scene that does not
// parse or cannot be read.
std::vector<SourceFile> sceneSources(const std::string& scenePath,
                                     const std::map<std::string, std::string>& defines);

// "name=hash;..." as an EXR attribute holds it, and back.
std::string sourcesManifest(const std::vector<SourceFile>& sources);
std::vector<SourceFile> parseManifest(const std::string& manifest);

// What differs between the sources something was made from and today's, for
// a message: "models/a.obj changed", "models/b.obj is new", ...; empty when
// they are the same.
std::string sourcesChanged(const std::vector<SourceFile>& was, const std::vector<SourceFile>& now);

// One hash of them all, for the binary formats' scene identity.
uint64_t sourcesHash(const std::vector<SourceFile>& sources);

}  // namespace kiln
