#include "mesh_readers.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>

#include "formats/error.hpp"
#include "formats/ply.hpp"

namespace fg::mesh_detail {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v' || c == '\n'; }

std::size_t skip_space(const std::string& b, std::size_t i = 0) {
  while (i < b.size() && is_space(b[i])) ++i;
  return i;
}

bool starts_with_word(const std::string& bytes, const char* word) {
  const std::size_t i = skip_space(bytes);
  return bytes.compare(i, std::strlen(word), word) == 0;
}

bool looks_binary(const std::string& b) {
  const std::size_t n = std::min<std::size_t>(b.size(), 4096);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(b[i]);
    if (c == 0 || (c < 32 && !is_space(static_cast<char>(c)))) return true;
  }
  return false;
}

bool is_binary_stl(const std::string& b) {
  if (b.size() < 84) return false;
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 80, 4);
  return 84 + 50 * static_cast<std::uint64_t>(n) == b.size();
}

std::vector<std::string_view> split(std::string_view l) {
  std::vector<std::string_view> tok;
  for (std::size_t i = 0; i < l.size();) {
    while (i < l.size() && is_space(l[i])) ++i;
    std::size_t j = i;
    while (j < l.size() && !is_space(l[j])) ++j;
    if (j > i) tok.push_back(l.substr(i, j - i));
    i = j;
  }
  return tok;
}

// A decimal or hexadecimal float, "inf" and "nan" as strtod reads them (weld refuses non-finite
// coordinates with the vertex number); an underflow reads as 0 or a subnormal; nullopt for text
// that is not a number and for an overflow past the double range.
std::optional<double> number(std::string_view t, bool* overflow = nullptr) {
  if (t.empty() || t.size() > 400) return std::nullopt;
  char buf[401];
  std::memcpy(buf, t.data(), t.size());
  buf[t.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(buf, &end);
  if (end != buf + t.size()) return std::nullopt;
  if (errno == ERANGE && std::isinf(v)) {
    if (overflow) *overflow = true;
    return std::nullopt;
  }
  return v;
}

template <class Int>
std::optional<Int> integer(std::string_view t) {
  Int v{};
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

// ---- STL ----------------------------------------------------------------------------------------

// 80-byte header, uint32 count, then per triangle 12 floats (normal, 3 corners) and 2 bytes.
RawMesh read_binary_stl(const std::string& b) {
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 80, 4);
  RawMesh r;
  r.vertices.reserve(3 * std::size_t(n));
  r.triangles.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* rec = b.data() + 84 + 50 * std::size_t(t);
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 + 12 * k, 12);
      r.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    r.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  return r;
}

// ASCII STL: solid [name] (facet normal x y z / outer loop / vertex x y z (3 times) / endloop /
// endfacet)* endsolid [name], one or more solids; each solid is one part.
std::vector<RawMesh> read_ascii_stl(const std::string& b, const std::string& name) {
  std::vector<RawMesh> parts;
  std::size_t pos = 0, line = 0;
  std::vector<std::string_view> tok;
  auto next = [&]() -> bool {  // next non-blank line into tok
    while (pos < b.size()) {
      std::size_t nl = b.find('\n', pos);
      if (nl == std::string::npos) nl = b.size();
      tok = split(std::string_view(b.data() + pos, nl - pos));
      pos = nl + 1;
      ++line;
      if (!tok.empty()) return true;
    }
    return false;
  };
  auto fail = [&](const std::string& what) -> void {
    throw InputError(name + ": line " + std::to_string(line) + ": " + printable(what));
  };
  auto expect = [&](std::initializer_list<const char*> words, const char* what) {
    if (!next()) throw InputError(name + ": ascii STL ends early: expected '" + what + "'");
    if (tok.size() < words.size()) fail(std::string("expected '") + what + "'");
    std::size_t k = 0;
    for (const char* w : words)
      if (tok[k++] != w) fail(std::string("expected '") + what + "', got '" + std::string(tok[0]) + "'");
  };
  auto coordinate = [&](std::string_view t) {
    float v = 0;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc::result_out_of_range && ptr == t.data() + t.size()) {
      const std::optional<double> d = number(t);
      if (d && std::abs(*d) < 1.0) return 0.0f;  // an underflow: 0 in float
      fail("'" + std::string(t) + "' is outside the float range of STL");
    }
    if (ec != std::errc() || ptr != t.data() + t.size()) fail("not a number '" + std::string(t) + "'");
    return v;
  };
  while (next()) {
    if (tok[0] != "solid") fail("expected 'solid', got '" + std::string(tok[0]) + "'");
    RawMesh& r = parts.emplace_back();
    while (true) {
      if (!next()) throw InputError(name + ": ascii STL ends early: expected 'endsolid'");
      if (tok[0] == "endsolid") break;
      if (tok[0] != "facet") fail("expected 'facet' or 'endsolid', got '" + std::string(tok[0]) + "'");
      expect({"outer", "loop"}, "outer loop");
      for (int k = 0; k < 3; ++k) {
        expect({"vertex"}, "vertex x y z");
        if (tok.size() != 4) fail("expected 'vertex x y z'");
        r.vertices.emplace_back(coordinate(tok[1]), coordinate(tok[2]), coordinate(tok[3]));
      }
      const auto v0 = static_cast<unsigned>(r.vertices.size() - 3);
      r.triangles.push_back({v0, v0 + 1, v0 + 2});
      expect({"endloop"}, "endloop");
      expect({"endfacet"}, "endfacet");
    }
  }
  return parts;
}

// ---- Line-based text formats (OBJ, OFF) ---------------------------------------------------------

