#include "render/scene/scene_sources.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "render/core/binary_io.h"
#include "render/core/error.h"
#include "render/scene/scene_xml.h"

namespace kiln {

namespace {

// 0 for a file that cannot be read: the scene's own load reports it.
uint64_t hashOfFile(const std::filesystem::path& path) {
  try {
    return fnv1a(readBinaryFile(path.string(), "file"));
  } catch (const Error&) {
    return 0;
  }
}

// Adds the file `path`, named `name` as the scene writes it, once.
void addSource(const std::string& name, const std::filesystem::path& path,
               std::vector<SourceFile>& out) {
  for (const SourceFile& f : out)
    if (f.name == name) return;
  out.push_back({name, hashOfFile(path)});
}

void collect(const PluginNode& node, const std::string& directory, std::vector<SourceFile>& out) {
  for (const Property& p : node.props)
    if (p.name == "filename" && p.kind == Property::Kind::String) {
      std::filesystem::path path = p.resolved.empty() ? p.text : p.resolved;
      if (path.is_relative()) path = std::filesystem::path(directory) / path;
      addSource(p.text, path, out);
    }
  for (const auto& c : node.children) collect(*c, directory, out);
}

std::string hex(uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

}  // namespace

std::vector<SourceFile> sceneSources(const std::string& scenePath,
                                     const std::map<std::string, std::string>& defines) {
  std::vector<SourceFile> out;
  out.push_back({std::filesystem::path(scenePath).filename().string(),
                 fnv1a(readBinaryFile(scenePath, "scene file"))});
  const SceneDescription d = parseSceneFile(scenePath, defines);
  for (const auto& [written, found] : d.includes) addSource(written, found, out);
  collect(*d.root, d.directory, out);
  return out;
}

std::string sourcesManifest(const std::vector<SourceFile>& sources) {
  std::string m;
  for (const SourceFile& f : sources) m += (m.empty() ? "" : ";") + f.name + "=" + hex(f.hash);
  return m;
}

std::vector<SourceFile> parseManifest(const std::string& manifest) {
  std::vector<SourceFile> out;
  std::stringstream s(manifest);
  for (std::string item; std::getline(s, item, ';');) {
    const size_t eq = item.rfind('=');
    if (eq == std::string::npos) continue;
    out.push_back({item.substr(0, eq), std::strtoull(item.c_str() + eq + 1, nullptr, 16)});
  }
  return out;
}

std::string sourcesChanged(const std::vector<SourceFile>& was, const std::vector<SourceFile>& now) {
  std::vector<std::string> what;
  for (const SourceFile& n : now) {
    const SourceFile* w = nullptr;
    for (const SourceFile& f : was)
      if (f.name == n.name) w = &f;
    if (!w)
      what.push_back(n.name + " is new");
    else if (w->hash != n.hash)
      what.push_back(n.name + " changed");
  }
  for (const SourceFile& w : was) {
    bool kept = false;
    for (const SourceFile& n : now) kept = kept || n.name == w.name;
    if (!kept) what.push_back(w.name + " is no longer read");
  }
  std::string m;
  for (const std::string& s : what) m += (m.empty() ? "" : ", ") + s;
  return m;
}

uint64_t sourcesHash(const std::vector<SourceFile>& sources) {
  return fnv1a(sourcesManifest(sources));
}

}  // namespace kiln
