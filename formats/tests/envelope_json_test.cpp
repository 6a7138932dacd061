// Tests for formats/envelope_json.hpp.
#include "formats/envelope_json.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fs = std::filesystem;
using fg::EnvelopeFile;
using fg::EnvelopeRecord;
using fg::InputError;
using nlohmann::json;

namespace {

// The example of formats/README.md "Envelope: JSON", verbatim.
const char* kContractExample = R"({
  "format": "fghocbf.envelope",
  "version": 1,
  "units": "m",
  "method": "fg-normal-kmeans",
  "alpha": 0.37,
  "superellipsoids": [
    {
      "center": [0.50, 0.10, 0.28],
      "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
      "semi_axes": [0.040, 0.020, 0.004],
      "exponent": 2,
      "points": 3124,
      "volume": 1.5e-5
    }
  ],
  "total_volume": 4.1e-5
}
)";

EnvelopeFile read_str(const std::string& text) {
  std::istringstream in(text);
  return fg::read_envelope(in, "e.json");
}

std::string error_of(const std::string& text) {
  try {
    read_str(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The contract example with one change applied to its parsed JSON.
std::string edited(const std::function<void(json&)>& edit) {
  json j = json::parse(kContractExample);
  edit(j);
  return j.dump();
}

std::string error_after(const std::function<void(json&)>& edit) { return error_of(edited(edit)); }

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

double random_double(std::mt19937_64& rng) {
  while (true) {
    const double d = std::bit_cast<double>(rng());
    if (std::isfinite(d)) return d;
  }
}

EnvelopeFile random_envelope(unsigned seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), pos(1e-4, 0.2), ex(1, 6);
  EnvelopeFile env;
  env.alpha = std::uniform_real_distribution<double>(0, 1)(rng);
  env.method = "fg-normal-kmeans";
  env.total_volume = 0;
  for (int i = 0; i < count; ++i) {
    EnvelopeRecord r;
    r.center = {u(rng), u(rng), u(rng)};
    r.rotation = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    r.semi_axes = {pos(rng), pos(rng), pos(rng)};
    r.exponent = (i == 0) ? 1.0 : ex(rng);
    r.points = static_cast<long>(rng() % 100000);
    r.volume = pos(rng) * 1e-3;
    env.total_volume += r.volume;
    if (i == 1) r.extra["thickness"] = 0.0025;
    env.superellipsoids.push_back(r);
  }
  env.extra["provenance"] = {{"tool", "fg-fit"}, {"seed", 1}, {"inputs", {"cloud.ply"}}};
  env.extra["timings"] = {{"fit_s", 0.125}};
  return env;
}

void expect_same(const EnvelopeFile& a, const EnvelopeFile& b) {
  EXPECT_EQ(a.units, b.units);
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.has_alpha, b.has_alpha);
  if (a.has_alpha) {
    EXPECT_TRUE(same_bits(a.alpha, b.alpha));
  }
  EXPECT_TRUE(same_bits(a.total_volume, b.total_volume));
  EXPECT_EQ(a.extra, b.extra);
  ASSERT_EQ(a.superellipsoids.size(), b.superellipsoids.size());
  for (std::size_t i = 0; i < a.superellipsoids.size(); ++i) {
    const auto& p = a.superellipsoids[i];
    const auto& q = b.superellipsoids[i];
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(same_bits(p.center[k], q.center[k]));
      EXPECT_TRUE(same_bits(p.semi_axes[k], q.semi_axes[k]));
      for (int m = 0; m < 3; ++m) EXPECT_TRUE(same_bits(p.rotation(k, m), q.rotation(k, m)));
    }
    EXPECT_TRUE(same_bits(p.exponent, q.exponent));
    EXPECT_EQ(p.points, q.points);
    EXPECT_TRUE(same_bits(p.volume, q.volume));
    EXPECT_EQ(p.extra, q.extra);
  }
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("fg_env_test_" + std::to_string(::getpid()) + "_" + tag);
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), fs::directory_iterator()));
  }
};

}  // namespace