// Lines of a text file: '\n' ends a line, a '\r' before it and everything after '#' are dropped;
// no line may be longer than kMaxLine. `join`: a line ending in '\' continues on the next (OBJ).
class Lines {
 public:
  Lines(const std::string& b, const std::string& name, bool join) : b_(b), name_(name), join_(join) {}
  // The next line's tokens (possibly none); false at the end.
  bool next(std::vector<std::string_view>& tok) {
    if (pos_ >= b_.size()) return false;
    tok.clear();
    start_ = ++line_;
    while (true) {
      std::size_t nl = b_.find('\n', pos_);
      if (nl == std::string::npos) nl = b_.size();
      if (nl - pos_ > kMaxLine)
        fail("longer than " + std::to_string(kMaxLine) + " bytes (not a mesh file this tool reads)");
      std::string_view l(b_.data() + pos_, nl - pos_);
      pos_ = nl + 1;
      if (const std::size_t hash = l.find('#'); hash != std::string_view::npos) l = l.substr(0, hash);
      while (!l.empty() && is_space(l.back())) l.remove_suffix(1);
      const bool more = join_ && !l.empty() && l.back() == '\\' && pos_ < b_.size();
      if (more) l.remove_suffix(1);
      for (auto t : split(l)) tok.push_back(t);
      if (!more) return true;
      ++line_;
    }
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name_ + ": line " + std::to_string(start_) + ": " + printable(what));
  }
  std::size_t line() const { return start_; }

 private:
  const std::string& b_;
  const std::string& name_;
  bool join_;
  std::size_t pos_ = 0, line_ = 0, start_ = 0;
};

double coordinate(const Lines& lines, std::string_view t) {
  bool overflow = false;
  const std::optional<double> v = number(t, &overflow);
  if (!v)
    lines.fail(overflow ? "'" + std::string(t) + "' is outside the range of a double"
                        : "not a number '" + std::string(t) + "'");
  return *v;
}

void add_fan(RawMesh& r, const std::vector<unsigned>& corners) {
  for (std::size_t k = 1; k + 1 < corners.size(); ++k) r.triangles.push_back({corners[0], corners[k], corners[k + 1]});
}

bool one_of(std::string_view w, std::initializer_list<const char*> words) {
  for (const char* x : words)
    if (w == x) return true;
  return false;
}

// One OBJ index (1-based, or negative: relative to the `count` defined so far) as 0-based.
unsigned obj_index(const Lines& lines, std::string_view t, std::size_t count, const char* what) {
  const std::optional<long long> i = integer<long long>(t);
  if (!i) lines.fail(std::string("not a ") + what + " index '" + std::string(t) + "'");
  const long long n = static_cast<long long>(count);
  const long long k = *i > 0 ? *i - 1 : n + *i;
  if (*i == 0 || k < 0 || k >= n)
    lines.fail(std::string(what) + " index " + std::string(t) + " out of range (" + std::to_string(count) + " " +
               (std::string_view(what) == "vertex" ? (count == 1 ? "vertex" : "vertices")
                                                   : std::string(what) + (count == 1 ? "" : "s")) +
               " so far)");
  return static_cast<unsigned>(k);
}

}  // namespace

RawMesh read_obj(const std::string& b, const std::string& name) {
  RawMesh r;
  std::size_t texcoords = 0, normals = 0;
  Lines lines(b, name, true);
  std::vector<std::string_view> tok;
  std::vector<unsigned> corners;
  while (lines.next(tok)) {
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    const std::size_t args = tok.size() - 1;
    if (kw == "v") {
      if (args != 3 && args != 4 && args != 6 && args != 7)
        lines.fail("'v' needs x y z (then w, or r g b), got " + std::to_string(args) + " values");
      for (std::size_t k = 4; k <= args; ++k) coordinate(lines, tok[k]);
      r.vertices.emplace_back(coordinate(lines, tok[1]), coordinate(lines, tok[2]), coordinate(lines, tok[3]));
      if (r.vertices.size() > std::numeric_limits<unsigned>::max() / 2) lines.fail("too many vertices");
    } else if (kw == "vt" || kw == "vn" || kw == "vp") {
      const bool vn = kw == "vn";
      if (vn ? args != 3 : (args < 1 || args > 3))
        lines.fail("'" + std::string(kw) + "' needs " + (vn ? "3" : "1 to 3") + " values, got " + std::to_string(args));
      for (std::size_t k = 1; k <= args; ++k) coordinate(lines, tok[k]);
      ++(vn ? normals : texcoords);
    } else if (kw == "f" || kw == "fo") {
      if (args < 3) lines.fail("face with " + std::to_string(args) + " corners (at least 3)");
      if (args > kMaxPolygon)
        lines.fail("face with " + std::to_string(args) + " corners (at most " + std::to_string(kMaxPolygon) + ")");
      corners.clear();
      for (std::size_t k = 1; k <= args; ++k) {
        const std::string_view c = tok[k];
        const std::size_t s1 = c.find('/');
        corners.push_back(obj_index(lines, c.substr(0, s1), r.vertices.size(), "vertex"));
        if (s1 == std::string_view::npos) continue;
        const std::string_view rest = c.substr(s1 + 1);
        const std::size_t s2 = rest.find('/');
        const std::string_view t = rest.substr(0, s2);
        if (!t.empty()) obj_index(lines, t, texcoords, "texture coordinate");
        if (s2 != std::string_view::npos) {
          const std::string_view n = rest.substr(s2 + 1);
          if (n.empty() && t.empty()) lines.fail("corner '" + std::string(c) + "' has no index after '//'");
          if (!n.empty()) obj_index(lines, n, normals, "normal");
        }
      }
      add_fan(r, corners);
    } else if (one_of(kw, {"l", "p", "g", "o", "s", "mg", "usemtl", "mtllib", "usemap", "maplib", "lod", "bevel",
                           "c_interp", "d_interp", "shadow_obj", "trace_obj"})) {
      // lines, points, grouping and display: not surface
    } else if (one_of(kw, {"cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim", "hole",
                           "scrv", "sp", "end", "con", "ctech", "stech"})) {
      lines.fail("free-form geometry ('" + std::string(kw) + "') is not read: triangulate it first");
    } else {
      lines.fail("unknown OBJ statement '" + std::string(kw) + "'");
    }
  }
  return r;
}

