// PLY 1.0 reader and writer (formats/README.md "Point cloud: PLY").
#include "formats/ply.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <iterator>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "detail.hpp"

namespace fg {
namespace {

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };

std::optional<Type> parse_type(std::string_view s) {
  if (s == "char" || s == "int8") return Type::i8;
  if (s == "uchar" || s == "uint8") return Type::u8;
  if (s == "short" || s == "int16") return Type::i16;
  if (s == "ushort" || s == "uint16") return Type::u16;
  if (s == "int" || s == "int32") return Type::i32;
  if (s == "uint" || s == "uint32") return Type::u32;
  if (s == "float" || s == "float32") return Type::f32;
  if (s == "double" || s == "float64") return Type::f64;
  return std::nullopt;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::i8:
    case Type::u8: return 1;
    case Type::i16:
    case Type::u16: return 2;
    case Type::i32:
    case Type::u32:
    case Type::f32: return 4;
    case Type::f64: return 8;
  }
  return 0;
}

bool is_float(Type t) { return t == Type::f32 || t == Type::f64; }

const char* type_name(Type t) {
  switch (t) {
    case Type::i8: return "char";
    case Type::u8: return "uchar";
    case Type::i16: return "short";
    case Type::u16: return "ushort";
    case Type::i32: return "int";
    case Type::u32: return "uint";
    case Type::f32: return "float";
    case Type::f64: return "double";
  }
  return "?";
}

struct Property {
  std::string name;
  Type type = Type::f32;
  bool is_list = false;
  Type count_type = Type::u8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
};

struct Header {
  PlyEncoding encoding = PlyEncoding::ascii;
  std::vector<Element> elements;
  std::vector<std::string> comments;
  std::size_t body_offset = 0;  // first byte after "end_header\n"
  std::size_t body_line = 0;    // 1-based line number of the first body line (ascii)
};

std::vector<std::string_view> split_ws(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

bool parse_u64(std::string_view s, std::uint64_t& v) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

Header parse_header(std::string_view data, const std::string& name) {
  if (data.empty()) throw InputError(name + ": empty file");
  if (data.size() < 4 || data.substr(0, 3) != "ply" || (data[3] != '\n' && data[3] != '\r'))
    throw InputError(name + ": not a PLY file (missing 'ply' magic)");
  Header h;
  bool have_format = false;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  auto err = [&](const std::string& what) {
    throw InputError(name + ": header line " + std::to_string(line_no) + ": " + detail::printable(what));
  };
  while (true) {
    const std::size_t nl = data.find('\n', pos);
    if (nl == std::string_view::npos) throw InputError(name + ": header: missing end_header");
    std::string_view line = data.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line_no == 1) continue;  // "ply", checked above
    if (line.substr(0, 8) == "comment " || line == "comment") {
      h.comments.emplace_back(line.size() > 8 ? line.substr(8) : std::string_view());
      continue;
    }
    const auto tok = split_ws(line);
    if (tok.empty()) continue;
    if (tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") {
      if (!have_format) err("end_header before the format line");
      h.body_offset = pos;
      h.body_line = line_no + 1;
      break;
    }
    if (tok[0] == "format") {
      if (have_format) err("second format line");
      if (tok.size() != 3) err("expected 'format <encoding> 1.0'");
      if (tok[1] == "ascii")
        h.encoding = PlyEncoding::ascii;
      else if (tok[1] == "binary_little_endian")
        h.encoding = PlyEncoding::binary_little_endian;
      else if (tok[1] == "binary_big_endian")
        h.encoding = PlyEncoding::binary_big_endian;
      else
        err("unsupported format '" + std::string(tok[1]) + "'");
      if (tok[2] != "1.0" && tok[2] != "1") err("unsupported PLY version '" + std::string(tok[2]) + "'");
      have_format = true;
      continue;
    }
    if (!have_format) err("expected the format line, got '" + std::string(tok[0]) + "'");
    if (tok[0] == "element") {
      if (tok.size() != 3) err("expected 'element <name> <count>'");
      Element e;
      e.name = std::string(tok[1]);
      for (const auto& other : h.elements)
        if (other.name == e.name) err("duplicate element '" + e.name + "'");
      if (!parse_u64(tok[2], e.count)) err("bad count '" + std::string(tok[2]) + "' for element " + e.name);
      h.elements.push_back(std::move(e));
      continue;
    }
    if (tok[0] == "property") {
      if (h.elements.empty()) err("property before any element");
      Property p;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5) err("expected 'property list <count type> <type> <name>'");
        const auto ct = parse_type(tok[2]);
        const auto vt = parse_type(tok[3]);
        if (!ct) err("unknown property type '" + std::string(tok[2]) + "'");
        if (!vt) err("unknown property type '" + std::string(tok[3]) + "'");
        if (is_float(*ct)) err("list count type must be an integer type, got '" + std::string(tok[2]) + "'");
        p.is_list = true;
        p.count_type = *ct;
        p.type = *vt;
        p.name = std::string(tok[4]);
      } else {
        if (tok.size() != 3) err("expected 'property <type> <name>'");
        const auto t = parse_type(tok[1]);
        if (!t) err("unknown property type '" + std::string(tok[1]) + "'");
        p.type = *t;
        p.name = std::string(tok[2]);
      }
      auto& props = h.elements.back().props;
      for (const auto& q : props)
        if (q.name == p.name) err("duplicate property '" + p.name + "' in element " + h.elements.back().name);
      props.push_back(std::move(p));
      continue;
    }
    err("unknown keyword '" + std::string(tok[0]) + "'");
  }
  return h;
}

