// Envelope JSON reader and writer (formats/README.md "Envelope: JSON").
#include "formats/envelope_json.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <climits>
#include <cmath>
#include <istream>
#include <iterator>
#include <ostream>
#include <set>
#include <stdexcept>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "detail.hpp"

namespace fg {
namespace {

using json = nlohmann::json;

constexpr const char* kFormat = "fghocbf.envelope";
constexpr long kVersion = 1;
constexpr int kMaxDepth = 64;

const std::set<std::string> kTopKeys = {"format", "version", "units", "method",
                                        "alpha", "superellipsoids", "total_volume"};
const std::set<std::string> kRecordKeys = {"center", "rotation", "semi_axes", "exponent", "points", "volume"};

const char* kind(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "an integer";
    case json::value_t::number_float: return "a number";
    default: return "an invalid value";
  }
}

struct Reader {
  const std::string& name;

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(name + ": " + where + ": " + what);
  }

  const json& member(const json& obj, const std::string& where, const std::string& key) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(where.empty() ? key : where, where.empty() ? "missing" : "missing key '" + key + "'");
    return *it;
  }

  double number(const json& j, const std::string& where) const {
    if (!j.is_number()) fail(where, std::string("must be a number, got ") + kind(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(where, "must be finite, got " + format_double(v));
    return v;
  }

  std::string string(const json& j, const std::string& where) const {
    if (!j.is_string()) fail(where, std::string("must be a string, got ") + kind(j));
    return j.get<std::string>();
  }

  Eigen::Vector3d vec3(const json& j, const std::string& where) const {
    if (!j.is_array()) fail(where, std::string("must be an array of 3 numbers, got ") + kind(j));
    if (j.size() != 3) fail(where, "must have 3 elements, got " + std::to_string(j.size()));
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = number(j[i], where + "[" + std::to_string(i) + "]");
    return v;
  }

  EnvelopeRecord record(const json& j, const std::string& where) const {
    if (!j.is_object()) fail(where, std::string("must be an object, got ") + kind(j));
    EnvelopeRecord r;
    r.center = vec3(member(j, where, "center"), where + ".center");

    const json& rot = member(j, where, "rotation");
    const std::string rw = where + ".rotation";
    if (!rot.is_array()) fail(rw, std::string("must be a list of 3 rows, got ") + kind(rot));
    if (rot.size() != 3) fail(rw, "must have 3 rows, got " + std::to_string(rot.size()));
    for (int i = 0; i < 3; ++i) r.rotation.row(i) = vec3(rot[i], rw + "[" + std::to_string(i) + "]").transpose();
    // Columns are the local axes (eq. 18): R must be a proper rotation.
    const double orth = (r.rotation.transpose() * r.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(orth <= 1e-6)) fail(rw, "not orthonormal (max |R^T R - I| = " + format_double(orth) + ")");
    const double det = r.rotation.determinant();
    if (!(std::abs(det - 1.0) <= 1e-6)) fail(rw, "determinant is " + format_double(det) + ", must be +1");

    const std::string sw = where + ".semi_axes";
    r.semi_axes = vec3(member(j, where, "semi_axes"), sw);
    for (int i = 0; i < 3; ++i)
      if (!(r.semi_axes[i] > 0))
        fail(sw + "[" + std::to_string(i) + "]", "must be > 0, got " + format_double(r.semi_axes[i]));

    r.exponent = number(member(j, where, "exponent"), where + ".exponent");
    if (!(r.exponent >= 1)) fail(where + ".exponent", "must be >= 1, got " + format_double(r.exponent));

    // points and volume are fg-fit's; a hand-written envelope may leave them out (formats/README.md):
    // then points is 0 and volume the closed form.
    if (auto pi = j.find("points"); pi != j.end()) {
      const json& pts = *pi;
      if (!pts.is_number_integer()) fail(where + ".points", std::string("must be an integer, got ") + kind(pts));
      if (pts.is_number_unsigned() ? pts.get<std::uint64_t>() > static_cast<std::uint64_t>(LONG_MAX)
                                   : pts.get<std::int64_t>() < 0)
        fail(where + ".points", "must be >= 0, got " + pts.dump());
      r.points = pts.get<long>();
    }
    if (auto vi = j.find("volume"); vi != j.end()) {
      r.volume = number(*vi, where + ".volume");
      if (!(r.volume >= 0)) fail(where + ".volume", "must be >= 0, got " + format_double(r.volume));
    } else {
      r.volume = superellipsoid_volume(r.semi_axes[0], r.semi_axes[1], r.semi_axes[2], r.exponent);
    }

    for (auto it = j.begin(); it != j.end(); ++it)
      if (!kRecordKeys.count(it.key())) r.extra[it.key()] = it.value();
    return r;
  }

  EnvelopeFile file(const json& j) const {
    if (!j.is_object()) fail("top level", std::string("must be an object, got ") + kind(j));
    auto fit = j.find("format");
    if (fit == j.end()) throw InputError(name + ": not an fghocbf envelope (no 'format' key)");
    if (!fit->is_string() || fit->get<std::string>() != kFormat)
      throw InputError(name + ": not an fghocbf envelope (format " +
                       detail::printable(fit->is_string() ? "'" + fit->get<std::string>() + "'" : fit->dump()) + ")");
    const json& ver = member(j, "", "version");
    if (!ver.is_number_integer()) fail("version", std::string("must be an integer, got ") + kind(ver));
    // nlohmann stores non-negative integers as unsigned
    if ((ver.is_number_unsigned() && ver.get<std::uint64_t>() > static_cast<std::uint64_t>(kVersion)) ||
        (!ver.is_number_unsigned() && ver.get<std::int64_t>() > kVersion))
      fail("version", ver.dump() + " is newer than this reader (" + std::to_string(kVersion) + ")");
    if (ver.get<std::int64_t>() < 1) fail("version", "must be >= 1, got " + ver.dump());

    EnvelopeFile env;
    // Only what a reader needs is required (a hand-written list of obstacles): units defaults to
    // "m" (any other value is refused), method to "hand-made", total_volume to the sum.
    if (j.contains("units")) env.units = string(j["units"], "units");
    if (env.units != "m") fail("units", "must be \"m\", got \"" + detail::printable(env.units) + "\"");
    env.method = j.contains("method") ? string(j["method"], "method") : "hand-made";
    auto al = j.find("alpha");
    env.has_alpha = al != j.end() && !al->is_null();
    if (env.has_alpha) env.alpha = number(*al, "alpha");

    const json& se = member(j, "", "superellipsoids");
    if (!se.is_array()) fail("superellipsoids", std::string("must be an array, got ") + kind(se));
    if (se.empty()) fail("superellipsoids", "must not be empty");
    if (se.size() > kMaxSuperellipsoids)
      fail("superellipsoids", std::to_string(se.size()) + " entries, more than the limit of " +
                                  std::to_string(kMaxSuperellipsoids));
    for (std::size_t i = 0; i < se.size(); ++i)
      env.superellipsoids.push_back(record(se[i], "superellipsoids[" + std::to_string(i) + "]"));

    if (j.contains("total_volume")) {
      env.total_volume = number(j["total_volume"], "total_volume");
      if (!(env.total_volume >= 0)) fail("total_volume", "must be >= 0, got " + format_double(env.total_volume));
    } else {
      env.total_volume = 0.0;
      for (const EnvelopeRecord& r : env.superellipsoids) env.total_volume += r.volume;
    }

    for (auto it = j.begin(); it != j.end(); ++it)
      if (!kTopKeys.count(it.key())) env.extra[it.key()] = it.value();
    return env;
  }
};

EnvelopeFile read_envelope_text(const std::string& text, const std::string& name) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(name + ": empty file");
  json j;
  try {
    // Deep nesting would overflow the stack when the value is copied or printed.
    j = json::parse(text, [&](int depth, json::parse_event_t, json&) {
      if (depth > kMaxDepth)
        throw InputError(name + ": invalid JSON: nested deeper than " + std::to_string(kMaxDepth) + " levels");
      return true;
    });
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const std::string key = "parse error at ";
    const auto at = what.find(key);
    if (at != std::string::npos) what = what.substr(at + key.size());
    // "line L, column C: syntax error ..." -> "line L, column C: invalid JSON: syntax error ..."
    const auto colon = what.find(": ");
    if (colon != std::string::npos) what = what.substr(0, colon) + ": invalid JSON: " + what.substr(colon + 2);
    else what = "invalid JSON: " + what;
    throw InputError(name + ": " + detail::printable(what));
  } catch (const json::exception& e) {
    // e.g. out_of_range 406 "number overflow parsing '1e400'": no position given
    std::string what = e.what();
    const auto close = what.find("] ");
    if (close != std::string::npos) what = what.substr(close + 2);
    throw InputError(name + ": invalid JSON: " + detail::printable(what));
  }
  return Reader{name}.file(j);
}