RawMesh read_off(const std::string& b, const std::string& name) {
  Lines lines(b, name, false);
  std::vector<std::string_view> tok;
  auto next_nonblank = [&](const char* what) {
    while (lines.next(tok))
      if (!tok.empty()) return;
    throw InputError(name + ": OFF ends early: expected " + what);
  };
  next_nonblank("the OFF keyword");
  const std::string_view kw = tok[0];
  if (!one_of(kw, {"OFF", "COFF", "NOFF", "CNOFF"}))
    lines.fail("OFF variant '" + std::string(kw) + "' is not read (OFF, COFF, NOFF, CNOFF only)");
  std::vector<std::string_view> counts(tok.begin() + 1, tok.end());
  if (counts.empty()) {
    next_nonblank("vertex, face and edge counts");
    counts = tok;
  }
  if (counts.size() < 2 || counts.size() > 3) lines.fail("expected 'vertices faces [edges]' counts");
  const auto nv = integer<std::uint64_t>(counts[0]);
  const auto nf = integer<std::uint64_t>(counts[1]);
  if (!nv || !nf) lines.fail("counts must be non-negative integers, got '" + std::string(counts[0]) + " " +
                             std::string(counts[1]) + "'");
  // A vertex line holds at least "0 0 0\n" (6 bytes), a face line "3 0 1 2\n" (8 bytes).
  if (*nv > b.size() / 6 || *nf > b.size() / 8 || *nv * 6 + *nf * 8 > b.size())
    lines.fail(std::to_string(*nv) + " vertices and " + std::to_string(*nf) + " faces need at least " +
               std::to_string(*nv * 6 + *nf * 8) + " bytes, the file has " + std::to_string(b.size()));
  RawMesh r;
  r.vertices.reserve(static_cast<std::size_t>(*nv));
  for (std::uint64_t v = 0; v < *nv; ++v) {
    next_nonblank("a vertex line");
    if (tok.size() < 3) lines.fail("vertex " + std::to_string(v) + ": expected x y z");
    for (std::size_t k = 3; k < tok.size(); ++k) coordinate(lines, tok[k]);
    r.vertices.emplace_back(coordinate(lines, tok[0]), coordinate(lines, tok[1]), coordinate(lines, tok[2]));
  }
  std::vector<unsigned> corners;
  for (std::uint64_t f = 0; f < *nf; ++f) {
    next_nonblank("a face line");
    const auto n = integer<std::uint64_t>(tok[0]);
    const std::string face = "face " + std::to_string(f) + ": ";
    if (!n || *n < 3 || *n > kMaxPolygon)
      lines.fail(face + "corner count '" + std::string(tok[0]) + "' (3 to " + std::to_string(kMaxPolygon) + ")");
    if (tok.size() < *n + 1) lines.fail(face + "expected " + std::to_string(*n) + " vertex indices");
    corners.clear();
    for (std::size_t k = 1; k <= *n; ++k) {
      const auto i = integer<std::uint64_t>(tok[k]);
      if (!i) lines.fail(face + "not a vertex index '" + std::string(tok[k]) + "'");
      if (*i >= *nv)
        lines.fail(face + "vertex index " + std::string(tok[k]) + " out of range (" + std::to_string(*nv) + " vertices)");
      corners.push_back(static_cast<unsigned>(*i));
    }
    for (std::size_t k = *n + 1; k < tok.size(); ++k) coordinate(lines, tok[k]);  // a colour
    add_fan(r, corners);
  }
  while (lines.next(tok))
    if (!tok.empty()) lines.fail("data after the last face (the counts say " + std::to_string(*nf) + " faces)");
  return r;
}

std::vector<RawMesh> read_stl(const std::string& b, const std::string& name) {
  if (is_binary_stl(b)) return {read_binary_stl(b)};
  if (starts_with_word(b, "solid") && !looks_binary(b)) return read_ascii_stl(b, name);
  std::uint32_t n = 0;
  if (b.size() >= 84) std::memcpy(&n, b.data() + 80, 4);
  throw InputError(name + ": not a valid STL file: " +
                   (b.size() < 84 ? "shorter than a binary STL header (84 bytes)"
                                  : "binary STL of " + std::to_string(n) + " triangles must have " +
                                        std::to_string(84 + 50 * std::uint64_t(n)) + " bytes, file has " +
                                        std::to_string(b.size())));
}

RawMesh read_ply_mesh(const std::string& b, const std::string& name) {
  std::istringstream in(b);
  PlyReadOptions po;
  po.mesh = true;
  const PointCloud c = read_ply(in, name, po);
  RawMesh r;
  r.vertices = c.points;
  r.triangles.reserve(c.faces.size());
  for (const auto& f : c.faces) r.triangles.push_back({unsigned(f[0]), unsigned(f[1]), unsigned(f[2])});
  return r;
}

// ---- Telling formats apart -----------------------------------------------------------------------
namespace {

const char* format_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::stl: return "STL";
    case MeshFormat::ply: return "PLY";
    case MeshFormat::obj: return "OBJ";
    case MeshFormat::off: return "OFF";
    case MeshFormat::gltf: return "glTF";
    case MeshFormat::glb: return "GLB";
    case MeshFormat::collada: return "COLLADA";
  }
  return "?";
}

std::optional<MeshFormat> from_extension(const std::string& e) {
  if (e == "stl") return MeshFormat::stl;
  if (e == "ply") return MeshFormat::ply;
  if (e == "obj") return MeshFormat::obj;
  if (e == "off") return MeshFormat::off;
  if (e == "gltf") return MeshFormat::gltf;
  if (e == "glb") return MeshFormat::glb;
  if (e == "dae") return MeshFormat::collada;
  return std::nullopt;
}

