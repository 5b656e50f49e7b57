#include "render/scene/scene_xml.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <pugixml.hpp>

#include "render/core/error.h"
#include "render/core/plugin_table.h"
#include "render/core/spectrum.h"

namespace kiln {

const char* kindName(Property::Kind k) {
  switch (k) {
    case Property::Kind::Float:
      return "float";
    case Property::Kind::Integer:
      return "integer";
    case Property::Kind::Boolean:
      return "boolean";
    case Property::Kind::String:
      return "string";
    case Property::Kind::RGB:
      return "rgb";
    case Property::Kind::Point:
      return "point";
    case Property::Kind::Vector:
      return "vector";
    case Property::Kind::Transform:
      return "transform";
  }
  return "?";
}

// ---------------------------------------------------------------- PluginNode

std::string PluginNode::describe() const {
  std::string s = "<" + tag;
  if (!type.empty()) s += " type=\"" + type + "\"";
  if (!id.empty()) s += " id=\"" + id + "\"";
  return s + ">";
}

void PluginNode::fail(const std::string& message) const {
  throw Error(file, line, describe() + ": " + message);
}

void PluginNode::fail(const Property& p, const std::string& message) const {
  throw Error(file, p.line, describe() + " parameter \"" + p.name + "\": " + message);
}

void PluginNode::noteAsked(const std::string& n) const {
  for (const std::string& a : asked_)
    if (a == n) return;
  asked_.push_back(n);
}

const Property* PluginNode::find(const std::string& n) const {
  noteAsked(n);
  for (const Property& p : props)
    if (p.name == n) {
      p.used = true;
      return &p;
    }
  return nullptr;
}

bool PluginNode::has(const std::string& n) const {
  noteAsked(n);
  for (const Property& p : props)
    if (p.name == n) return true;
  return false;
}

const Property& PluginNode::require(const std::string& n, Property::Kind k) const {
  const Property* p = find(n);
  if (!p) fail("missing required parameter \"" + n + "\" (a " + kindName(k) + ")");
  if (p->kind != k)
    fail(*p, std::string("expected a <") + kindName(k) + ">, found a <" + kindName(p->kind) + ">");
  return *p;
}

double PluginNode::getFloat(const std::string& n) const {
  const Property* p = find(n);
  if (!p) fail("missing required parameter \"" + n + "\" (a float)");
  if (p->kind == Property::Kind::Integer) return p->number;  // Mitsuba widens integers
  return require(n, Property::Kind::Float).number;
}

double PluginNode::getFloat(const std::string& n, double def) const {
  if (!has(n)) return def;
  return getFloat(n);
}

int PluginNode::getInt(const std::string& n, int def) const {
  if (!has(n)) return def;
  return int(require(n, Property::Kind::Integer).number);
}

bool PluginNode::getBool(const std::string& n, bool def) const {
  if (!has(n)) return def;
  return require(n, Property::Kind::Boolean).boolean;
}

std::string PluginNode::getString(const std::string& n, const std::string& def) const {
  if (!has(n)) return def;
  return require(n, Property::Kind::String).text;
}

Color PluginNode::getRGB(const std::string& n, const Color& def) const {
  if (!has(n)) return def;
  const Property* p = find(n);
  if (p->kind == Property::Kind::Float) return Color(float(p->number));
  return require(n, Property::Kind::RGB).vec;
}

Color PluginNode::getRadiance(const std::string& n, const Color& def) const {
  const Color c = getRGB(n, def);
  const Property* p = find(n);
  return p && p->fromSpectrum ? p->emission : c;
}

Vec3 PluginNode::getPoint(const std::string& n, const Vec3& def) const {
  if (!has(n)) return def;
  return require(n, Property::Kind::Point).vec;
}

Vec3 PluginNode::getVector(const std::string& n, const Vec3& def) const {
  if (!has(n)) return def;
  return require(n, Property::Kind::Vector).vec;
}

Transform PluginNode::getTransform(const std::string& n) const {
  if (!has(n)) return Transform();
  return require(n, Property::Kind::Transform).transform;
}

std::string PluginNode::filePath(const std::string& n, const std::string& what,
                                 const std::string& fallbackDir) const {
  namespace fs = std::filesystem;
  const Property* p = find(n);
  if (!p) fail(what + " needs <string name=\"" + n + "\" value=\"...\"/>");
  if (p->kind != Property::Kind::String) fail(*p, "must be a <string>");
  if (p->resolved.empty() && p->searched.empty()) {
    fs::path path = p->text;
    if (path.is_relative()) path = fs::path(fallbackDir) / path;
    std::error_code ec;
    if (fs::exists(path, ec)) return path.string();
    fail(*p, what + " " + p->text + " not found (searched " + fallbackDir + ")");
  }
  if (p->resolved.empty())
    fail(*p, what + " " + p->text + " not found (searched " + p->searched + ")");
  return p->resolved;
}

std::vector<std::shared_ptr<PluginNode>> PluginNode::childrenWithTag(const std::string& t) const {
  std::vector<std::shared_ptr<PluginNode>> r;
  for (auto& c : children)
    if (c->tag == t) r.push_back(c);
  return r;
}

void PluginNode::checkAllRead() const {
  for (const Property& p : props)
    if (!p.used) {
      std::vector<std::string> unset;  // names the plugin asked for and was not given
      for (const std::string& a : asked_)
        if (std::none_of(props.begin(), props.end(),
                         [&](const Property& q) { return q.name == a; }))
          unset.push_back(a);
      fail(p, "this parameter is not supported by Kiln's \"" + type + "\"" +
                  didYouMean(p.name, unset) +
                  " (remove it; `kiln list` shows every plugin's parameters)");
    }
}

// ---------------------------------------------------------------- parser

namespace {

// What the scene's files share: parameters, ids, the search path and the
// files included so far.
struct ParseState {
  std::map<std::string, std::string> params;
  std::map<std::string, std::string> overrides;
  std::set<std::string> usedParams;
  std::map<std::string, std::shared_ptr<PluginNode>> ids;
  // Every <ref>: the slot it fills in its owner (empty while its object is
  // not yet defined: Mitsuba resolves refs once the whole scene is read),
  // the parameter name it gives the object there, and where it was written.
  struct RefSlot {
    PluginNode* owner;
    size_t index;
    std::string id, name, file;
    int line;
  };
  std::vector<RefSlot> refs;
  std::vector<std::string> searchPath;  // highest priority first
  std::vector<std::string> includeChain;
  std::vector<std::pair<std::string, std::string>> includes;
};

// Includes deeper than this are a cycle or a mistake.
constexpr size_t kMaxIncludeDepth = 16;

struct Parser {
  ParseState& st;
  std::string file;
  std::string directory;
  std::string buffer;
  std::vector<size_t> lineStarts;
  std::map<std::string, std::string>& params = st.params;
  std::map<std::string, std::string>& overrides = st.overrides;
  std::set<std::string>& usedParams = st.usedParams;
  std::map<std::string, std::shared_ptr<PluginNode>>& ids = st.ids;