// Which vertex properties we keep, by slot.
enum Slot { kX, kY, kZ, kNX, kNY, kNZ, kLabel, kNumSlots };
constexpr std::array<const char*, kNumSlots> kSlotNames = {"x", "y", "z", "nx", "ny", "nz", "label"};

template <typename T>
T load(const char* p, bool swap) {
  std::array<unsigned char, sizeof(T)> b;
  std::memcpy(b.data(), p, sizeof(T));
  if (swap)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

// Every PLY scalar (up to uint32 and double) is exact in a double.
double load_value(const char* p, Type t, bool swap) {
  switch (t) {
    case Type::i8: return load<std::int8_t>(p, swap);
    case Type::u8: return load<std::uint8_t>(p, swap);
    case Type::i16: return load<std::int16_t>(p, swap);
    case Type::u16: return load<std::uint16_t>(p, swap);
    case Type::i32: return load<std::int32_t>(p, swap);
    case Type::u32: return load<std::uint32_t>(p, swap);
    case Type::f32: return load<float>(p, swap);
    case Type::f64: return load<double>(p, swap);
  }
  return 0;
}

// A number past the range of from_chars, as strtod rounds it: an overflow to +-inf (with its
// sign), an underflow to 0 or a subnormal.
double saturated(const char* b, const char* e) {
  char buf[512];
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(e - b), sizeof buf - 1);
  std::memcpy(buf, b, n);
  buf[n] = '\0';
  return std::strtod(buf, nullptr);
}

bool parse_ascii_value(std::string_view s, Type t, double& v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (s.empty()) return false;
  if (t == Type::f32) {
    float f = 0;  // parse as float: a float written in shortest form reads back exactly
    auto r = std::from_chars(b, e, f);
    if (r.ec == std::errc::result_out_of_range && r.ptr == e) {
      // from_chars does not saturate: an overflow is +-inf (not finite), an underflow 0 or subnormal
      const double d = saturated(b, e);
      v = std::abs(d) > std::numeric_limits<float>::max() ? std::copysign(std::numeric_limits<double>::infinity(), d)
                                                          : static_cast<double>(static_cast<float>(d));
      return true;
    }
    if (r.ec != std::errc() || r.ptr != e) return false;
    v = f;
    return true;
  }
  if (t == Type::f64) {
    auto r = std::from_chars(b, e, v);
    if (r.ec == std::errc::result_out_of_range && r.ptr == e) {
      v = saturated(b, e);
      return true;
    }
    return r.ec == std::errc() && r.ptr == e;
  }
  std::int64_t i = 0;
  auto r = std::from_chars(b, e, i);
  if (r.ec != std::errc() || r.ptr != e) return false;
  std::int64_t lo = 0, hi = 0;
  switch (t) {
    case Type::i8: lo = INT8_MIN, hi = INT8_MAX; break;
    case Type::u8: lo = 0, hi = UINT8_MAX; break;
    case Type::i16: lo = INT16_MIN, hi = INT16_MAX; break;
    case Type::u16: lo = 0, hi = UINT16_MAX; break;
    case Type::i32: lo = INT32_MIN, hi = INT32_MAX; break;
    case Type::u32: lo = 0, hi = UINT32_MAX; break;
    default: break;
  }
  if (i < lo || i > hi) return false;
  v = static_cast<double>(i);
  return true;
}

