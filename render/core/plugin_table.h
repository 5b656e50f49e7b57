// One table per kind of plugin (integrators, samplers, BSDFs, filters, ...):
// each row names a plugin, says what it is, lists its parameters and makes
// it. Adding a plugin is its file plus one row; the loader, the CLI's help
// texts and `kiln list` all read the table, so a name is written once.
// Unknown names are an error that lists the known ones and the nearest.
#pragma once

#include <string>
#include <vector>

#include "render/core/error.h"

namespace kiln {

// A parameter as `kiln list` documents it.
struct ParameterSpec {
  std::string name;
  std::string type;  // "float", "integer", "string", "rgb or texture", ...
  std::string defaultValue;
  std::string range;  // e.g. "[0, 1]", "> 0", or empty
  std::string description;
};

// What `kiln list` prints of any kind of plugin.
struct PluginDoc {
  std::string name, summary;
  std::vector<ParameterSpec> parameters;
};

// "a, b, c": the known names a help text or an error lists.
std::string joinNames(const std::vector<std::string>& names);

// The known name closest to `name` by edit distance, or "" when none is
// close enough to be a likely typo (more than a third of its letters off).
std::string nearestName(const std::string& name, const std::vector<std::string>& known);
// `; did you mean "x"?` for the nearest known name, or "".
std::string didYouMean(const std::string& name, const std::vector<std::string>& known);

// `unknown <kind> "name"; did you mean "x"? Kiln has a, b, c`.
std::string unknownNameMessage(const std::string& kind, const std::string& name,
                               const std::vector<std::string>& known);

// `base` followed by `more`: parameters a kind's plugins share, then a
// plugin's own.
inline std::vector<ParameterSpec> withParameters(std::vector<ParameterSpec> base,
                                                 const std::vector<ParameterSpec>& more) {
  base.insert(base.end(), more.begin(), more.end());
  return base;
}

template <class Factory>
struct PluginEntry {
  PluginDoc doc;
  Factory create;
};

template <class Factory>
class PluginTable {
 public:
  using Entry = PluginEntry<Factory>;
  PluginTable(std::string kind, std::vector<Entry> entries)
      : kind_(std::move(kind)), entries_(std::move(entries)) {}

  const std::string& kind() const { return kind_; }
  const std::vector<Entry>& entries() const { return entries_; }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const Entry& e : entries_) out.push_back(e.doc.name);
    return out;
  }
  std::vector<PluginDoc> docs() const {
    std::vector<PluginDoc> out;
    for (const Entry& e : entries_) out.push_back(e.doc);
    return out;
  }
  const Entry* lookup(const std::string& name) const {
    for (const Entry& e : entries_)
      if (e.doc.name == name) return &e;
    return nullptr;
  }
  // Throws kiln::Error (at `file`:`line` when given) for an unknown name.
  const Entry& find(const std::string& name, const std::string& file = "", int line = 0) const {
    if (const Entry* e = lookup(name)) return *e;
    throw Error(file, line, unknownNameMessage(kind_, name, names()));
  }

 private:
  std::string kind_;
  std::vector<Entry> entries_;
};

}  // namespace kiln
