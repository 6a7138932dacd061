// A cloud's or envelope's source mesh and placement (formats/mesh_source.hpp).
#include "formats/mesh_source.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg {

void validate_placement(const Placement& p, const std::string& what) {
  if (!(std::isfinite(p.scale) && p.scale > 0.0))
    throw InputError(what + ": scale must be a positive finite number, got " + format_double(p.scale));
  if (!p.transform.allFinite()) throw InputError(what + ": non-finite entry");
  const Eigen::Matrix3d r = p.transform.topLeftCorner<3, 3>();
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6)
    throw InputError(what + ": not rigid: rotation part not orthonormal (max |R^T R - I| = " +
                     format_double(off) + "; scaling is --scale's job, and it is uniform)");
  if (r.determinant() < 0)
    throw InputError(what + ": not rigid: rotation part is a reflection (determinant < 0)");
  if (p.transform.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw InputError(what + ": not rigid: last row must be 0 0 0 1");
}

Eigen::Matrix4d transform_from_numbers(const std::vector<double>& v, const std::string& what) {
  if (v.size() != 12 && v.size() != 16)
    throw InputError(what + ": expected 12 or 16 numbers (row-major 3 x 4 or 4 x 4), got " +
                     std::to_string(v.size()));
  Placement p;
  for (std::size_t i = 0; i < v.size(); ++i) p.transform(Eigen::Index(i / 4), Eigen::Index(i % 4)) = v[i];
  validate_placement(p, what);
  return p.transform;
}

bool same_placement(const Placement& a, const Placement& b) {
  if (!(std::abs(a.scale - b.scale) <= 1e-9 * std::max(a.scale, b.scale))) return false;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      if (!(std::abs(a.transform(i, j) - b.transform(i, j)) <= 1e-9)) return false;
    const double t = std::max(std::abs(a.transform(i, 3)), std::abs(b.transform(i, 3)));
    if (!(std::abs(a.transform(i, 3) - b.transform(i, 3)) <= 1e-9 * (1.0 + t))) return false;
  }
  return true;
}

std::string placement_text(const Placement& p) {
  std::string s = "scale " + format_double(p.scale);
  if (p.transform == Eigen::Matrix4d::Identity()) return s + ", no transform";
  s += ", transform [";
  for (int i = 0; i < 3; ++i) {
    s += i ? ", [" : "[";
    for (int j = 0; j < 4; ++j) s += (j ? ", " : "") + format_double(p.transform(i, j));
    s += "]";
  }
  return s + "]";
}

namespace {

const std::string kPrefix = "fghocbf source ";

bool is_hex64(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

}  // namespace

std::string source_comment(const MeshSource& s) {
  std::string line = kPrefix + "scale " + format_double(s.placement.scale) + " transform";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) line += " " + format_double(s.placement.transform(i, j));
  if (s.sha256) line += " sha256 " + *s.sha256;
  std::string name = s.mesh;
  for (char& c : name)
    if (!(c >= 0x20 && c < 0x7f)) c = '?';
  return line + " mesh " + name;
}

std::optional<MeshSource> read_source_comment(const std::vector<std::string>& comments,
                                              const std::string& name) {
  for (const std::string& l : comments) {
    if (l.rfind(kPrefix, 0) != 0) continue;
    auto bad = [&](const std::string& what) -> InputError {
      return InputError(name + ": comment '" + printable(l, 120) + "': " + what);
    };
    std::istringstream in(l.substr(kPrefix.size()));
    MeshSource s;
    std::string key, word;
    if (!(in >> key) || key != "scale" || !(in >> word)) throw bad("expected 'scale S'");
    const std::optional<double> sc = parse_double(word);
    if (!sc) throw bad("scale: not a number '" + printable(word, 40) + "'");
    s.placement.scale = *sc;
    if (!(in >> key) || key != "transform") throw bad("expected 'transform' and 12 numbers");
    for (int i = 0; i < 12; ++i) {
      const std::optional<double> v = (in >> word) ? parse_double(word) : std::nullopt;
      if (!v) throw bad("transform: expected 12 numbers");
      s.placement.transform(i / 4, i % 4) = *v;
    }
    if (!(in >> key)) throw bad("expected 'mesh NAME'");
    if (key == "sha256") {
      if (!(in >> word) || !is_hex64(word)) throw bad("sha256: expected 64 hex digits");
      s.sha256 = word;
      if (!(in >> key)) throw bad("expected 'mesh NAME'");
    }
    if (key != "mesh") throw bad("expected 'mesh NAME', got '" + printable(key, 40) + "'");
    std::getline(in >> std::ws, s.mesh);
    validate_placement(s.placement, name + ": comment 'fghocbf source': placement");
    return s;
  }
  return std::nullopt;
}

nlohmann::json source_json(const MeshSource& s) {
  nlohmann::json j = nlohmann::json::object();
  j["mesh"] = s.mesh;
  if (s.sha256) j["sha256"] = *s.sha256;
  j["scale"] = s.placement.scale;
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) {
    nlohmann::json r = nlohmann::json::array();
    for (int k = 0; k < 4; ++k) r.push_back(s.placement.transform(i, k));
    rows.push_back(r);
  }
  j["transform"] = rows;
  return j;
}

std::optional<MeshSource> read_source_json(const nlohmann::json& extra, const std::string& name) {
  if (!extra.is_object()) return std::nullopt;
  auto it = extra.find("source");
  if (it == extra.end()) return std::nullopt;
  const nlohmann::json& j = *it;
  auto bad = [&](const std::string& where, const std::string& what) -> InputError {
    return InputError(name + ": source" + where + ": " + what);
  };
  if (!j.is_object()) throw bad("", "must be an object");
  MeshSource s;
  auto m = j.find("mesh");
  if (m == j.end() || !m->is_string()) throw bad(".mesh", "must be a string");
  s.mesh = m->get<std::string>();
  if (auto h = j.find("sha256"); h != j.end()) {
    if (!h->is_string() || !is_hex64(h->get<std::string>()))
      throw bad(".sha256", "must be 64 lower-case hex digits");
    s.sha256 = h->get<std::string>();
  }
  auto sc = j.find("scale");
  if (sc == j.end() || !sc->is_number()) throw bad(".scale", "must be a number");
  s.placement.scale = sc->get<double>();
  auto t = j.find("transform");
  if (t == j.end() || !t->is_array() || t->size() != 4)
    throw bad(".transform", "must be a list of 4 rows of 4 numbers");
  for (int i = 0; i < 4; ++i) {
    const nlohmann::json& r = (*t)[std::size_t(i)];
    if (!r.is_array() || r.size() != 4)
      throw bad(".transform[" + std::to_string(i) + "]", "must be 4 numbers");
    for (int k = 0; k < 4; ++k) {
      if (!r[std::size_t(k)].is_number())
        throw bad(".transform[" + std::to_string(i) + "]", "must be 4 numbers");
      s.placement.transform(i, k) = r[std::size_t(k)].get<double>();
    }
  }
  validate_placement(s.placement, name + ": source");
  return s;
}

}  // namespace fg