std::string fmt_num(double v) { return format_double(v); }

}  // namespace

namespace {

// Reads the body of a parsed header into a cloud, in named steps: where each vertex property goes
// (map_vertex), the face element's index list (map_face), allocation bounded by the body's size
// (reserve), then the ascii or binary records, each checked when complete (finish_vertex,
// finish_face).
struct BodyReader {
  std::string_view data;
  const std::string& name;
  const PlyReadOptions& opt;
  const Header& h;
  PointCloud cloud;
  const Element* vertex = nullptr;
  std::vector<int> slot_of{};  // vertex property index -> slot, or -1
  std::array<bool, kNumSlots> present{};
  bool has_normals = false, has_labels = false;
  std::uint64_t n = 0;  // vertices
  // The face element's vertex index list, if any: property position in the element, or -1.
  const Element* face = nullptr;
  int face_prop = -1;
  std::array<double, 3> fv{};      // the first three indices of the current face
  std::vector<double> polygon{};   // opt.mesh: every index of the face
  std::array<double, kNumSlots> v{};  // the current vertex

  std::size_t body() const { return data.size() - h.body_offset; }
  void map_vertex();
  void map_face();
  void reserve();
  void finish_polygon(std::uint64_t idx);
  void finish_face(std::uint64_t idx, std::size_t count);
  void finish_vertex(std::uint64_t idx);
  void read_ascii();
  void read_binary();
};

void BodyReader::map_vertex() {
  for (const auto& e : h.elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) throw InputError(name + ": header: no element vertex");
  if (vertex->count > kMaxPlyVertices)
    throw InputError(name + ": element vertex: " + std::to_string(vertex->count) + " vertices, more than the limit of " +
                     std::to_string(kMaxPlyVertices));

  // Map vertex property index -> slot.
  slot_of.assign(vertex->props.size(), -1);
  for (std::size_t i = 0; i < vertex->props.size(); ++i) {
    const auto& p = vertex->props[i];
    for (int s = 0; s < kNumSlots; ++s) {
      if (p.name != kSlotNames[s]) continue;
      if (p.is_list) throw InputError(name + ": element vertex: property " + p.name + " is a list, expected a scalar");
      if (s == kLabel) {
        if (is_float(p.type))
          throw InputError(name + ": element vertex: property label has type " + type_name(p.type) +
                           ", expected an integer type");
      } else if (!is_float(p.type)) {
        throw InputError(name + ": element vertex: property " + p.name + " has type " + type_name(p.type) +
                         ", expected float or double");
      }
      slot_of[i] = s;
      present[s] = true;
    }
  }
  for (int s : {kX, kY, kZ})
    if (!present[s]) throw InputError(name + ": element vertex: property " + kSlotNames[s] + " missing");
  const bool any_normal = !opt.mesh && (present[kNX] || present[kNY] || present[kNZ]);
  if (any_normal || (opt.require_normals && !opt.mesh))
    for (int s : {kNX, kNY, kNZ})
      if (!present[s]) throw InputError(name + ": element vertex: property " + kSlotNames[s] + " missing");
  if (opt.require_labels && !present[kLabel])
    throw InputError(name + ": element vertex: property label missing");
  has_normals = any_normal;
  has_labels = present[kLabel] && !opt.mesh;
  n = vertex->count;
}

void BodyReader::map_face() {
  for (const auto& e : h.elements) {
    if (e.name != "face") continue;
    for (std::size_t i = 0; i < e.props.size(); ++i) {
      const auto& p = e.props[i];
      if (p.name != "vertex_indices" && p.name != "vertex_index") continue;
      if (!p.is_list) throw InputError(name + ": element face: property " + p.name + " is a scalar, expected a list");
      if (is_float(p.type))
        throw InputError(name + ": element face: property " + p.name + " has type " + type_name(p.type) +
                         ", expected an integer type");
      face = &e;
      face_prop = static_cast<int>(i);
      break;
    }
  }
  if (face && face->count > kMaxPlyFaces)
    throw InputError(name + ": element face: " + std::to_string(face->count) + " faces, more than the limit of " +
                     std::to_string(kMaxPlyFaces));
  if (face) cloud.faces.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(face->count, body() / 4)));
}