// Between records and SuperEllipsoid (formats owns the conversion; geometry knows no files).
TEST(Envelope, RecordRoundTrip) {
  fg::SuperEllipsoid s;
  s.center = {0.1, -0.2, 0.3};
  s.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  s.semi_axes = {0.04, 0.02, 0.005};
  s.exponent = 1.7;
  const fg::EnvelopeRecord r = fg::to_record(s, 12);
  EXPECT_EQ(r.points, 12);
  EXPECT_DOUBLE_EQ(r.volume, s.volume());
  const fg::SuperEllipsoid t = fg::superellipsoid_from_record(r);
  EXPECT_EQ(t.center, s.center);
  EXPECT_EQ(t.rotation, s.rotation);
  EXPECT_EQ(t.semi_axes, s.semi_axes);
  EXPECT_EQ(t.exponent, s.exponent);
  fg::EnvelopeFile f;
  f.superellipsoids = {r, r};
  EXPECT_EQ(fg::superellipsoids_of(f).size(), 2u);
}

// A hand-written envelope (a user listing obstacles) needs only format, version and each
// super-ellipsoid's center, rotation, semi_axes and exponent (formats/README.md: points and volume are
// fg-fit's; only the keys a reader needs are required).
TEST(Envelope, HandWrittenNeedsOnlyTheGeometry) {
  const std::string text = R"({"format": "fghocbf.envelope", "version": 1, "superellipsoids": [
    {"center": [0.5, 0, 0.3], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "semi_axes": [0.04, 0.03, 0.005], "exponent": 2},
    {"center": [0.5, 0.2, 0.3], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "semi_axes": [0.04, 0.03, 0.005], "exponent": 1, "points": 7}]})";
  std::istringstream in(text);
  const fg::EnvelopeFile e = fg::read_envelope(in, "hand.json");
  ASSERT_EQ(e.superellipsoids.size(), 2u);
  EXPECT_EQ(e.units, "m");
  EXPECT_EQ(e.method, "hand-made");
  EXPECT_EQ(e.superellipsoids[0].points, 0);
  EXPECT_EQ(e.superellipsoids[1].points, 7);
  EXPECT_DOUBLE_EQ(e.superellipsoids[0].volume, fg::superellipsoid_volume(0.04, 0.03, 0.005, 2));
  EXPECT_DOUBLE_EQ(e.superellipsoids[1].volume, 4.0 / 3.0 * M_PI * 0.04 * 0.03 * 0.005);
  EXPECT_DOUBLE_EQ(e.total_volume, e.superellipsoids[0].volume + e.superellipsoids[1].volume);
}

TEST(Envelope, ReadsTheContractExample) {
  const EnvelopeFile env = read_str(kContractExample);
  EXPECT_EQ(env.units, "m");
  EXPECT_EQ(env.method, "fg-normal-kmeans");
  EXPECT_TRUE(env.has_alpha);
  EXPECT_EQ(env.alpha, 0.37);
  ASSERT_EQ(env.superellipsoids.size(), 1u);
  const auto& r = env.superellipsoids[0];
  EXPECT_EQ(r.center, Eigen::Vector3d(0.5, 0.1, 0.28));
  EXPECT_EQ(r.rotation, Eigen::Matrix3d::Identity());
  EXPECT_EQ(r.semi_axes, Eigen::Vector3d(0.04, 0.02, 0.004));
  EXPECT_EQ(r.exponent, 2.0);
  EXPECT_EQ(r.points, 3124);
  EXPECT_EQ(r.volume, 1.5e-5);
  EXPECT_EQ(env.total_volume, 4.1e-5);
  EXPECT_TRUE(env.extra.empty());
  EXPECT_TRUE(r.extra.empty());
}