// Pretty printer: 2-space indent, objects one key per line, arrays of scalars (and arrays of
// such arrays, e.g. rotation rows) on one line. Scalars use nlohmann's dump, which writes
// doubles in shortest round-trip form.
template <typename J>
bool is_flat(const J& j) {
  if (!j.is_array()) return !j.is_object();
  for (const auto& e : j)
    if (e.is_object() || (e.is_array() && !std::all_of(e.begin(), e.end(), [](const J& x) { return x.is_primitive(); })))
      return false;
  return true;
}

void emit(std::string& out, const nlohmann::ordered_json& j, int indent);

void emit_any(std::string& out, const nlohmann::ordered_json& j, int indent) {
  if (j.is_object() && !j.empty()) {
    emit(out, j, indent);
    return;
  }
  if (j.is_array() && !j.empty()) {
    if (is_flat(j)) {
      out += '[';
      bool first = true;
      for (const auto& e : j) {
        if (!first) out += ", ";
        first = false;
        emit_any(out, e, indent);
      }
      out += ']';
      return;
    }
    out += "[\n";
    bool first = true;
    for (const auto& e : j) {
      if (!first) out += ",\n";
      first = false;
      out.append(indent + 2, ' ');
      emit_any(out, e, indent + 2);
    }
    out += '\n';
    out.append(indent, ' ');
    out += ']';
    return;
  }
  out += j.dump(-1, ' ', false, json::error_handler_t::replace);  // text from a file may not be UTF-8
}