void BodyReader::reserve() {
  // Every record needs at least one byte (binary) or two characters (ascii), so a count larger
  // than the body is a truncated file; refuse before allocating.
  std::size_t min_record = h.encoding == PlyEncoding::ascii ? 2 * vertex->props.size() : 0;
  if (h.encoding != PlyEncoding::ascii)
    for (const auto& q : vertex->props) min_record += q.is_list ? type_size(q.count_type) : type_size(q.type);
  const std::size_t reserve_n =
      static_cast<std::size_t>(std::min<std::uint64_t>(n, body() / std::max<std::size_t>(min_record, 1)));
  cloud.points.reserve(reserve_n);
  if (has_normals) cloud.normals.reserve(reserve_n);
  if (has_labels) cloud.labels.reserve(reserve_n);
}

void BodyReader::finish_polygon(std::uint64_t idx) {
  for (double x : polygon)
    if (x < 0 || x >= static_cast<double>(n))
      throw InputError(name + ": face " + std::to_string(idx) + ": vertex index " +
                       std::to_string(static_cast<long long>(x)) + " out of range (" + std::to_string(n) +
                       " vertices)");
  for (std::size_t j = 1; j + 1 < polygon.size(); ++j)
    cloud.faces.push_back({static_cast<int>(polygon[0]), static_cast<int>(polygon[j]), static_cast<int>(polygon[j + 1])});
  polygon.clear();
}

void BodyReader::finish_face(std::uint64_t idx, std::size_t count) {
  if (opt.mesh) return finish_polygon(idx);
  auto where = [&] { return name + ": face " + std::to_string(idx) + ": "; };
  if (count != 3)
    throw InputError(where() + "has " + std::to_string(count) + " vertices, expected 3");
  std::array<int, 3> f{};
  for (int k = 0; k < 3; ++k) {
    if (fv[k] < 0 || fv[k] >= static_cast<double>(n))
      throw InputError(where() + "vertex index " + std::to_string(static_cast<long long>(fv[k])) +
                       " out of range (" + std::to_string(n) + " vertices)");
    f[k] = static_cast<int>(fv[k]);
  }
  for (int k = 0; k < 3; ++k)
    if (f[k] == f[(k + 1) % 3]) throw InputError(where() + "repeated vertex index " + std::to_string(f[k]));
  cloud.faces.push_back(f);
}

void BodyReader::finish_vertex(std::uint64_t idx) {
  auto where = [&] { return name + ": vertex " + std::to_string(idx) + ": "; };
  for (int s = 0; s < kNumSlots; ++s) {
    if (!present[s] || s == kLabel) continue;
    if (!std::isfinite(v[s])) throw InputError(where() + kSlotNames[s] + " is not finite (" + fmt_num(v[s]) + ")");
    if (!opt.mesh && s <= kZ && std::abs(v[s]) > kMaxPlyCoordinate)
      throw InputError(where() + kSlotNames[s] + " = " + fmt_num(v[s]) + " m is outside the range |c| <= " +
                       fmt_num(kMaxPlyCoordinate) + " m (units?)");
  }
  cloud.points.emplace_back(v[kX], v[kY], v[kZ]);
  if (has_normals) {
    const Eigen::Vector3d nrm(v[kNX], v[kNY], v[kNZ]);
    const double len = nrm.norm();
    if (!(std::abs(len - 1.0) <= 1e-4)) throw InputError(where() + "normal has length " + fmt_num(len));
    cloud.normals.push_back(nrm);
  }
  if (has_labels) {
    // A cluster index below the vertex limit (K clusters need K points), or -1: a larger one made
    // a fitting tool allocate for clusters that cannot exist (2.5 GB for 30,000,000).
    if (v[kLabel] < -1 || v[kLabel] >= static_cast<double>(kMaxPlyVertices))
      throw InputError(where() + "label " + std::to_string(static_cast<long long>(v[kLabel])) +
                       " out of range (-1, or a cluster index below " + std::to_string(kMaxPlyVertices) + ")");
    cloud.labels.push_back(static_cast<int>(v[kLabel]));
  }
}