// Formats assimp has importers for that this project does not read, by their signature.
const char* other_signature(const std::string& b) {
  struct Sig { const char* magic; const char* what; bool word; };
  static const Sig sigs[] = {
      {"Kaydara FBX Binary", "FBX", false}, {"; FBX", "FBX", true},     {"HIERARCHY", "BVH", true},
      {"AC3D", "AC3D", false},              {"xof ", "DirectX .x", false}, {"Metric", "OpenGEX", true},
      {"GeometryNode", "OpenGEX", true},    {"BLENDER", "Blender", false}, {"MM", "3DS", false},
      {"IDPO", "Quake MDL", false},         {"IDP2", "Quake 2 MD2", false}, {"IDP3", "Quake 3 MD3", false},
      {"#VRML", "VRML", false},             {"ISO-10303-21", "STEP/IFC", false}, {"Wavefront", "LightWave", false},
      {"FORM", "LightWave/IFF", false},     {"MS3D000000", "Milkshape 3D", false}, {"3DMF", "3DMF", false},
      {"<?xml", "XML", false},
  };
  for (const Sig& s : sigs)
    if (s.word ? starts_with_word(b, s.magic) : b.compare(0, std::strlen(s.magic), s.magic) == 0) return s.what;
  return nullptr;
}

// Text with a line "v x y z ..." within the first 64 KiB (read_obj then checks every line).
bool looks_obj(const std::string& b) {
  if (looks_binary(b)) return false;
  const std::size_t end = std::min<std::size_t>(b.size(), 65536);
  for (std::size_t pos = 0; pos < end;) {
    std::size_t nl = b.find('\n', pos);
    if (nl == std::string::npos) nl = b.size();
    const auto tok = split(std::string_view(b.data() + pos, nl - pos));
    if (tok.size() >= 4 && tok[0] == "v") return true;
    pos = nl + 1;
  }
  return false;
}

bool looks_off(const std::string& b) {
  const std::size_t i = skip_space(b);
  std::size_t j = i;
  while (j < b.size() && !is_space(b[j]) && j - i < 16) ++j;
  const std::string_view w(b.data() + i, j - i);
  return w.size() >= 3 && w.substr(w.size() - 3) == "OFF";
}

// The root element of XML text (after the declaration, comments and a doctype).
bool is_collada(const std::string& b) {
  const std::size_t head = std::min<std::size_t>(b.size(), 4096);
  const std::size_t at = b.find("<COLLADA", 0);
  return at != std::string::npos && at < head;
}

std::optional<MeshFormat> sniff(const std::string& b) {
  if (is_binary_stl(b)) return MeshFormat::stl;
  if (b.compare(0, 3, "ply") == 0) return MeshFormat::ply;
  if (b.compare(0, 4, "glTF") == 0) return MeshFormat::glb;
  if (starts_with_word(b, "solid") && !looks_binary(b)) return MeshFormat::stl;
  if (looks_off(b)) return MeshFormat::off;
  const std::size_t i = skip_space(b, b.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0);
  if (i < b.size() && b[i] == '{') return MeshFormat::gltf;
  if (i < b.size() && b[i] == '<' && is_collada(b)) return MeshFormat::collada;
  if (looks_obj(b)) return MeshFormat::obj;
  return std::nullopt;
}

}  // namespace

MeshFormat detect_format(const std::string& b, const std::string& name, const std::string& extension) {
  const std::optional<MeshFormat> want = from_extension(extension);
  const bool ply_magic = b.compare(0, 3, "ply") == 0;
  if (want == MeshFormat::ply && !ply_magic) throw InputError(name + ": not a PLY file (missing 'ply' magic)");
  if (want == MeshFormat::stl) {
    if (ply_magic) throw InputError(name + ": not a valid STL file: a PLY file named .stl");
    return MeshFormat::stl;  // read_stl tells a broken STL apart
  }
  const std::optional<MeshFormat> got = sniff(b);
  if (want && want == MeshFormat::obj && !got && !looks_binary(b)) return MeshFormat::obj;  // read_obj says why
  if (want && got && *want != *got)
    throw InputError(name + ": named ." + extension + " but its content is " + format_name(*got));
  if (got) return *got;
  if (want == MeshFormat::off) throw InputError(name + ": not an OFF file (missing the OFF keyword)");
  if (want == MeshFormat::gltf || want == MeshFormat::glb || want == MeshFormat::collada)
    throw InputError(name + ": not a " + format_name(*want) + " file (its signature is missing)");
  const char* other = other_signature(b);
  throw InputError(name + ": not a mesh format this tool reads" +
                   (other ? std::string(" (") + other + ")" : std::string()) +
                   "; it reads STL, OBJ, PLY, OFF, glTF/GLB and COLLADA");
}

// ---- Checks before assimp -----------------------------------------------------------------------
namespace {

// Deepest nesting of {} and [] outside JSON strings; stops counting past the limit.
int json_depth(std::string_view s) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      deepest = std::max(deepest, ++depth);
      if (deepest > kMaxNesting) return deepest;
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return deepest;
}

std::uint32_t le32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

std::uint64_t base64_decoded_size(std::string_view data) {
  std::size_t n = data.size();
  while (n > 0 && data[n - 1] == '=') --n;
  return n * 3 / 4;
}

// Standard base64 (padding optional); nullopt on any other byte.
std::optional<std::string> base64_decode(std::string_view data) {
  std::size_t n = data.size();
  while (n > 0 && data[n - 1] == '=') --n;
  std::string out;
  out.reserve(n * 3 / 4);
  std::uint32_t acc = 0;
  int bits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const char c = data[i];
    int v = c >= 'A' && c <= 'Z' ? c - 'A' : c >= 'a' && c <= 'z' ? c - 'a' + 26 : c >= '0' && c <= '9' ? c - '0' + 52
            : c == '+' ? 62 : c == '/' ? 63 : -1;
    if (v < 0) return std::nullopt;
    acc = (acc << 6) | std::uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(char((acc >> bits) & 0xFF));
    }
  }
  return out;
}

}  // namespace

namespace {
// glTF 2.0 checks before assimp reads the file (check_gltf), one step per member function, in
// this order: the GLB container, the JSON and its asset version, buffers, buffer views,
// accessors, the meshes' accessor indices, the index values themselves, the node graph, the
// scenes. Each failure is an InputError "<name>: <what>".
class GltfCheck {
 public:
  GltfCheck(const std::string& b, const std::string& name, bool binary, const std::string& dir)
      : b_(b), name_(name), binary_(binary), dir_(dir), json_text_(b) {}