void emit(std::string& out, const nlohmann::ordered_json& obj, int indent) {
  out += "{\n";
  bool first = true;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!first) out += ",\n";
    first = false;
    out.append(indent + 2, ' ');
    out += json(it.key()).dump(-1, ' ', false, json::error_handler_t::replace);
    out += ": ";
    emit_any(out, it.value(), indent + 2);
  }
  out += '\n';
  out.append(indent, ' ');
  out += '}';
}

void check_finite(double v, const std::string& where) {
  if (!std::isfinite(v)) throw std::invalid_argument("write_envelope: " + where + " is not finite");
}

nlohmann::ordered_json to_ordered(const json& j) {
  return nlohmann::ordered_json::parse(j.dump(-1, ' ', false, json::error_handler_t::replace));
}

nlohmann::ordered_json build(const EnvelopeFile& env) {
  using ojson = nlohmann::ordered_json;
  if (!env.extra.is_object()) throw std::invalid_argument("write_envelope: extra must be a JSON object");
  ojson top = ojson::object();
  top["format"] = kFormat;
  top["version"] = kVersion;
  top["units"] = env.units;
  top["method"] = env.method;
  if (env.has_alpha) {
    check_finite(env.alpha, "alpha");
    top["alpha"] = env.alpha;
  }
  ojson list = ojson::array();
  for (std::size_t i = 0; i < env.superellipsoids.size(); ++i) {
    const auto& r = env.superellipsoids[i];
    const std::string where = "superellipsoids[" + std::to_string(i) + "]";
    if (!r.extra.is_object()) throw std::invalid_argument("write_envelope: " + where + ".extra must be a JSON object");
    ojson o = ojson::object();
    auto v3 = [&](const Eigen::Vector3d& v, const std::string& what) {
      ojson a = ojson::array();
      for (int k = 0; k < 3; ++k) {
        check_finite(v[k], where + "." + what);
        a.push_back(v[k]);
      }
      return a;
    };
    o["center"] = v3(r.center, "center");
    ojson rot = ojson::array();
    for (int k = 0; k < 3; ++k) rot.push_back(v3(r.rotation.row(k).transpose(), "rotation"));
    o["rotation"] = rot;
    o["semi_axes"] = v3(r.semi_axes, "semi_axes");
    check_finite(r.exponent, where + ".exponent");
    o["exponent"] = r.exponent;
    if (r.points < 0) throw std::invalid_argument("write_envelope: " + where + ".points is negative");
    o["points"] = r.points;
    check_finite(r.volume, where + ".volume");
    o["volume"] = r.volume;
    for (auto it = r.extra.begin(); it != r.extra.end(); ++it) {
      if (kRecordKeys.count(it.key()))
        throw std::invalid_argument("write_envelope: " + where + ".extra repeats the key '" + it.key() + "'");
      o[it.key()] = to_ordered(it.value());
    }
    list.push_back(o);
  }
  top["superellipsoids"] = list;
  check_finite(env.total_volume, "total_volume");
  top["total_volume"] = env.total_volume;
  for (auto it = env.extra.begin(); it != env.extra.end(); ++it) {
    if (kTopKeys.count(it.key()))
      throw std::invalid_argument("write_envelope: extra repeats the key '" + it.key() + "'");
    top[it.key()] = to_ordered(it.value());
  }
  return top;
}