  explicit Parser(ParseState& state) : st(state) {}

  // `name` on the search path: the first directory holding it, or "".
  std::string resolve(const std::string& name) const {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::path(name).is_absolute()) return fs::exists(name, ec) ? name : "";
    for (const std::string& dir : st.searchPath) {
      const fs::path p = fs::path(dir) / name;
      if (fs::exists(p, ec)) return p.lexically_normal().string();
    }
    return "";
  }
  std::string searched() const {
    std::string s;
    std::set<std::string> listed;
    for (const std::string& dir : st.searchPath)
      if (listed.insert(dir).second) s += (s.empty() ? "" : ", ") + dir;
    return s;
  }

  // <spectrum name="n" value="v"> (uniform) or value="l1:v1, l2:v2, ...":
  // converted to RGB as Mitsuba's RGB variants convert them, for surfaces
  // and for emitters (Property::fromSpectrum). A surface spectrum whose
  // values all lie in [0, 1] is a reflectance, its RGB clamped to [0, 1] as
  // Mitsuba clamps bounded spectra; others (indices, radiance) only at 0.
  Property spectrum(const pugi::xml_node& c) {
    checkAttributes(c, {"name", "value", "filename"});
    Property p;
    p.line = lineOf(c);
    p.name = attr(c, "name");
    if (c.attribute("filename"))
      fail(c,
           "<spectrum filename=...> is not supported; give the values inline as "
           "value=\"400:0.1, 500:0.2, ...\" (nm:value) or an <rgb>");
    std::string v = attr(c, "value");
    p.kind = Property::Kind::RGB;
    p.fromSpectrum = true;
    if (v.find(':') == std::string::npos) {
      const auto values = numbers(c, v);
      if (values.size() != 1)
        fail(c, "a <spectrum> value is one number or a list of wavelength:value pairs");
      p.vec = Vec3(float(values[0]));
      p.emission = xyzToLinearSRGB(p.vec);  // the equal-energy spectrum in sRGB
      return p;
    }
    std::vector<double> wl, val;
    for (char& ch : v)
      if (ch == ',') ch = ' ';
    std::istringstream in(v);
    std::string pair;
    while (in >> pair) {
      // "600:" followed by " 0.3" is one pair written with a space.
      if (pair.back() == ':') {
        std::string rest;
        if (in >> rest) pair += rest;
      }
      const size_t colon = pair.find(':');
      if (colon == std::string::npos || colon == 0 || colon + 1 == pair.size())
        fail(c, "\"" + pair + "\" is not a wavelength:value pair");
      wl.push_back(number(c, pair.substr(0, colon)));
      val.push_back(number(c, pair.substr(colon + 1)));
      if (wl.size() >= 2 && !(wl.back() > wl[wl.size() - 2]))
        fail(c, "the wavelengths must increase (" + pair + " follows " +
                    std::to_string(wl[wl.size() - 2]) + " nm)");
      if (val.back() < 0) fail(c, "a spectrum's values must not be negative (" + pair + ")");
    }
    if (wl.size() < 2) fail(c, "a wavelength:value spectrum needs at least two pairs");
    if (wl.front() > 830 || wl.back() < 360)
      fail(c, "the spectrum lies outside 360-830 nm, where the CIE observer sees nothing");
    bool bounded = true;
    for (double x : val) bounded &= x <= 1;
    const Color surface = spectrumToRGB(wl, val, SpectrumUse::Surface);
    const Color emitted = spectrumToRGB(wl, val, SpectrumUse::Emission);
    for (int k = 0; k < 3; ++k) {
      p.vec[k] = std::max(0.0f, bounded ? std::min(1.0f, surface[k]) : surface[k]);
      p.emission[k] = std::max(0.0f, emitted[k]);
    }
    return p;
  }