  void run() {
    if (binary_) read_glb();
    parse();
    buffers_ = array("buffers");
    views_ = array("bufferViews");
    accessors_ = array("accessors");
    check_buffers();
    check_views();
    check_accessors();
    meshes_ = array("meshes");
    check_mesh_references();
    check_indices();
    check_nodes();
    check_scenes();
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(name_ + ": " + what); }

  // The GLB header and chunks: the JSON chunk's text and the binary chunk's place.
  void read_glb() {
    const std::string& b = b_;
    if (b.size() < 20) fail("GLB shorter than its 20-byte header");
    const std::uint32_t version = le32(b, 4), length = le32(b, 8);
    if (version != 2) fail("GLB version " + std::to_string(version) + " is not read (glTF 2.0 only)");
    if (length != b.size())
      fail("GLB header says " + std::to_string(length) + " bytes, the file has " + std::to_string(b.size()));
    std::size_t at = 12;
    int chunk = 0;
    while (at < b.size()) {
      if (b.size() - at < 8) fail("GLB chunk " + std::to_string(chunk) + ": header cut short");
      const std::uint32_t len = le32(b, at), type = le32(b, at + 4);
      if (len > b.size() - at - 8)
        fail("GLB chunk " + std::to_string(chunk) + ": length " + std::to_string(len) + " runs past the end of the file");
      if (chunk == 0) {
        if (type != 0x4E4F534Au) fail("GLB: the first chunk is not JSON");
        json_text_ = std::string_view(b.data() + at + 8, len);
      } else if (chunk == 1 && type == 0x004E4942u) {
        bin_chunk_ = len;
        bin_at_ = at + 8;
        have_bin_ = true;
      }
      at += 8 + std::size_t(len);
      ++chunk;
    }
  }

  void parse() {
    if (json_depth(json_text_) > kMaxNesting)
      fail("JSON nested deeper than " + std::to_string(kMaxNesting) + " levels (not a glTF file this tool reads)");
    try {
      j_ = nlohmann::json::parse(json_text_.begin(), json_text_.end());
    } catch (const nlohmann::json::exception& e) {
      fail(std::string("not valid glTF JSON: ") + printable(e.what()));
    }
    if (!j_.is_object()) fail("glTF: the top level is not a JSON object");
    const auto asset = j_.find("asset");
    if (asset == j_.end() || !asset->is_object() || !asset->contains("version") || !(*asset)["version"].is_string())
      fail("glTF: no asset.version");
    const std::string version = (*asset)["version"].get<std::string>();
    if (version.rfind("2.", 0) != 0) fail("glTF version '" + printable(version) + "' is not read (2.0 only)");
  }

  nlohmann::json array(const char* key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) return nlohmann::json::array();
    if (!it->is_array()) fail(std::string("glTF: ") + key + " is not an array");
    return *it;
  }

  std::uint64_t uint_field(const nlohmann::json& o, const char* key, const std::string& where, bool required,
                           std::uint64_t dflt = 0) const {
    const auto it = o.find(key);
    if (it == o.end()) {
      if (required) fail("glTF: " + where + "." + key + " missing");
      return dflt;
    }
    if (!it->is_number_unsigned()) fail("glTF: " + where + "." + key + " is not a non-negative integer");
    return it->get<std::uint64_t>();
  }

  // The bytes behind each buffer: the GLB binary chunk, a data URI, or a file beside the glTF.
  // Where each buffer's bytes are, for the index check: the GLB chunk (no uri), a data URI (its
  // base64 text) or a file beside the glTF (its path); read when an index accessor needs them.
  void check_buffers() {
    buffer_uri_.assign(buffers_.size(), std::string());
    buffer_data_.assign(buffers_.size(), std::string());
    buffer_read_.assign(buffers_.size(), 0);
    for (std::size_t i = 0; i < buffers_.size(); ++i) {
      const std::string where = "buffers[" + std::to_string(i) + "]";
      if (!buffers_[i].is_object()) fail("glTF: " + where + " is not an object");
      const std::uint64_t declared = uint_field(buffers_[i], "byteLength", where, true);
      std::uint64_t have = 0;
      const auto uri = buffers_[i].find("uri");
      if (uri == buffers_[i].end()) {
        if (!(binary_ && i == 0 && have_bin_)) fail("glTF: " + where + " has no uri and no GLB binary chunk");
        have = bin_chunk_;
      } else if (!uri->is_string()) {
        fail("glTF: " + where + ".uri is not a string");
      } else {
        have = buffer_source(i, uri->get<std::string>(), where);
      }
      if (declared > have)
        fail("glTF: " + where + ".byteLength " + std::to_string(declared) + " is more than the " + std::to_string(have) +
             " bytes behind it");
      buffer_bytes_.push_back(declared);
    }
  }

  // Buffer i's uri u: records where its bytes are; returns how many there are.
  std::uint64_t buffer_source(std::size_t i, const std::string& u, const std::string& where) {
    if (u.rfind("data:", 0) == 0) {
      const std::size_t comma = u.find(',');
      if (comma == std::string::npos || u.find(";base64", 0) > comma) fail("glTF: " + where + ": data URI not base64");
      buffer_uri_[i] = u;
      return base64_decoded_size(std::string_view(u).substr(comma + 1));
    }
    if (dir_.empty()) fail("glTF: " + where + ": external buffer '" + printable(u) + "' cannot be read from stdin");
    if (u.find("..") != std::string::npos || u.find(':') != std::string::npos || u.rfind('/', 0) == 0 ||
        u.find('%') != std::string::npos)
      fail("glTF: " + where + ": external buffer '" + printable(u) + "' must be a plain name beside the file");
    std::error_code ec;
    const auto size = std::filesystem::file_size(std::filesystem::path(dir_) / u, ec);
    if (ec) fail("glTF: " + where + ": external buffer '" + printable(u) + "': " + ec.message());
    buffer_uri_[i] = (std::filesystem::path(dir_) / u).string();
    return size;
  }

