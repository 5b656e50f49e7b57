#include "render/shapes/ply_reader.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

#include "render/core/binary_io.h"
#include "render/core/error.h"

namespace kiln {

namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };

int sizeOf(Type t) {
  switch (t) {
    case Type::I8:
    case Type::U8:
      return 1;
    case Type::I16:
    case Type::U16:
      return 2;
    case Type::I32:
    case Type::U32:
    case Type::F32:
      return 4;
    case Type::F64:
      break;
  }
  return 8;
}

bool parseType(const std::string& s, Type& t) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::I8},   {"int8", Type::I8},     {"uchar", Type::U8},   {"uint8", Type::U8},
      {"short", Type::I16}, {"int16", Type::I16},   {"ushort", Type::U16}, {"uint16", Type::U16},
      {"int", Type::I32},   {"int32", Type::I32},   {"uint", Type::U32},   {"uint32", Type::U32},
      {"float", Type::F32}, {"float32", Type::F32}, {"double", Type::F64}, {"float64", Type::F64}};
  for (const auto& [n, v] : names)
    if (s == n) {
      t = v;
      return true;
    }
  return false;
}

struct Property {
  std::string name;
  Type type = Type::F32;
  bool list = false;
  Type countType = Type::U8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
};

enum class Format { Ascii, Little, Big };

// Reads values from the body in the file's format.
class Body {
 public:
  Body(const std::string& bytes, size_t pos, Format f, const std::string& name)
      : b_(bytes), pos_(pos), f_(f), name_(name) {}

  double read(Type t) {
    if (f_ == Format::Ascii) return readAscii();
    const int n = sizeOf(t);
    if (pos_ + size_t(n) > b_.size()) fail("the file ends inside its data (truncated?)");
    unsigned char raw[8];
    std::memcpy(raw, b_.data() + pos_, size_t(n));
    pos_ += size_t(n);
    if (f_ == Format::Big) std::reverse(raw, raw + n);
    switch (t) {
      case Type::I8:
        return as<int8_t>(raw);
      case Type::U8:
        return as<uint8_t>(raw);
      case Type::I16:
        return as<int16_t>(raw);
      case Type::U16:
        return as<uint16_t>(raw);
      case Type::I32:
        return as<int32_t>(raw);
      case Type::U32:
        return as<uint32_t>(raw);
      case Type::F32:
        return as<float>(raw);
      case Type::F64:
        break;
    }
    return as<double>(raw);
  }
  // The length of the list property p about to be read, checked against
  // what is left of the file.
  uint64_t listLength(const Property& p) {
    const double n = read(p.countType);
    if (!(n >= 0) || n > double(left()))
      fail("a list longer than the rest of the file (truncated?)");
    return uint64_t(n);
  }
  // Reads past property p (one value, or a whole list).
  void skip(const Property& p) {
    if (!p.list) {
      read(p.type);
      return;
    }
    for (uint64_t j = 0, n = listLength(p); j < n; ++j) read(p.type);
  }
  // Bytes left: a bound on how many values the rest of the file can hold.
  size_t left() const { return b_.size() - pos_; }
  [[noreturn]] void fail(const std::string& what) const { throw Error(name_ + ": " + what); }

 private:
  template <class T>
  static double as(const unsigned char* raw) {
    T v;
    std::memcpy(&v, raw, sizeof(T));
    return double(v);
  }
  double readAscii() {
    while (pos_ < b_.size() && std::isspace(static_cast<unsigned char>(b_[pos_]))) ++pos_;
    if (pos_ >= b_.size()) fail("the file ends inside its data (truncated?)");
    size_t end = pos_;
    while (end < b_.size() && !std::isspace(static_cast<unsigned char>(b_[end]))) ++end;
    double v = 0;
    auto [p, ec] = std::from_chars(b_.data() + pos_, b_.data() + end, v);
    if (ec != std::errc() || p != b_.data() + end)
      fail("\"" + b_.substr(pos_, std::min<size_t>(end - pos_, 40)) + "\" is not a number");
    pos_ = end;
    return v;
  }
  const std::string& b_;
  size_t pos_;
  Format f_;
  const std::string& name_;
};

// The header up to end_header; `pos` is left at the first body byte.
std::vector<Element> parseHeader(const std::string& bytes, const std::string& name, Format& format,
                                 size_t& pos) {
  std::vector<Element> elements;
  pos = 0;
  int line = 0;
  bool sawFormat = false;
  while (true) {
    const size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) throw Error(name, line + 1, "the header has no end_header line");
    std::string text = bytes.substr(pos, eol - pos);
    if (!text.empty() && text.back() == '\r') text.pop_back();
    pos = eol + 1;
    ++line;
    std::istringstream in(text);
    std::string word;
    in >> word;
    if (line == 1) {
      if (word != "ply") throw Error(name, 1, "is not a PLY file (no \"ply\" on its first line)");
      continue;
    }
    if (word == "end_header") break;
    if (word == "comment" || word == "obj_info" || word.empty()) continue;
    if (word == "format") {
      std::string f, version;
      in >> f >> version;
      if (f == "ascii")
        format = Format::Ascii;
      else if (f == "binary_little_endian")
        format = Format::Little;
      else if (f == "binary_big_endian")
        format = Format::Big;
      else
        throw Error(name, line, "unknown PLY format \"" + f + "\"");
      sawFormat = true;
    } else if (word == "element") {
      Element e;
      std::string count;
      in >> e.name >> count;
      auto [p, ec] = std::from_chars(count.data(), count.data() + count.size(), e.count);
      if (ec != std::errc() || p != count.data() + count.size())
        throw Error(name, line, "element \"" + e.name + "\" has no valid count");
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw Error(name, line, "a property before any element");
      Property p;
      std::string t;
      in >> t;
      if (t == "list") {
        std::string ct, it;
        in >> ct >> it >> p.name;
        p.list = true;
        if (!parseType(ct, p.countType) || !parseType(it, p.type))
          throw Error(name, line, "unknown list property types \"" + ct + " " + it + "\"");
      } else {
        in >> p.name;
        if (!parseType(t, p.type)) throw Error(name, line, "unknown property type \"" + t + "\"");
      }
      if (p.name.empty()) throw Error(name, line, "a property without a name");
      elements.back().props.push_back(p);
    } else {
      throw Error(name, line, "unexpected header line \"" + text.substr(0, 60) + "\"");
    }
  }
  if (!sawFormat) throw Error(name, 2, "the header has no format line");
  return elements;
}