  // <path value="DIR">: DIR (relative to this XML's folder) goes first on the
  // search path, as Mitsuba's file resolver prepends it.
  void addSearchPath(const pugi::xml_node& c) {
    namespace fs = std::filesystem;
    checkAttributes(c, {"value"});
    fs::path dir = attr(c, "value");
    if (dir.is_relative()) dir = fs::path(directory) / dir;
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      fail(c, "<path>: folder " + dir.string() + " not found (relative paths start at " +
                  directory + ")");
    st.searchPath.insert(st.searchPath.begin(), dir.lexically_normal().string());
  }

  // <include filename="FILE">: FILE's <scene> children, read as if written
  // here. FILE is looked for beside this XML first, then on the search path.
  void include(const pugi::xml_node& c, PluginNode& owner) {
    namespace fs = std::filesystem;
    checkAttributes(c, {"filename", "name"});
    const std::string name = attr(c, "filename");
    const std::vector<std::string> outer = st.searchPath;
    st.searchPath.insert(st.searchPath.begin(), directory);
    const std::string found = resolve(name);
    if (found.empty())
      fail(c, "included file " + name + " not found (searched " + searched() + ")");
    if (st.includeChain.size() >= kMaxIncludeDepth) {
      std::string chain;
      for (const std::string& f : st.includeChain) chain += " -> " + f;
      fail(c, "includes nest deeper than " + std::to_string(kMaxIncludeDepth) +
                  " files (does a file include itself?):" + chain);
    }
    std::ifstream in(found, std::ios::binary);
    if (!in) fail(c, "cannot open the included file " + found);
    std::stringstream ss;
    ss << in.rdbuf();
    st.includes.push_back({name, found});
    st.includeChain.push_back(found);
    Parser sub(st);
    sub.file = found;
    sub.directory = fs::path(found).parent_path().string();
    if (sub.directory.empty()) sub.directory = ".";
    // The included file's own folder is searched first while it is read;
    // its <path>s, like Mitsuba's, end with it.
    st.searchPath = outer;
    st.searchPath.insert(st.searchPath.begin(), sub.directory);
    sub.includeInto(ss.str(), owner);
    st.searchPath = outer;
    st.includeChain.pop_back();
  }