  void check_views() {
    for (std::size_t i = 0; i < views_.size(); ++i) {
      const std::string where = "bufferViews[" + std::to_string(i) + "]";
      if (!views_[i].is_object()) fail("glTF: " + where + " is not an object");
      const std::uint64_t buf = uint_field(views_[i], "buffer", where, true);
      const std::uint64_t off = uint_field(views_[i], "byteOffset", where, false);
      const std::uint64_t len = uint_field(views_[i], "byteLength", where, true);
      if (buf >= buffer_bytes_.size()) fail("glTF: " + where + ".buffer " + std::to_string(buf) + " out of range");
      if (off > buffer_bytes_[buf] || len > buffer_bytes_[buf] - off)
        fail("glTF: " + where + ": bytes " + std::to_string(off) + " + " + std::to_string(len) + " run past buffer " +
             std::to_string(buf) + " (" + std::to_string(buffer_bytes_[buf]) + " bytes)");
      view_bytes_.push_back(len);
    }
  }

  void check_accessors() const {
    for (std::size_t i = 0; i < accessors_.size(); ++i) {
      const std::string where = "accessors[" + std::to_string(i) + "]";
      const nlohmann::json& a = accessors_[i];
      if (!a.is_object()) fail("glTF: " + where + " is not an object");
      const std::uint64_t count = uint_field(a, "count", where, true);
      if (a.contains("sparse")) fail("glTF: " + where + ": sparse accessors are not read");
      if (!a.contains("bufferView")) {
        if (count > 0) fail("glTF: " + where + ": no bufferView");
        continue;
      }
      const std::uint64_t view = uint_field(a, "bufferView", where, true);
      if (view >= view_bytes_.size()) fail("glTF: " + where + ".bufferView " + std::to_string(view) + " out of range");
      const std::uint64_t comp = uint_field(a, "componentType", where, true);
      const std::uint64_t comp_bytes = comp == 5120 || comp == 5121 ? 1 : comp == 5122 || comp == 5123 ? 2 : comp == 5125 || comp == 5126 ? 4 : 0;
      if (comp_bytes == 0) fail("glTF: " + where + ".componentType " + std::to_string(comp) + " unknown");
      const auto type = a.find("type");
      if (type == a.end() || !type->is_string()) fail("glTF: " + where + ".type missing");
      const std::string t = type->get<std::string>();
      const std::uint64_t comps = t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : t == "VEC4" || t == "MAT2" ? 4 : t == "MAT3" ? 9 : t == "MAT4" ? 16 : 0;
      if (comps == 0) fail("glTF: " + where + ".type '" + printable(t) + "' unknown");
      const std::uint64_t elem = comps * comp_bytes;
      const std::uint64_t stride = uint_field(views_[view], "byteStride", "bufferViews[" + std::to_string(view) + "]", false, elem);
      const std::uint64_t off = uint_field(a, "byteOffset", where, false);
      const std::uint64_t have = view_bytes_[view];
      if (count > (std::uint64_t{1} << 32) || stride > 255 || (stride != 0 && stride < elem) ||
          (count > 0 && (off > have || (count - 1) * std::max(stride, elem) + elem > have - off)))
        fail("glTF: " + where + ": " + std::to_string(count) + " elements of " + std::to_string(elem) +
             " bytes run past bufferView " + std::to_string(view) + " (" + std::to_string(have) + " bytes)");
    }
  }

  // Every index into these arrays that a mesh primitive names is in range.
  void check_mesh_references() const {
    for (std::size_t m = 0; m < meshes_.size(); ++m) {
      const std::string where = "meshes[" + std::to_string(m) + "]";
      if (!meshes_[m].is_object() || !meshes_[m].contains("primitives") || !meshes_[m]["primitives"].is_array())
        fail("glTF: " + where + ".primitives missing");
      for (const auto& p : meshes_[m]["primitives"]) {
        if (!p.is_object()) fail("glTF: " + where + ": a primitive is not an object");
        if (p.contains("indices") && uint_field(p, "indices", where, true) >= accessors_.size())
          fail("glTF: " + where + ": indices accessor out of range");
        if (!p.contains("attributes") || !p["attributes"].is_object()) fail("glTF: " + where + ": no attributes");
        for (const auto& [key, v] : p["attributes"].items())
          if (!v.is_number_unsigned() || v.get<std::uint64_t>() >= accessors_.size())
            fail("glTF: " + where + ": attribute " + printable(key) + " accessor out of range");
      }
    }
  }

  std::string_view bytes_of(std::size_t i) {
    if (buffer_uri_[i].empty()) return std::string_view(b_).substr(bin_at_, buffer_bytes_[i]);
    if (!buffer_read_[i]) {
      const std::string& u = buffer_uri_[i];
      if (u.rfind("data:", 0) == 0) {
        auto d = base64_decode(std::string_view(u).substr(u.find(',') + 1));
        if (!d) fail("glTF: buffers[" + std::to_string(i) + "]: data URI is not valid base64");
        buffer_data_[i] = std::move(*d);
      } else {
        std::ifstream in(u, std::ios::binary);
        buffer_data_[i].resize(buffer_bytes_[i]);
        if (!in.read(buffer_data_[i].data(), std::streamsize(buffer_bytes_[i])))
          fail("glTF: buffers[" + std::to_string(i) + "]: external buffer cannot be read");
      }
      if (buffer_data_[i].size() < buffer_bytes_[i])
        fail("glTF: buffers[" + std::to_string(i) + "]: " + std::to_string(buffer_data_[i].size()) +
             " bytes behind a byteLength of " + std::to_string(buffer_bytes_[i]));
      buffer_read_[i] = 1;
    }
    return std::string_view(buffer_data_[i]).substr(0, buffer_bytes_[i]);
  }