TEST(Envelope, RotationRowsAndColumns) {
  // A rotation by 90 degrees about z: its columns (local axes) are y, -x, z in world coordinates.
  const std::string text = edited([](json& j) {
    j["superellipsoids"][0]["rotation"] = {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
  });
  const auto r = read_str(text).superellipsoids[0].rotation;
  EXPECT_EQ(r.col(0), Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(r.col(1), Eigen::Vector3d(-1, 0, 0));
  EXPECT_EQ(r.row(0), Eigen::RowVector3d(0, -1, 0));
  // Written back as the same rows.
  std::ostringstream out;
  fg::write_envelope(out, read_str(text));
  EXPECT_NE(out.str().find("\"rotation\": [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]"), std::string::npos)
      << out.str();
}

TEST(Envelope, RoundTripIsBitExactAndKeepsUnknownKeys) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const EnvelopeFile env = random_envelope(seed, 1 + static_cast<int>(seed % 7));
    std::stringstream ss;
    fg::write_envelope(ss, env);
    const std::string first = ss.str();
    const EnvelopeFile back = read_str(first);
    expect_same(env, back);
    std::ostringstream again;
    fg::write_envelope(again, back);
    EXPECT_EQ(again.str(), first);  // stable: reading and writing changes nothing
  }
}

TEST(Envelope, WriterLayout) {
  EnvelopeFile env = read_str(kContractExample);
  env.extra["zz_note"] = "last";
  env.extra["aa_note"] = 1;
  std::ostringstream out;
  fg::write_envelope(out, env);
  const std::string expect = R"({
  "format": "fghocbf.envelope",
  "version": 1,
  "units": "m",
  "method": "fg-normal-kmeans",
  "alpha": 0.37,
  "superellipsoids": [
    {
      "center": [0.5, 0.1, 0.28],
      "rotation": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
      "semi_axes": [0.04, 0.02, 0.004],
      "exponent": 2.0,
      "points": 3124,
      "volume": 1.5e-05
    }
  ],
  "total_volume": 4.1e-05,
  "aa_note": 1,
  "zz_note": "last"
}
)";
  EXPECT_EQ(out.str(), expect);
}

TEST(Envelope, AlphaIsOptional) {
  EnvelopeFile env = read_str(edited([](json& j) { j.erase("alpha"); }));
  EXPECT_FALSE(env.has_alpha);
  std::ostringstream out;
  fg::write_envelope(out, env);
  EXPECT_EQ(out.str().find("alpha"), std::string::npos);
  EXPECT_FALSE(read_str(out.str()).has_alpha);
}

// nlohmann's dump is the writer's number form: check that it reads back to the same double.
TEST(Envelope, NlohmannDumpRoundTripsRandomDoubles) {
  std::mt19937_64 rng(12345);
  for (int i = 0; i < 100000; ++i) {
    const double d = random_double(rng);
    const std::string s = json(d).dump();
    const double back = json::parse(s).get<double>();
    ASSERT_TRUE(same_bits(d, back)) << s;
    // And to the same double as the shortest form of format_double (an independent printer).
    ASSERT_EQ(std::strtod(fg::format_double(d).c_str(), nullptr), back);
  }
  for (double d : {0.0, -0.0, 1e-320, std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
                   std::numeric_limits<double>::denorm_min(), 0.1, 1.0 / 3}) {
    ASSERT_TRUE(same_bits(json::parse(json(d).dump()).get<double>(), d)) << d;
  }
}

TEST(Envelope, PathVersionAtomicAndRefusesInput) {
  TempDir dir("path");
  const std::string p = (dir.path / "env.json").string();
  const EnvelopeFile env = random_envelope(3, 3);
  fg::write_envelope(p, env);
  expect_same(env, fg::read_envelope(p));
  EXPECT_EQ(dir.entries(), 1u);
  EXPECT_THROW(fg::write_envelope(p, env, {p}), InputError);
  expect_same(env, fg::read_envelope(p));
}