void BodyReader::read_ascii() {
  std::size_t pos = h.body_offset;
  std::size_t line_no = h.body_line - 1;
  // Next non-blank line, or nullopt at end of data.
  auto next_line = [&]() -> std::optional<std::vector<std::string_view>> {
    while (pos < data.size()) {
      std::size_t nl = data.find('\n', pos);
      if (nl == std::string_view::npos) nl = data.size();
      std::string_view line = data.substr(pos, nl - pos);
      pos = nl + 1;
      ++line_no;
      auto tok = split_ws(line);
      if (!tok.empty()) return tok;
    }
    return std::nullopt;
  };
  for (const auto& e : h.elements) {
    const bool is_vertex = &e == vertex;
    const bool is_face = &e == face;
    for (std::uint64_t i = 0; i < e.count; ++i) {
      std::size_t face_count = 0;
      auto tok = next_line();
      if (!tok) throw InputError(name + ": " + e.name + " " + std::to_string(i) + ": truncated body (file ends after " + std::to_string(i) + " of " +
                                 std::to_string(e.count) + ")");
      std::size_t k = 0;
      auto bad = [&](const std::string& what) {
        throw InputError(name + ": line " + std::to_string(line_no) + ": " + e.name + " " + std::to_string(i) +
                         ": " + detail::printable(what));
      };
      for (std::size_t pi = 0; pi < e.props.size(); ++pi) {
        const auto& p = e.props[pi];
        std::size_t cnt = 1;
        if (p.is_list) {
          double c = 0;
          if (k >= tok->size()) bad("too few values");
          if (!parse_ascii_value((*tok)[k], p.count_type, c) || c < 0)
            bad("property " + p.name + ": bad list count '" + std::string((*tok)[k]) + "'");
          ++k;
          cnt = static_cast<std::size_t>(c);
        }
        const bool indices = is_face && static_cast<int>(pi) == face_prop;
        if (indices) face_count = cnt;
        for (std::size_t j = 0; j < cnt; ++j) {
          if (k >= tok->size()) bad("too few values");
          double x = 0;
          if (!parse_ascii_value((*tok)[k], p.type, x))
            bad("property " + p.name + ": not a valid " + type_name(p.type) + " '" + std::string((*tok)[k]) + "'");
          ++k;
          if (is_vertex && slot_of[pi] >= 0) v[slot_of[pi]] = x;
          if (indices && opt.mesh) polygon.push_back(x);
          if (indices && j < 3) fv[j] = x;
        }
      }
      if (k != tok->size())
        bad("too many values (expected " + std::to_string(k) + ", got " + std::to_string(tok->size()) + ")");
      if (is_vertex) finish_vertex(i);
      if (is_face) finish_face(i, face_count);
    }
  }
  if (next_line()) throw InputError(name + ": line " + std::to_string(line_no) + ": trailing data after the last element");
}

void BodyReader::read_binary() {
  const bool swap = (h.encoding == PlyEncoding::binary_big_endian) != (std::endian::native == std::endian::big);
  const char* p = data.data() + h.body_offset;
  const char* end = data.data() + data.size();
  for (const auto& e : h.elements) {
    const bool is_vertex = &e == vertex;
    const bool is_face = &e == face;
    bool fixed = true;
    std::size_t row = 0;
    for (const auto& q : e.props) {
      fixed = fixed && !q.is_list;
      row += type_size(q.type);
    }
    if (fixed && !is_vertex) {
      // Skip the whole element at once; a too-short body is truncated.
      const std::uint64_t avail = static_cast<std::uint64_t>(end - p);
      if (row > 0 && e.count > avail / row) {
        throw InputError(name + ": " + e.name + " " + std::to_string(avail / row) + ": truncated body (file ends after " +
                         std::to_string(avail / row) + " of " + std::to_string(e.count) + ")");
      }
      p += row * e.count;
      continue;
    }
    if (fixed && row > 0 && e.count > static_cast<std::uint64_t>(end - p) / row) {
      const std::uint64_t got = static_cast<std::uint64_t>(end - p) / row;
      throw InputError(name + ": " + e.name + " " + std::to_string(got) + ": truncated body (file ends after " +
                       std::to_string(got) + " of " + std::to_string(e.count) + ")");
    }
    for (std::uint64_t i = 0; i < e.count; ++i) {
      std::size_t face_count = 0;
      auto need = [&](std::size_t bytes) {
        if (static_cast<std::size_t>(end - p) < bytes)
          throw InputError(name + ": " + e.name + " " + std::to_string(i) + ": truncated body (file ends after " +
                           std::to_string(i) + " of " + std::to_string(e.count) + ")");
      };
      for (std::size_t pi = 0; pi < e.props.size(); ++pi) {
        const auto& q = e.props[pi];
        if (q.is_list) {
          need(type_size(q.count_type));
          const double c = load_value(p, q.count_type, swap);
          p += type_size(q.count_type);
          if (c < 0)
            throw InputError(name + ": " + e.name + " " + std::to_string(i) + ": property " + q.name +
                             ": negative list count " + fmt_num(c));
          const std::size_t bytes = static_cast<std::size_t>(c) * type_size(q.type);
          need(bytes);
          if (is_face && static_cast<int>(pi) == face_prop) {
            face_count = static_cast<std::size_t>(c);
            for (std::size_t j = 0; j < std::min<std::size_t>(face_count, 3); ++j)
              fv[j] = load_value(p + j * type_size(q.type), q.type, swap);
            if (opt.mesh)
              for (std::size_t j = 0; j < face_count; ++j) polygon.push_back(load_value(p + j * type_size(q.type), q.type, swap));
          }
          p += bytes;
          continue;
        }
        const std::size_t sz = type_size(q.type);
        need(sz);
        if (is_vertex && slot_of[pi] >= 0) v[slot_of[pi]] = load_value(p, q.type, swap);
        p += sz;
      }
      if (is_vertex) finish_vertex(i);
      if (is_face) finish_face(i, face_count);
    }
  }
  if (p != end)
    throw InputError(name + ": trailing bytes after the last element (" + std::to_string(end - p) +
                     (end - p == 1 ? " byte)" : " bytes)"));
}

}  // namespace