  // Positions are float VEC3, indices unsigned integer scalars, and every index value (read from
  // the bytes, GLB chunk, data URI or file) below the primitive's vertex count: assimp dropped or
  // clamped an out-of-range index and read a different mesh without a word.
  void check_indices() {
    for (std::size_t m = 0; m < meshes_.size(); ++m) {
      const std::string where = "meshes[" + std::to_string(m) + "]";
      for (const auto& p : meshes_[m]["primitives"]) {
        const auto pos = p["attributes"].find("POSITION");
        if (pos == p["attributes"].end()) fail("glTF: " + where + ": a primitive has no POSITION");
        const nlohmann::json& pa = accessors_[pos->get<std::size_t>()];
        if (pa.value("componentType", 0) != 5126 || pa.value("type", "") != "VEC3")
          fail("glTF: " + where + ": POSITION is not a float VEC3 accessor");
        const std::uint64_t vertices = pa["count"].get<std::uint64_t>();
        if (p.contains("indices")) check_index_values(p, vertices, where);
      }
    }
  }

  void check_index_values(const nlohmann::json& p, std::uint64_t vertices, const std::string& where) {
    const nlohmann::json& ia = accessors_[p["indices"].get<std::size_t>()];
    const int comp = ia.value("componentType", 0);
    if ((comp != 5121 && comp != 5123 && comp != 5125) || ia.value("type", "") != "SCALAR")
      fail("glTF: " + where + ": indices are not an unsigned byte, short or int SCALAR accessor");
    const std::uint64_t count = ia["count"].get<std::uint64_t>();
    if (count == 0) return;
    const nlohmann::json& view = views_[ia["bufferView"].get<std::size_t>()];
    const std::size_t elem = comp == 5121 ? 1 : comp == 5123 ? 2 : 4;
    const std::uint64_t stride = view.value("byteStride", std::uint64_t(elem));
    const std::string_view data = bytes_of(view["buffer"].get<std::size_t>());
    const std::uint64_t at = view.value("byteOffset", std::uint64_t(0)) + ia.value("byteOffset", std::uint64_t(0));
    for (std::uint64_t k = 0; k < count; ++k) {
      const std::uint64_t o = at + k * std::max<std::uint64_t>(stride, elem);
      if (o + elem > data.size()) fail("glTF: " + where + ": indices run past their buffer");
      std::uint32_t v = 0;
      std::memcpy(&v, data.data() + o, elem);  // little-endian, as glTF is
      if (v >= vertices)
        fail("glTF: " + where + ": index " + std::to_string(v) + " (element " + std::to_string(k) + ") out of range (" +
             std::to_string(vertices) + " vertices)");
    }
  }

  // The node graph: indices in range, one parent per node and at most kMaxNesting levels (a cycle
  // or a 60,000-node chain, shallow in JSON, overflowed assimp's recursive scene build).
  void check_nodes() {
    nodes_ = array("nodes");
    std::vector<std::int64_t> parent(nodes_.size(), -1);
    for (std::size_t n = 0; n < nodes_.size(); ++n) {
      const std::string where = "nodes[" + std::to_string(n) + "]";
      if (!nodes_[n].is_object()) fail("glTF: " + where + " is not an object");
      if (nodes_[n].contains("mesh") && uint_field(nodes_[n], "mesh", where, true) >= meshes_.size())
        fail("glTF: " + where + ".mesh out of range");
      const auto ch = nodes_[n].find("children");
      if (ch == nodes_[n].end()) continue;
      if (!ch->is_array()) fail("glTF: " + where + ".children is not an array");
      for (const auto& c : *ch) {
        if (!c.is_number_unsigned() || c.get<std::uint64_t>() >= nodes_.size()) fail("glTF: " + where + ": a child out of range");
        const std::size_t k = c.get<std::size_t>();
        if (k == n || parent[k] != -1) fail("glTF: nodes[" + std::to_string(k) + "] has more than one parent or is its own child");
        parent[k] = std::int64_t(n);
      }
    }
    for (std::size_t n = 0; n < nodes_.size(); ++n) {
      int levels = 0;
      for (std::int64_t k = std::int64_t(n); k != -1; k = parent[std::size_t(k)])
        if (++levels > kMaxNesting)
          fail("glTF: nodes[" + std::to_string(n) + "]: more than " + std::to_string(kMaxNesting) +
               " levels of parents (a cycle or a chain; not a glTF file this tool reads)");
    }
  }

  void check_scenes() const {
    for (const auto& sc : array("scenes")) {
      if (!sc.is_object()) fail("glTF: a scene is not an object");
      const auto sn = sc.find("nodes");
      if (sn == sc.end()) continue;
      if (!sn->is_array()) fail("glTF: scene nodes is not an array");
      for (const auto& k : *sn)
        if (!k.is_number_unsigned() || k.get<std::uint64_t>() >= nodes_.size()) fail("glTF: a scene's node out of range");
    }
  }

  const std::string& b_;
  const std::string& name_;
  const bool binary_;
  const std::string& dir_;
  std::string_view json_text_;
  std::uint64_t bin_chunk_ = 0;
  std::size_t bin_at_ = 0;  // where the binary chunk's bytes start
  bool have_bin_ = false;
  nlohmann::json j_, buffers_, views_, accessors_, meshes_, nodes_;
  std::vector<std::uint64_t> buffer_bytes_, view_bytes_;
  std::vector<std::string> buffer_uri_, buffer_data_;
  std::vector<char> buffer_read_;
};

void check_gltf_json(const std::string& b, const std::string& name, bool binary, const std::string& dir) {
  GltfCheck(b, name, binary, dir).run();
}
}  // namespace

void check_gltf(const std::string& b, const std::string& name, bool binary, const std::string& dir) {
  try {
    check_gltf_json(b, name, binary, dir);
  } catch (const nlohmann::json::exception& e) {  // a field of another JSON type than glTF's
    throw InputError(name + ": not a glTF file this tool reads: " + printable(e.what()));
  }
}