TEST(Envelope, WriterRejectsWhatTheReaderWouldRejectAndWritesNothing) {
  TempDir dir("bad");
  const std::string p = (dir.path / "env.json").string();
  auto expect_invalid = [&](const std::function<void(EnvelopeFile&)>& edit, const std::string& msg) {
    EnvelopeFile env = random_envelope(5, 2);
    edit(env);
    try {
      fg::write_envelope(p, env);
      ADD_FAILURE() << "no throw for " << msg;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), msg);
    }
    EXPECT_EQ(dir.entries(), 0u);
  };
  expect_invalid([](EnvelopeFile& e) { e.superellipsoids[1].semi_axes[1] = -0.1; },
                 "write_envelope: superellipsoids[1].semi_axes[1]: must be > 0, got -0.1");
  expect_invalid([](EnvelopeFile& e) { e.superellipsoids[0].exponent = 0.5; },
                 "write_envelope: superellipsoids[0].exponent: must be >= 1, got 0.5");
  expect_invalid([](EnvelopeFile& e) { e.superellipsoids[0].center[2] = std::nan(""); },
                 "write_envelope: superellipsoids[0].center is not finite");
  expect_invalid([](EnvelopeFile& e) { e.superellipsoids.clear(); },
                 "write_envelope: superellipsoids: must not be empty");
  expect_invalid([](EnvelopeFile& e) { e.superellipsoids[0].points = -1; },
                 "write_envelope: superellipsoids[0].points is negative");
  expect_invalid([](EnvelopeFile& e) { e.extra["version"] = 2; }, "write_envelope: extra repeats the key 'version'");
  expect_invalid([](EnvelopeFile& e) { e.superellipsoids[0].extra["center"] = 2; },
                 "write_envelope: superellipsoids[0].extra repeats the key 'center'");
  expect_invalid([](EnvelopeFile& e) { e.units = "mm"; }, "write_envelope: units: must be \"m\", got \"mm\"");
}

// ---------------------------------------------------------------------------------------------
// Malformed input: one test per kind, exact message.

TEST(EnvelopeMalformed, EmptyFile) {
  EXPECT_EQ(error_of(""), "e.json: empty file");
  EXPECT_EQ(error_of(" \n\t\n"), "e.json: empty file");
}

TEST(EnvelopeMalformed, BinaryGarbage) {
  std::mt19937 rng(7);
  std::string junk;
  for (int i = 0; i < 2048; ++i) junk += static_cast<char>(rng() & 0xff);
  const std::string e = error_of(junk);
  EXPECT_EQ(e.rfind("e.json: line 1, column 1: invalid JSON: syntax error", 0), 0u) << e;
  for (char c : e) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << e;
}

TEST(EnvelopeMalformed, InvalidJson) {
  EXPECT_EQ(error_of("{\n  \"format\": \"fghocbf.envelope\",\n  \"version\": 1,\n}"),
            "e.json: line 4, column 1: invalid JSON: syntax error while parsing object key - unexpected '}'; "
            "expected string literal");
  EXPECT_EQ(error_of("[1, 2]"), "e.json: top level: must be an object, got an array");
}

TEST(EnvelopeMalformed, WrongFormatName) {
  EXPECT_EQ(error_after([](json& j) { j["format"] = "geojson"; }), "e.json: not an fghocbf envelope (format 'geojson')");
  EXPECT_EQ(error_after([](json& j) { j["format"] = 1; }), "e.json: not an fghocbf envelope (format 1)");
  EXPECT_EQ(error_after([](json& j) { j.erase("format"); }), "e.json: not an fghocbf envelope (no 'format' key)");
}

TEST(EnvelopeMalformed, UnknownVersion) {
  EXPECT_EQ(error_after([](json& j) { j["version"] = 2; }), "e.json: version: 2 is newer than this reader (1)");
  EXPECT_EQ(error_after([](json& j) { j["version"] = 0; }), "e.json: version: must be >= 1, got 0");
  EXPECT_EQ(error_after([](json& j) { j["version"] = -3; }), "e.json: version: must be >= 1, got -3");
  EXPECT_EQ(error_after([](json& j) { j["version"] = 1.5; }), "e.json: version: must be an integer, got a number");
  EXPECT_EQ(error_after([](json& j) { j["version"] = "1"; }), "e.json: version: must be an integer, got a string");
  EXPECT_EQ(error_after([](json& j) { j.erase("version"); }), "e.json: version: missing");
}