  int lineOf(const pugi::xml_node& n) const {
    const ptrdiff_t off = n.offset_debug();
    if (off < 0) return 0;
    auto it = std::upper_bound(lineStarts.begin(), lineStarts.end(), size_t(off));
    return int(it - lineStarts.begin());
  }

  [[noreturn]] void fail(const pugi::xml_node& n, const std::string& msg) const {
    throw Error(file, lineOf(n), msg);
  }

  // Replaces every $name in an attribute value by its parameter value.
  std::string substitute(const pugi::xml_node& n, const std::string& v) {
    std::string out;
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i] != '$') {
        out += v[i];
        continue;
      }
      size_t j = i + 1;
      while (j < v.size() && (std::isalnum(static_cast<unsigned char>(v[j])) || v[j] == '_')) ++j;
      const std::string key = v.substr(i + 1, j - i - 1);
      if (key.empty()) fail(n, "a lone '$' in \"" + v + "\"; write a parameter name after it");
      auto it = params.find(key);
      if (it == params.end())
        fail(n, "parameter $" + key + " has no value: add <default name=\"" + key +
                    "\" value=\"...\"/> to the scene or pass -D " + key + "=VALUE");
      usedParams.insert(key);
      out += it->second;
      i = j - 1;
    }
    return out;
  }

  std::string attr(const pugi::xml_node& n, const char* name, bool required = true) {
    pugi::xml_attribute a = n.attribute(name);
    if (!a) {
      if (required) fail(n, std::string("<") + n.name() + "> needs a \"" + name + "\" attribute");
      return "";
    }
    return substitute(n, a.value());
  }

  void checkAttributes(const pugi::xml_node& n, std::initializer_list<const char*> allowed) {
    for (pugi::xml_attribute a : n.attributes()) {
      bool ok = false;
      for (const char* s : allowed) ok = ok || std::strcmp(s, a.name()) == 0;
      if (!ok)
        fail(n,
             std::string("<") + n.name() + "> has an unsupported attribute \"" + a.name() + "\"");
    }
  }

  double number(const pugi::xml_node& n, const std::string& s) {
    const char* b = s.data();
    const char* e = b + s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(*b))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(e[-1]))) --e;
    if (b < e && *b == '+') ++b;
    double v = 0;
    auto [ptr, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || ptr != e || b == e) fail(n, "\"" + s + "\" is not a number");
    if (!std::isfinite(v)) fail(n, "\"" + s + "\" is not a finite number");
    return v;
  }

  std::vector<double> numbers(const pugi::xml_node& n, const std::string& s) {
    std::vector<double> r;
    std::string cur;
    for (char c : s + " ") {
      if (c == ',' || std::isspace(static_cast<unsigned char>(c))) {
        if (!cur.empty()) r.push_back(number(n, cur));
        cur.clear();
      } else {
        cur += c;
      }
    }
    return r;
  }

  Vec3 vec3(const pugi::xml_node& n, const std::string& s, bool allowScalar) {
    auto v = numbers(n, s);
    if (allowScalar && v.size() == 1) return Vec3(float(v[0]));
    if (v.size() != 3)
      fail(n, "\"" + s + "\" must hold 3 numbers" + (allowScalar ? " (or 1)" : ""));
    return Vec3(float(v[0]), float(v[1]), float(v[2]));
  }

  // value="x y z" or x=, y=, z= attributes (missing ones default to `def`).
  Vec3 xyz(const pugi::xml_node& n, double def) {
    if (n.attribute("value")) return vec3(n, attr(n, "value"), false);
    Vec3 r{float(def)};
    if (n.attribute("x")) r.x = float(number(n, attr(n, "x")));
    if (n.attribute("y")) r.y = float(number(n, attr(n, "y")));
    if (n.attribute("z")) r.z = float(number(n, attr(n, "z")));
    return r;
  }

  Transform transform(const pugi::xml_node& tn) {
    Transform t;
    for (pugi::xml_node c : tn.children()) {
      if (c.type() != pugi::node_element) continue;
      const std::string tag = c.name();
      Transform step;
      if (tag == "matrix") {
        checkAttributes(c, {"value"});
        auto v = numbers(c, attr(c, "value"));
        std::array<double, 16> m{};
        if (v.size() == 16) {
          std::copy(v.begin(), v.end(), m.begin());
        } else if (v.size() == 9) {
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) m[i * 4 + j] = v[i * 3 + j];
          m[15] = 1;
        } else {
          fail(c, "<matrix> needs 16 (or 9) numbers, found " + std::to_string(v.size()));
        }
        auto r = Transform::fromMatrix(m);
        if (!r) fail(c, "<matrix> is singular or not finite; give an invertible matrix");
        step = *r;
      } else if (tag == "translate") {
        checkAttributes(c, {"value", "x", "y", "z"});
        Vec3 v = xyz(c, 0);
        step = Transform::translate(v.x, v.y, v.z);
      } else if (tag == "scale") {
        checkAttributes(c, {"value", "x", "y", "z"});
        Vec3 v;
        if (c.attribute("value"))
          v = vec3(c, attr(c, "value"), true);
        else
          v = xyz(c, 1);
        if (v.x == 0 || v.y == 0 || v.z == 0)
          fail(c, "<scale> by zero makes the transform singular");
        step = Transform::scale(v.x, v.y, v.z);
      } else if (tag == "rotate") {
        checkAttributes(c, {"value", "x", "y", "z", "angle"});
        Vec3 axis = xyz(c, 0);
        if (lengthSquared(axis) == 0) fail(c, "<rotate> needs a non-zero axis (x, y, z or value)");
        step = Transform::rotate(axis, number(c, attr(c, "angle")));
      } else if (tag == "lookat") {
        checkAttributes(c, {"origin", "target", "up"});
        Vec3 o = vec3(c, attr(c, "origin"), false);
        Vec3 tg = vec3(c, attr(c, "target"), false);
        Vec3 up = c.attribute("up") ? vec3(c, attr(c, "up"), false) : Vec3(0, 1, 0);
        auto r = Transform::lookAt(o, tg, up);
        if (!r)
          fail(c, "<lookat> is degenerate: origin equals target or up is parallel to the view");
        step = *r;
      } else {
        fail(c, "<" + tag +
                    "> is not a transform operation (use matrix, translate, rotate, "
                    "scale or lookat)");
      }
      t = step * t;
    }
    return t;
  }

  bool isPluginTag(const std::string& t) const {
    static const std::set<std::string> tags = {"integrator", "sensor", "film",  "sampler",
                                               "rfilter",    "shape",  "bsdf",  "emitter",
                                               "texture",    "medium", "phase", "volume"};
    return tags.count(t) > 0;
  }

  std::shared_ptr<PluginNode> plugin(const pugi::xml_node& n) {
    auto node = std::make_shared<PluginNode>();
    node->tag = n.name();
    node->file = file;
    node->line = lineOf(n);
    checkAttributes(n, {"type", "id", "name"});
    node->type = attr(n, "type");
    node->id = attr(n, "id", false);
    node->name = attr(n, "name", false);
    body(n, *node);
    if (!node->id.empty()) {
      if (ids.count(node->id)) fail(n, "id \"" + node->id + "\" is defined twice");
      ids[node->id] = node;
    }
    return node;
  }

  void addProperty(PluginNode& owner, const pugi::xml_node& c, Property p) {
    for (const Property& q : owner.props)
      if (q.name == p.name)
        fail(c, "parameter \"" + p.name + "\" is given twice (first on line " +
                    std::to_string(q.line) + ")");
    owner.props.push_back(std::move(p));
  }

  void body(const pugi::xml_node& n, PluginNode& owner) {
    for (pugi::xml_node c : n.children()) {
      if (c.type() == pugi::node_comment || c.type() == pugi::node_declaration) continue;
      if (c.type() == pugi::node_pcdata || c.type() == pugi::node_cdata) {
        std::string text = c.value();
        bool blank = true;
        for (char ch : text) blank = blank && std::isspace(static_cast<unsigned char>(ch));
        if (!blank) fail(c, "unexpected text inside <" + std::string(n.name()) + ">");
        continue;
      }
      if (c.type() != pugi::node_element) continue;
      const std::string tag = c.name();
      Property p;
      p.line = lineOf(c);
      if (tag == "default") {
        if (owner.tag != "scene") fail(c, "<default> is only allowed directly inside <scene>");
        continue;  // handled before the body is read
      }
      if (isPluginTag(tag)) {
        owner.children.push_back(plugin(c));
        continue;
      }
      if (tag == "ref") {
        checkAttributes(c, {"id", "name"});
        const std::string id = attr(c, "id"), name = attr(c, "name", false);
        auto it = ids.find(id);
        st.refs.push_back({&owner, owner.children.size(), id, name, file, lineOf(c)});
        owner.children.push_back(it == ids.end() ? nullptr : it->second);
        continue;
      }
      if (tag == "include") {
        include(c, owner);
        continue;
      }
      if (tag == "path") {
        addSearchPath(c);
        continue;
      }
      if (tag == "spectrum") {
        addProperty(owner, c, spectrum(c));
        continue;
      }
      if (tag == "alias") {
        fail(c,
             "<" + tag + "> is not supported by Kiln (`kiln list` shows the plugins Kiln reads)");
      }
      p.name = attr(c, "name");
      if (tag == "float" || tag == "integer") {
        checkAttributes(c, {"name", "value"});
        p.kind = tag == "float" ? Property::Kind::Float : Property::Kind::Integer;
        p.number = number(c, attr(c, "value"));
        if (p.kind == Property::Kind::Integer && p.number != std::floor(p.number))
          fail(c, "integer \"" + p.name + "\" has a fractional value");
      } else if (tag == "boolean") {
        checkAttributes(c, {"name", "value"});
        p.kind = Property::Kind::Boolean;
        std::string v = attr(c, "value");
        for (char& ch : v) ch = char(std::tolower(static_cast<unsigned char>(ch)));
        if (v == "true" || v == "1")
          p.boolean = true;
        else if (v == "false" || v == "0")
          p.boolean = false;
        else
          fail(c, "boolean \"" + p.name + "\" must be true or false, not \"" + v + "\"");
      } else if (tag == "string") {
        checkAttributes(c, {"name", "value"});
        p.kind = Property::Kind::String;
        p.text = attr(c, "value");
        if (p.name == "filename") {
          p.resolved = resolve(p.text);
          p.searched = searched();
        }
      } else if (tag == "rgb") {
        checkAttributes(c, {"name", "value"});
        p.kind = Property::Kind::RGB;
        p.vec = vec3(c, attr(c, "value"), true);
      } else if (tag == "point" || tag == "vector") {
        checkAttributes(c, {"name", "value", "x", "y", "z"});
        p.kind = tag == "point" ? Property::Kind::Point : Property::Kind::Vector;
        p.vec = xyz(c, 0);
      } else if (tag == "transform") {
        checkAttributes(c, {"name"});
        p.kind = Property::Kind::Transform;
        p.transform = transform(c);
      } else {
        fail(c, "<" + tag + "> is not part of the supported Mitsuba 3 scene subset");
      }
      addProperty(owner, c, std::move(p));
    }
  }

  // Parses `xml` into doc and returns its <scene> element.
  pugi::xml_node load(const std::string& xml, pugi::xml_document& doc) {
    buffer = xml;
    lineStarts.push_back(0);
    for (size_t i = 0; i < buffer.size(); ++i)
      if (buffer[i] == '\n') lineStarts.push_back(i + 1);
    pugi::xml_parse_result res =
        doc.load_buffer(buffer.data(), buffer.size(), pugi::parse_default | pugi::parse_comments);
    if (!res) {
      auto it = std::upper_bound(lineStarts.begin(), lineStarts.end(), size_t(res.offset));
      throw Error(file, int(it - lineStarts.begin()),
                  std::string("malformed XML: ") + res.description());
    }
    pugi::xml_node root = doc.child("scene");
    if (!root) throw Error(file, 1, "the file has no <scene> element; is it a Mitsuba 3 scene?");
    for (pugi::xml_node top : doc.children())
      if (top.type() == pugi::node_element && std::string(top.name()) != "scene")
        fail(top, "only one top-level <scene> element is allowed");
    for (pugi::xml_attribute a : root.attributes())
      if (std::string(a.name()) != "version")
        fail(root, std::string("<scene> has an unsupported attribute \"") + a.name() + "\"");
    readDefaults(root);
    return root;
  }

  // <default>s give values to parameters not set already (by -D or an
  // including file).
  void readDefaults(const pugi::xml_node& root) {
    for (pugi::xml_node d : root.children("default")) {
      checkAttributes(d, {"name", "value"});
      pugi::xml_attribute na = d.attribute("name"), va = d.attribute("value");
      if (!na || !va) fail(d, "<default> needs name and value attributes");
      if (!params.count(na.value())) params[na.value()] = va.value();
    }
  }

  // The object a <ref name="n" id="x"/> puts in its owner: x itself, or,
  // where the ref gives x the parameter name it fills there (a texture
  // declared at the top level, named by each BSDF that uses it), a copy of x
  // under that name that shares x's contents.
  static std::shared_ptr<PluginNode> named(const std::shared_ptr<PluginNode>& target,
                                           const std::string& name) {
    if (name.empty() || name == target->name) return target;
    auto copy = std::make_shared<PluginNode>(*target);
    copy->name = name;
    return copy;
  }

  // Fills the <ref>s written before their object, refuses a reference cycle
  // (an object that holds itself, which only such refs can make), then gives
  // each referred object its parameter name, children first, so that a copy
  // shares children that are complete.
  void resolveRefs(PluginNode& root) {
    try {
      linkRefs(root);
    } catch (...) {
      // The scene is dropped: unlink every ref so that a cycle of shared
      // nodes does not keep itself alive.
      for (const ParseState::RefSlot& r : st.refs) r.owner->children[r.index] = nullptr;
      throw;
    }
  }

  void linkRefs(PluginNode& root) {
    std::map<std::pair<const PluginNode*, size_t>, std::string> names;
    for (const ParseState::RefSlot& r : st.refs) {
      if (!r.owner->children[r.index]) {
        auto it = ids.find(r.id);
        if (it == ids.end())
          throw Error(r.file, r.line,
                      "<ref id=\"" + r.id + "\"> names nothing defined in the scene; define " +
                          "the object with id=\"" + r.id + "\"");
        r.owner->children[r.index] = it->second;
      }
      if (!r.name.empty()) names[{r.owner, r.index}] = r.name;
    }
    // One depth-first pass: a node met again while open is a cycle; a node
    // already done (shared by several refs) is not walked again.
    std::set<const PluginNode*> open, done;
    std::function<void(PluginNode&)> link = [&](PluginNode& n) {
      if (done.count(&n)) return;
      if (!open.insert(&n).second)
        throw Error(n.file, n.line,
                    "<" + n.tag + " id=\"" + n.id + "\"> holds a <ref> to itself; a scene " +
                        "object cannot contain itself");
      for (size_t i = 0; i < n.children.size(); ++i) {
        link(*n.children[i]);
        auto it = names.find({&n, i});
        if (it != names.end()) n.children[i] = named(n.children[i], it->second);
      }
      open.erase(&n);
      done.insert(&n);
    };
    link(root);
  }

  // An included file: its scene's children join `owner`.
  void includeInto(const std::string& xml, PluginNode& owner) {
    pugi::xml_document doc;
    body(load(xml, doc), owner);
  }

  SceneDescription run(const std::string& xml) {
    params = overrides;
    st.searchPath = {directory};
    pugi::xml_document doc;
    pugi::xml_node root = load(xml, doc);
    SceneDescription desc;
    desc.file = file;
    desc.directory = directory;
    auto node = std::make_shared<PluginNode>();
    node->tag = "scene";
    node->type = "scene";
    node->file = file;
    node->line = lineOf(root);
    body(root, *node);
    resolveRefs(*node);
    desc.root = node;
    for (const ParseState::RefSlot& r : st.refs) desc.referenced.insert(r.id);
    desc.includes = st.includes;
    desc.parameters = params;
    for (auto& [k, v] : overrides)
      if (!usedParams.count(k))
        throw Error(file, 0,
                    "-D " + k + "=" + v + " is not used by the scene (no $" + k +
                        " appears in it); check the name");
    return desc;
  }
};

}  // namespace

SceneDescription parseSceneString(const std::string& xml, const std::string& nameForErrors,
                                  const std::string& directory,
                                  const std::map<std::string, std::string>& overrides) {
  ParseState state;
  Parser p(state);
  p.file = nameForErrors;
  p.directory = directory;
  p.overrides = overrides;
  return p.run(xml);
}

SceneDescription parseSceneFile(const std::string& file,
                                const std::map<std::string, std::string>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(file, ec)) throw Error(file, 0, "scene file not found; check the path");
  if (fs::is_directory(file, ec))
    throw Error(file, 0, "is a directory; give the scene's .xml file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file, 0, "cannot open the scene file (permissions?)");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string dir = fs::path(file).parent_path().string();
  if (dir.empty()) dir = ".";
  return parseSceneString(ss.str(), file, dir, overrides);
}

}  // namespace kiln