namespace {
// The value of attribute `key` in an XML start tag ("" when absent); `key` must follow white space.
std::string_view xml_attribute(std::string_view tag, std::string_view key) {
  for (std::size_t at = tag.find(key); at != std::string_view::npos; at = tag.find(key, at + 1)) {
    if (at == 0 || !is_space(tag[at - 1])) continue;
    std::size_t i = at + key.size();
    while (i < tag.size() && is_space(tag[i])) ++i;
    if (i >= tag.size() || tag[i] != '=') continue;
    ++i;
    while (i < tag.size() && is_space(tag[i])) ++i;
    if (i >= tag.size() || (tag[i] != '"' && tag[i] != '\'')) continue;
    const std::size_t e = tag.find(tag[i], i + 1);
    if (e == std::string_view::npos) return {};
    return tag.substr(i + 1, e - i - 1);
  }
  return {};
}
}  // namespace

// The attributes count="N" of an element's start tag: N values need at least N bytes of the file.
void check_collada_counts(std::string_view tag, std::uint64_t size, const std::string& name) {
  for (std::size_t c = tag.find("count=\""); c != std::string_view::npos; c = tag.find("count=\"", c + 7)) {
    const std::size_t s = c + 7, e = tag.find('"', s);
    const std::string_view v = tag.substr(s, e == std::string_view::npos ? 0 : e - s);
    const auto n = integer<std::uint64_t>(v);
    if (!n || *n > size)
      throw InputError(name + ": COLLADA count=\"" + printable(v) + "\" is more than the file's " + std::to_string(size) +
                       " bytes hold");
  }
}

// Depth-first over COLLADA nodes, nested and instanced (contains: node -> the nodes it nests or
// instances): a node on the current path again is a cycle; the expanded depth at most kMaxNesting.
void check_collada_nodes(const std::vector<std::vector<std::size_t>>& contains, const std::string& name) {
  std::vector<char> state(contains.size(), 0);  // 0 new, 1 on the path, 2 done
  std::vector<int> height(contains.size(), 0);
  for (std::size_t root = 0; root < contains.size(); ++root) {
    if (state[root]) continue;
    std::vector<std::pair<std::size_t, std::size_t>> path{{root, 0}};
    state[root] = 1;
    while (!path.empty()) {
      auto& [u, k] = path.back();
      if (k < contains[u].size()) {
        const std::size_t v = contains[u][k++];
        if (state[v] == 1)
          throw InputError(name + ": COLLADA node instances itself (a cycle of instance_node; not a file this tool reads)");
        if (state[v] == 0) {
          state[v] = 1;
          path.emplace_back(v, 0);
        }
      } else {
        int h = 1;
        for (std::size_t v : contains[u]) h = std::max(h, height[v] + 1);
        height[u] = h;
        if (h > kMaxNesting)
          throw InputError(name + ": COLLADA nodes nest, with their instance_node expanded, deeper than " +
                           std::to_string(kMaxNesting) + " levels (not a file this tool reads)");
        state[u] = 2;
        path.pop_back();
      }
    }
  }
}

void check_collada(const std::string& b, const std::string& name) {
  int depth = 0;
  const std::uint64_t size = b.size();
  // <node> elements and what each contains (nested nodes and <instance_node url="#id">): assimp
  // expands instance_node recursively, so a node that instances itself, or a chain of 20,000
  // instances in a shallow file, overflowed its stack. The expanded depth is bounded as the XML's.
  std::vector<std::vector<std::size_t>> contains;  // node -> nodes it nests or instances
  std::vector<std::pair<std::size_t, std::string>> instances;  // (node, url id)
  std::map<std::string, std::size_t, std::less<>> node_ids;
  std::vector<std::int64_t> open;  // per open element: its node index, or -1
  auto innermost_node = [&]() -> std::int64_t {
    for (auto it = open.rbegin(); it != open.rend(); ++it)
      if (*it >= 0) return *it;
    return -1;
  };
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b[i] != '<') continue;
    if (b.compare(i, 4, "<!--") == 0) {
      const std::size_t e = b.find("-->", i + 4);
      if (e == std::string::npos) break;
      i = e + 2;
      continue;
    }
    if (b.compare(i, 9, "<![CDATA[") == 0) {
      const std::size_t e = b.find("]]>", i + 9);
      if (e == std::string::npos) break;
      i = e + 2;
      continue;
    }
    if (i + 1 < b.size() && (b[i + 1] == '?' || b[i + 1] == '!')) continue;
    if (i + 1 < b.size() && b[i + 1] == '/') {
      --depth;
      if (!open.empty()) open.pop_back();
      continue;
    }
    const std::size_t close = b.find('>', i);
    if (close == std::string::npos) break;
    const std::string_view tag(b.data() + i, close - i);
    check_collada_counts(tag, size, name);
    std::size_t name_end = 1;
    while (name_end < tag.size() && !is_space(tag[name_end]) && tag[name_end] != '/') ++name_end;
    const std::string_view element = tag.substr(1, name_end - 1);
    const bool self_closing = b[close - 1] == '/';
    std::int64_t node = -1;
    if (element == "node") {
      node = std::int64_t(contains.size());
      contains.emplace_back();
      const std::int64_t outer = innermost_node();
      if (outer >= 0) contains[std::size_t(outer)].push_back(std::size_t(node));
      const std::string_view id = xml_attribute(tag, "id");
      if (!id.empty()) node_ids.emplace(std::string(id), std::size_t(node));
    } else if (element == "instance_node") {
      const std::string_view url = xml_attribute(tag, "url");
      if (url.empty() || url[0] != '#')
        throw InputError(name + ": COLLADA instance_node url '" + printable(url) +
                         "' is not a node of this file (#id)");
      const std::int64_t outer = innermost_node();
      if (outer >= 0) instances.emplace_back(std::size_t(outer), std::string(url.substr(1)));
    }
    if (!self_closing) {
      if (++depth > kMaxNesting)
        throw InputError(name + ": XML nested deeper than " + std::to_string(kMaxNesting) +
                         " levels (not a COLLADA file this tool reads)");
      open.push_back(node);
    }
    i = close;
  }
  for (const auto& [from, id] : instances) {
    const auto it = node_ids.find(id);
    if (it != node_ids.end()) contains[from].push_back(it->second);
  }
  check_collada_nodes(contains, name);
}

}  // namespace fg::mesh_detail