static PointCloud read_ply_data(std::string_view data, const std::string& name, const PlyReadOptions& opt) {
  const Header h = parse_header(data, name);
  BodyReader r{data, name, opt, h, {}};
  r.cloud.comments = h.comments;
  r.map_vertex();
  r.map_face();
  r.reserve();
  if (h.encoding == PlyEncoding::ascii)
    r.read_ascii();
  else
    r.read_binary();
  return std::move(r.cloud);
}

PointCloud read_ply(std::istream& in, const std::string& name, const PlyReadOptions& opt) {
  return read_ply_data(detail::read_stream(in, name), name, opt);
}

PointCloud read_ply(const std::string& path, const PlyReadOptions& opt) {
  const std::string data = read_all(path);
  return read_ply_data(data, display_name(path), opt);
}

namespace {

void check_cloud(const PointCloud& c, const PlyWriteOptions& opt) {
  const std::size_t n = c.points.size();
  if (!c.normals.empty() && c.normals.size() != n)
    throw std::invalid_argument("write_ply: " + std::to_string(c.normals.size()) + " normals for " +
                                std::to_string(n) + " points");
  if (!c.labels.empty() && c.labels.size() != n)
    throw std::invalid_argument("write_ply: " + std::to_string(c.labels.size()) + " labels for " +
                                std::to_string(n) + " points");
  for (std::size_t f = 0; f < c.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = c.faces[f][k];
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        throw std::invalid_argument("write_ply: face " + std::to_string(f) + ": vertex index " + std::to_string(v) +
                                    " out of range");
      if (v == c.faces[f][(k + 1) % 3])
        throw std::invalid_argument("write_ply: face " + std::to_string(f) + ": repeated vertex index " +
                                    std::to_string(v));
    }
  for (const auto& s : c.comments)
    if (s.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("write_ply: comment contains a line break");
  const double fmax = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = c.points[i];
    if (!p.allFinite()) throw std::invalid_argument("write_ply: point " + std::to_string(i) + " is not finite");
    if (opt.scalar == PlyScalar::float32 && p.cwiseAbs().maxCoeff() > fmax)
      throw std::invalid_argument("write_ply: point " + std::to_string(i) + " does not fit in a float");
    if (!c.normals.empty()) {
      const double len = c.normals[i].norm();
      if (!(std::abs(len - 1.0) <= 1e-4))
        throw std::invalid_argument("write_ply: normal " + std::to_string(i) + " has length " + format_double(len));
    }
    if (!c.labels.empty() && c.labels[i] < -1)
      throw std::invalid_argument("write_ply: label " + std::to_string(i) + " is " + std::to_string(c.labels[i]) +
                                  " (must be >= -1)");
  }
}

template <typename T>
void store(std::string& buf, T v, bool swap) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), &v, sizeof(T));
  if (swap)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  buf.append(b.data(), sizeof(T));
}