Vec3 vec3Of(const std::vector<double>& v, int a, int b, int c) {
  return {float(v[size_t(a)]), float(v[size_t(b)]), float(v[size_t(c)])};
}

int find(const Element& e, std::initializer_list<const char*> names) {
  for (size_t i = 0; i < e.props.size(); ++i)
    for (const char* n : names)
      if (e.props[i].name == n && !e.props[i].list) return int(i);
  return -1;
}

}  // namespace

PlyMesh parsePly(const std::string& bytes, const std::string& name) {
  Format format = Format::Ascii;
  size_t pos = 0;
  const std::vector<Element> elements = parseHeader(bytes, name, format, pos);
  Body body(bytes, pos, format, name);
  PlyMesh mesh;
  bool sawVertices = false, sawFaces = false;
  for (const Element& e : elements) {
    // Every value takes at least one byte (two in ASCII): a count the rest
    // of the file cannot hold is refused before anything is allocated.
    const uint64_t minBytes = e.props.size();
    if (minBytes > 0 && e.count > body.left() / minBytes)
      body.fail("element \"" + e.name + "\" claims " + std::to_string(e.count) +
                " entries, more than the file holds");
    if (e.name == "vertex" && !sawVertices) {
      sawVertices = true;
      const int x = find(e, {"x"}), y = find(e, {"y"}), z = find(e, {"z"});
      if (x < 0 || y < 0 || z < 0) body.fail("the vertex element lacks x, y or z");
      const int nx = find(e, {"nx"}), ny = find(e, {"ny"}), nz = find(e, {"nz"});
      const int u = find(e, {"u", "s", "texture_u", "texture_s"});
      const int v = find(e, {"v", "t", "texture_v", "texture_t"});
      const bool normals = nx >= 0 && ny >= 0 && nz >= 0, uvs = u >= 0 && v >= 0;
      std::vector<double> values(e.props.size());
      for (uint64_t i = 0; i < e.count; ++i) {
        for (size_t k = 0; k < e.props.size(); ++k) {
          const Property& p = e.props[k];
          if (p.list)
            body.skip(p);
          else
            values[k] = body.read(p.type);
        }
        const Vec3 pv = vec3Of(values, x, y, z);
        if (!isFinite(pv)) body.fail("vertex " + std::to_string(i) + " is not finite");
        mesh.positions.push_back(pv);
        if (normals) mesh.normals.push_back(vec3Of(values, nx, ny, nz));
        if (uvs) mesh.uvs.push_back({float(values[size_t(u)]), float(values[size_t(v)])});
      }
    } else if (e.name == "face" && !sawFaces) {
      sawFaces = true;
      int list = -1;
      for (size_t k = 0; k < e.props.size(); ++k)
        if (e.props[k].list &&
            (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index"))
          list = int(k);
      if (list < 0) body.fail("the face element has no vertex_indices list");
      std::vector<uint32_t> poly;
      for (uint64_t i = 0; i < e.count; ++i)
        for (size_t k = 0; k < e.props.size(); ++k) {
          if (int(k) != list) {
            body.skip(e.props[k]);
            continue;
          }
          poly.clear();
          for (uint64_t j = 0, n = body.listLength(e.props[k]); j < n; ++j) {
            const double idx = body.read(e.props[k].type);
            if (!(idx >= 0) || idx >= double(mesh.positions.size()) || idx != std::floor(idx))
              body.fail("face " + std::to_string(i) + " refers to vertex " + std::to_string(idx) +
                        ", which does not exist");
            poly.push_back(uint32_t(idx));
          }
          for (size_t j = 2; j < poly.size(); ++j)
            mesh.triangles.insert(mesh.triangles.end(), {poly[0], poly[j - 1], poly[j]});
        }
    } else if (!e.props.empty()) {  // an element without properties holds no bytes
      for (uint64_t i = 0; i < e.count; ++i)
        for (const Property& p : e.props) body.skip(p);
    }
  }
  if (!sawVertices) body.fail("the file has no vertex element");
  if (mesh.triangles.empty()) body.fail("the file holds no faces");
  return mesh;
}

PlyMesh readPly(const std::string& path) {
  return parsePly(readBinaryFile(path, "PLY mesh"), path);
}

}  // namespace kiln