TEST(EnvelopeMalformed, TopLevelFields) {
  EXPECT_EQ(error_after([](json& j) { j["units"] = "mm"; }), "e.json: units: must be \"m\", got \"mm\"");
  EXPECT_EQ(error_after([](json& j) { j["units"] = "mm"; }), "e.json: units: must be \"m\", got \"mm\"");
  EXPECT_EQ(error_after([](json& j) { j["method"] = 3; }), "e.json: method: must be a string, got an integer");
  EXPECT_EQ(error_after([](json& j) { j["alpha"] = "high"; }), "e.json: alpha: must be a number, got a string");
  EXPECT_EQ(error_after([](json& j) { j["superellipsoids"] = json::array(); }),
            "e.json: superellipsoids: must not be empty");
  EXPECT_EQ(error_after([](json& j) { j["superellipsoids"] = json::object(); }),
            "e.json: superellipsoids: must be an array, got an object");
  EXPECT_EQ(error_after([](json& j) { j.erase("superellipsoids"); }), "e.json: superellipsoids: missing");
  EXPECT_EQ(error_after([](json& j) { j["total_volume"] = -1; }), "e.json: total_volume: must be >= 0, got -1");
  EXPECT_EQ(error_after([](json& j) { j["total_volume"] = -1; }), "e.json: total_volume: must be >= 0, got -1");
}

TEST(EnvelopeMalformed, RecordFields) {
  auto rec = [](const std::function<void(json&)>& f) {
    return error_after([&](json& j) {
      j["superellipsoids"].push_back(j["superellipsoids"][0]);
      j["superellipsoids"].push_back(j["superellipsoids"][0]);
      f(j["superellipsoids"][2]);
    });
  };
  EXPECT_EQ(rec([](json& r) { r["semi_axes"][1] = -0.1; }),
            "e.json: superellipsoids[2].semi_axes[1]: must be > 0, got -0.1");
  EXPECT_EQ(rec([](json& r) { r["semi_axes"][0] = 0; }), "e.json: superellipsoids[2].semi_axes[0]: must be > 0, got 0");
  EXPECT_EQ(rec([](json& r) { r["center"] = {1, 2}; }), "e.json: superellipsoids[2].center: must have 3 elements, got 2");
  EXPECT_EQ(rec([](json& r) { r["center"][1] = "x"; }),
            "e.json: superellipsoids[2].center[1]: must be a number, got a string");
  EXPECT_EQ(rec([](json& r) { r["center"][1] = nullptr; }),
            "e.json: superellipsoids[2].center[1]: must be a number, got null");
  EXPECT_EQ(rec([](json& r) { r["center"] = 5; }),
            "e.json: superellipsoids[2].center: must be an array of 3 numbers, got an integer");
  EXPECT_EQ(rec([](json& r) { r.erase("center"); }), "e.json: superellipsoids[2]: missing key 'center'");
  EXPECT_EQ(rec([](json& r) { r["rotation"] = {{1, 0, 0}, {0, 1, 0}}; }),
            "e.json: superellipsoids[2].rotation: must have 3 rows, got 2");
  EXPECT_EQ(rec([](json& r) { r["rotation"][2] = {0, 0}; }),
            "e.json: superellipsoids[2].rotation[2]: must have 3 elements, got 2");
  EXPECT_EQ(rec([](json& r) { r["rotation"][0][0] = 1.01; }),
            "e.json: superellipsoids[2].rotation: not orthonormal (max |R^T R - I| = " +
                fg::format_double(1.01 * 1.01 - 1) + ")");
  EXPECT_EQ(rec([](json& r) { r["rotation"][2][2] = -1; }),
            "e.json: superellipsoids[2].rotation: determinant is -1, must be +1");
  EXPECT_EQ(rec([](json& r) { r["exponent"] = 0.5; }), "e.json: superellipsoids[2].exponent: must be >= 1, got 0.5");
  EXPECT_EQ(rec([](json& r) { r["exponent"] = true; }),
            "e.json: superellipsoids[2].exponent: must be a number, got a boolean");
  EXPECT_EQ(rec([](json& r) { r["points"] = -1; }), "e.json: superellipsoids[2].points: must be >= 0, got -1");
  EXPECT_EQ(rec([](json& r) { r["points"] = 12.5; }),
            "e.json: superellipsoids[2].points: must be an integer, got a number");
  EXPECT_EQ(rec([](json& r) { r["volume"] = -1e-9; }), "e.json: superellipsoids[2].volume: must be >= 0, got -1e-09");
  EXPECT_EQ(rec([](json& r) { r["volume"] = -1; }), "e.json: superellipsoids[2].volume: must be >= 0, got -1");
  EXPECT_EQ(error_after([](json& j) { j["superellipsoids"][0] = 3; }),
            "e.json: superellipsoids[0]: must be an object, got an integer");
}