// The text of env; throws std::invalid_argument unless it reads back (the writer never writes a
// file that the reader rejects).
std::string envelope_text(const EnvelopeFile& env) {
  std::string text;
  emit(text, build(env), 0);
  text += '\n';
  try {
    read_envelope_text(text, "write_envelope");
  } catch (const InputError& e) {
    throw std::invalid_argument(e.what());
  }
  return text;
}

}  // namespace

EnvelopeFile read_envelope(std::istream& in, const std::string& name) {
  const std::string text = detail::read_stream(in, name, kMaxEnvelopeBytes);
  return read_envelope_text(text, name);
}

EnvelopeFile read_envelope(const std::string& path) { return read_envelope_text(read_all(path, kMaxEnvelopeBytes), display_name(path)); }

void write_envelope(std::ostream& out, const EnvelopeFile& env) {
  const std::string text = envelope_text(env);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) throw InputError("write_envelope: write failed");
}

void write_envelope(const std::string& path, const EnvelopeFile& env, const std::vector<std::string>& inputs) {
  const std::string text = envelope_text(env);  // throws before any file is touched
  write_atomic(path, [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); }, inputs);
}

SuperEllipsoid superellipsoid_from_record(const EnvelopeRecord& r) {
  SuperEllipsoid s;
  s.center = r.center;
  s.rotation = r.rotation;
  s.semi_axes = r.semi_axes;
  s.exponent = r.exponent;
  return s;
}

EnvelopeRecord to_record(const SuperEllipsoid& s, long points) {
  EnvelopeRecord r;
  r.center = s.center;
  r.rotation = s.rotation;
  r.semi_axes = s.semi_axes;
  r.exponent = s.exponent;
  r.points = points;
  r.volume = s.volume();
  return r;
}

std::vector<SuperEllipsoid> superellipsoids_of(const EnvelopeFile& env) {
  std::vector<SuperEllipsoid> out;
  out.reserve(env.superellipsoids.size());
  for (const EnvelopeRecord& r : env.superellipsoids) out.push_back(superellipsoid_from_record(r));
  return out;
}

}  // namespace fg