void append_ascii(std::string& buf, double v, bool as_float) {
  std::array<char, 64> tmp{};
  auto r = as_float ? std::to_chars(tmp.data(), tmp.data() + tmp.size(), static_cast<float>(v))
                    : std::to_chars(tmp.data(), tmp.data() + tmp.size(), v);
  buf.append(tmp.data(), r.ptr);
}

// Same text as std::to_string, without a temporary string per value.
void append_int(std::string& buf, int v) {
  std::array<char, 16> tmp{};
  auto r = std::to_chars(tmp.data(), tmp.data() + tmp.size(), v);
  buf.append(tmp.data(), r.ptr);
}

}  // namespace

void write_ply(std::ostream& out, const PointCloud& cloud, const PlyWriteOptions& opt) {
  check_cloud(cloud, opt);
  const bool f32 = opt.scalar == PlyScalar::float32;
  const char* st = f32 ? "float" : "double";
  std::string hdr = "ply\nformat ";
  hdr += opt.encoding == PlyEncoding::ascii                  ? "ascii"
         : opt.encoding == PlyEncoding::binary_little_endian ? "binary_little_endian"
                                                             : "binary_big_endian";
  hdr += " 1.0\n";
  for (const auto& c : cloud.comments) hdr += "comment " + c + "\n";
  hdr += "element vertex " + std::to_string(cloud.size()) + "\n";
  for (const char* nm : {"x", "y", "z"}) hdr += std::string("property ") + st + " " + nm + "\n";
  if (cloud.has_normals())
    for (const char* nm : {"nx", "ny", "nz"}) hdr += std::string("property ") + st + " " + nm + "\n";
  if (cloud.has_labels()) hdr += "property int label\n";
  if (cloud.has_faces())
    hdr += "element face " + std::to_string(cloud.faces.size()) + "\nproperty list uchar int vertex_indices\n";
  hdr += "end_header\n";
  out.write(hdr.data(), static_cast<std::streamsize>(hdr.size()));

  const bool swap = (opt.encoding == PlyEncoding::binary_big_endian) != (std::endian::native == std::endian::big);
  std::string buf;
  constexpr std::size_t kChunk = 1 << 16;
  buf.reserve(kChunk * 64);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::array<double, 6> vals{};
    std::size_t nv = 3;
    for (int k = 0; k < 3; ++k) vals[k] = cloud.points[i][k];
    if (cloud.has_normals()) {
      for (int k = 0; k < 3; ++k) vals[3 + k] = cloud.normals[i][k];
      nv = 6;
    }
    if (opt.encoding == PlyEncoding::ascii) {
      for (std::size_t k = 0; k < nv; ++k) {
        if (k) buf += ' ';
        append_ascii(buf, vals[k], f32);
      }
      if (cloud.has_labels()) {
        buf += ' ';
        append_int(buf, cloud.labels[i]);
      }
      buf += '\n';
    } else {
      for (std::size_t k = 0; k < nv; ++k) {
        if (f32)
          store<float>(buf, static_cast<float>(vals[k]), swap);
        else
          store<double>(buf, vals[k], swap);
      }
      if (cloud.has_labels()) store<std::int32_t>(buf, cloud.labels[i], swap);
    }
    if ((i + 1) % kChunk == 0) {
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    }
  }
  for (std::size_t f = 0; f < cloud.faces.size(); ++f) {
    const auto& t = cloud.faces[f];
    if (opt.encoding == PlyEncoding::ascii) {
      buf += "3";
      for (int k = 0; k < 3; ++k) {
        buf += ' ';
        append_int(buf, t[k]);
      }
      buf += '\n';
    } else {
      store<std::uint8_t>(buf, 3, swap);
      for (int k = 0; k < 3; ++k) store<std::int32_t>(buf, t[k], swap);
    }
    if ((f + 1) % kChunk == 0) {
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    }
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  if (!out) throw InputError("write_ply: write failed");
}

void write_ply(const std::string& path, const PointCloud& cloud, const PlyWriteOptions& opt,
               const std::vector<std::string>& inputs) {
  check_cloud(cloud, opt);  // before any file is touched
  write_atomic(path, [&](std::ostream& out) { write_ply(out, cloud, opt); }, inputs);
}

}  // namespace fg