TEST(EnvelopeMalformed, NonFiniteNumbers) {
  // JSON has no NaN; an overflowing literal is the way a non-finite number gets in.
  std::string text = kContractExample;
  text.replace(text.find("0.28"), 4, "1e400");
  EXPECT_EQ(error_of(text), "e.json: invalid JSON: number overflow parsing '1e400'");
  std::string nan_text = kContractExample;
  nan_text.replace(nan_text.find("0.37"), 4, "NaN");
  const std::string e = error_of(nan_text);
  EXPECT_EQ(e.rfind("e.json: line 6, column ", 0), 0u) << e;
  EXPECT_NE(e.find(": invalid JSON: syntax error"), std::string::npos) << e;
}

TEST(EnvelopeMalformed, EveryTruncationAndRandomDamage) {
  std::ostringstream out;
  fg::write_envelope(out, random_envelope(9, 2));
  const std::string good = out.str();
  for (std::size_t len = 0; len + 1 < good.size(); ++len)  // the last byte is the final newline
    EXPECT_THROW(read_str(good.substr(0, len)), InputError) << "length " << len;
  std::mt19937 rng(6);
  for (int trial = 0; trial < 2000; ++trial) {
    std::string bad = good;
    bad[rng() % bad.size()] = static_cast<char>(rng() & 0xff);
    try {
      read_str(bad);
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what();
    }
  }
}

TEST(EnvelopeMalformed, DeepNesting) {
  std::string text = kContractExample;
  const std::string deep = "\"deep\": " + std::string(100000, '[') + std::string(100000, ']') + ",\n  \"format\"";
  text.replace(text.find("\"format\""), 8, deep);
  EXPECT_EQ(error_of(text), "e.json: invalid JSON: nested deeper than 64 levels");
  // 60 levels are fine, and kept.
  text = kContractExample;
  text.replace(text.find("\"format\""), 8, "\"deep\": " + std::string(60, '[') + std::string(60, ']') + ",\n  \"format\"");
  EXPECT_EQ(read_str(text).extra.at("deep").dump(), std::string(60, '[') + std::string(60, ']'));
}

// At most kMaxSuperellipsoids entries (20,000 identical ones hung verification).
TEST(EnvelopeMalformed, TooManySuperellipsoids) {
  const std::string se = R"({"center": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "semi_axes": [1, 1, 1], "exponent": 1})";
  auto env = [&](std::size_t n) {
    std::string s = R"({"format": "fghocbf.envelope", "version": 1, "superellipsoids": [)";
    for (std::size_t i = 0; i < n; ++i) s += (i ? "," : "") + se;
    return s + "]}";
  };
  EXPECT_EQ(read_str(env(fg::kMaxSuperellipsoids)).superellipsoids.size(), fg::kMaxSuperellipsoids);
  EXPECT_EQ(error_of(env(fg::kMaxSuperellipsoids + 1)), "e.json: superellipsoids: 1001 entries, more than the limit of 1000");
}
