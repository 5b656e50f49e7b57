// Reads the subset of Mitsuba 3's scene XML that real scenes use into a tree of
// plugin nodes with typed properties, <include>d files merged in where they
// are included and every "filename" resolved on the <path> search path.
// Every property remembers its line and whether a plugin read it, so unread
// parameters can be reported by name.
#pragma once

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "render/core/math.h"
#include "render/core/transform.h"

namespace kiln {

struct Property {
  enum class Kind { Float, Integer, Boolean, String, RGB, Point, Vector, Transform };
  std::string name;
  Kind kind = Kind::Float;
  double number = 0;  // Float, Integer
  bool boolean = false;
  std::string text;  // String
  // For a string named "filename": the file it names, found on the scene's
  // search path when it was read ("" when found nowhere), and that path.
  std::string resolved, searched;
  // An RGB that came from a <spectrum>: `vec` is what surfaces read
  // (reflectances, tints, indices: a uniform v in every channel, a
  // wavelength list under D65), `emission` what an emitter reads, each as
  // Mitsuba's RGB variants convert them (render/core/spectrum.h).
  bool fromSpectrum = false;
  Vec3 emission;
  Vec3 vec;  // RGB, Point, Vector
  Transform transform;
  int line = 0;
  mutable bool used = false;
};

const char* kindName(Property::Kind k);

class PluginNode {
 public:
  std::string tag;   // "shape", "bsdf", "emitter", "sensor", ...
  std::string type;  // the plugin's type attribute
  std::string id;
  std::string name;  // the name attribute of a nested plugin (may be empty)
  std::string file;
  int line = 0;
  std::vector<Property> props;
  std::vector<std::shared_ptr<PluginNode>> children;

  // Typed accessors mark the property as read. A property present with another
  // kind is an error naming its line; a missing one yields the default.
  double getFloat(const std::string& n, double def) const;
  double getFloat(const std::string& n) const;  // required
  int getInt(const std::string& n, int def) const;
  bool getBool(const std::string& n, bool def) const;
  std::string getString(const std::string& n, const std::string& def) const;
  Color getRGB(const std::string& n, const Color& def) const;
  // An emitter's radiance: as getRGB, except that a uniform <spectrum> v is
  // v times the sRGB of CIE XYZ (1, 1, 1), which is what Mitsuba's RGB
  // variants use so that they match its spectral ones (sRGB's white is D65,
  // not the equal-energy spectrum).
  Color getRadiance(const std::string& n, const Color& def) const;
  Vec3 getPoint(const std::string& n, const Vec3& def) const;
  Vec3 getVector(const std::string& n, const Vec3& def) const;
  Transform getTransform(const std::string& n) const;  // identity when absent
  // The file named by the required string property `n` (a mesh, an image),
  // found on the scene's search path: the directories of <path> elements,
  // latest first, then the including XML's and the scene's directories.
  // A node not made by the parser (no search path recorded) looks in
  // `fallbackDir`. Fails naming the file, what it is for and every
  // directory searched.
  std::string filePath(const std::string& n, const std::string& what,
                       const std::string& fallbackDir) const;
  bool has(const std::string& n) const;

  // Marks a property read without using it; returns it (or nullptr).
  const Property* find(const std::string& n) const;

  std::vector<std::shared_ptr<PluginNode>> childrenWithTag(const std::string& t) const;

  // Throws when any property of this node was never read. Call after the
  // plugin has been built from the node.
  void checkAllRead() const;

  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail(const Property& p, const std::string& message) const;
  std::string describe() const;  // e.g. "shape type=\"obj\""

  // Every parameter name the plugin asked for, given or not, in order.
  const std::vector<std::string>& askedNames() const { return asked_; }

 private:
  const Property& require(const std::string& n, Property::Kind k) const;
  void noteAsked(const std::string& n) const;
  mutable std::vector<std::string> asked_;
};

struct SceneDescription {
  std::string file;  // path of the XML, as given
  std::string directory;
  // Every file <include>d, as written in its element and as found.
  std::vector<std::pair<std::string, std::string>> includes;
  std::shared_ptr<PluginNode> root;               // tag "scene"
  std::map<std::string, std::string> parameters;  // after defaults and -D
  // Every id some <ref> names: a top-level object so named is a declaration
  // of the objects that refer to it (Mitsuba's cbox declares its area light
  // at the top level for the shape that refers to it).
  std::set<std::string> referenced;
};

// Parses FILE; `overrides` are `-D name=value` pairs and win over <default>.
// Throws kiln::Error naming the file and line on any malformed input.
SceneDescription parseSceneFile(const std::string& file,
                                const std::map<std::string, std::string>& overrides);
SceneDescription parseSceneString(const std::string& xml, const std::string& nameForErrors,
                                  const std::string& directory,
                                  const std::map<std::string, std::string>& overrides);

}  // namespace kiln
