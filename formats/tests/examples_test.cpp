// The examples of formats/README.md (files in testdata/formats/): they read to the values shown,
// write back byte for byte, appear verbatim in the README, and the README's error messages are
// the ones the readers give for the edits it describes.
#include <gtest/gtest.h>

#include <functional>
#include <sstream>

#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"
#include "formats/trajectory_csv.hpp"

namespace {

std::string source(const std::string& rel) { return fg::read_all(std::string(FG_SOURCE_DIR) + "/" + rel); }

std::string edit(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  EXPECT_NE(i, std::string::npos) << from;
  if (i == std::string::npos) return s;
  return s.replace(i, from.size(), to);
}

std::string message(const std::function<void(std::istream&)>& read, const std::string& text) {
  std::istringstream in(text);
  try {
    read(in);
  } catch (const fg::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

void expect_documented(const std::string& readme, const std::string& msg) {
  EXPECT_NE(readme.find("`error: " + msg + "`"), std::string::npos) << "README lacks: error: " << msg;
}

}  // namespace

TEST(Examples, TinyPly) {
  const std::string text = source("testdata/formats/tiny.ply");
  std::istringstream in(text);
  const fg::PointCloud c = fg::read_ply(in, "tiny.ply", {.require_labels = true});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[1], Eigen::Vector3d(0.51, 0.1, 0.28));
  EXPECT_EQ(c.normals[2], Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(c.labels, (std::vector<int>{0, 0, -1}));
  std::ostringstream out;
  fg::write_ply(out, c, {fg::PlyEncoding::ascii, fg::PlyScalar::float64});
  EXPECT_EQ(out.str(), text);
  EXPECT_NE(source("formats/README.md").find("```\n" + text + "```\n"), std::string::npos);
}

TEST(Examples, OneEnvelope) {
  const std::string text = source("testdata/formats/one.json");
  std::istringstream in(text);
  const fg::EnvelopeFile env = fg::read_envelope(in, "one.json");
  ASSERT_EQ(env.superellipsoids.size(), 1u);
  EXPECT_EQ(env.superellipsoids[0].semi_axes, Eigen::Vector3d(0.04, 0.02, 0.004));
  EXPECT_EQ(env.superellipsoids[0].points, 3124);
  EXPECT_EQ(env.extra.at("provenance").at("note"), "hand-written example for formats/README.md");
  std::ostringstream out;
  fg::write_envelope(out, env);
  EXPECT_EQ(out.str(), text);
  EXPECT_NE(source("formats/README.md").find("```json\n" + text + "```\n"), std::string::npos);
}

TEST(Examples, ReferenceCsv) {
  const std::string text = source("testdata/formats/reference.csv");
  std::istringstream in(text);
  const fg::Reference ref = fg::read_reference(in, "reference.csv");
  EXPECT_EQ(ref.t, (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(ref.x, (std::vector<double>{0.4, 0.425, 0.45}));
  EXPECT_FALSE(ref.has_velocity);
  std::istringstream in2(text);
  std::ostringstream out;
  fg::write_csv(out, fg::read_csv(in2, "reference.csv"));
  EXPECT_EQ(out.str(), text);
  EXPECT_NE(source("formats/README.md").find("```\n" + text + "```\n"), std::string::npos);
}

TEST(Examples, ReadmeErrorMessagesAreTheReadersOwn) {
  const std::string readme = source("formats/README.md");
  const std::string ply = source("testdata/formats/tiny.ply");
  const std::string env = source("testdata/formats/one.json");
  const std::string csv = source("testdata/formats/reference.csv");
  auto P = [](std::istream& in) { fg::read_ply(in, "cloud.ply"); };
  auto E = [](std::istream& in) { fg::read_envelope(in, "envelope.json"); };
  auto R = [](std::istream& in) { fg::read_reference(in, "reference.csv"); };

  const std::vector<std::pair<std::string, std::string>> ply_cases = {
      {"", "cloud.ply: empty file"},
      {"solid blade\n", "cloud.ply: not a PLY file (missing 'ply' magic)"},
      {edit(ply, "format ascii", "format binary_middle_endian"),
       "cloud.ply: header line 2: unsupported format 'binary_middle_endian'"},
      {edit(ply, "ascii 1.0", "ascii 2.0"), "cloud.ply: header line 2: unsupported PLY version '2.0'"},
      {edit(ply, "vertex 3", "vertex -3"), "cloud.ply: header line 4: bad count '-3' for element vertex"},
      {edit(ply, "end_header\n", ""), "cloud.ply: header line 12: unknown keyword '0.5'"},
      {ply.substr(0, ply.find("end_header")), "cloud.ply: header: missing end_header"},
      {edit(ply, "property double nx\n", ""), "cloud.ply: element vertex: property nx missing"},
      {edit(ply, "double x", "int x"), "cloud.ply: element vertex: property x has type int, expected float or double"},
      {edit(ply, "int label", "float label"),
       "cloud.ply: element vertex: property label has type float, expected an integer type"},
      {edit(ply, "0.51 0.1 0.28 0 0 1", "0.51 0.1 0.28 0 0 0"), "cloud.ply: vertex 1: normal has length 0"},
      {edit(ply, "0.51 0.1 0.28 0 0 1", "0.51 0.1 0.28 0 0 0.5"), "cloud.ply: vertex 1: normal has length 0.5"},
      {edit(ply, "0.51 0.1", "0.51 nan"), "cloud.ply: vertex 1: y is not finite (nan)"},
      {edit(ply, "1 -1", "1 -2"), "cloud.ply: vertex 2: label -2 out of range (-1, or a cluster index below 5000000)"},
      {edit(ply, "0.51 0.1", "0.51 abc"), "cloud.ply: line 14: vertex 1: property y: not a valid double 'abc'"},
      {edit(ply, "0.51 0.1 0.28 0 0 1 0", "0.51 0.1 0.28 0 0 1"), "cloud.ply: line 14: vertex 1: too few values"},
      {edit(ply, "0.5 0.11 0.28 0 0 1 -1\n", ""), "cloud.ply: vertex 2: truncated body (file ends after 2 of 3)"},
      {ply + "0 0 0 0 0 1 0\n", "cloud.ply: line 16: trailing data after the last element"},
  };
  for (const auto& [text, msg] : ply_cases) {
    EXPECT_EQ(message(P, text), msg);
    expect_documented(readme, msg);
  }
  {  // binary trailing byte
    std::istringstream in(ply);
    std::ostringstream out;
    fg::write_ply(out, fg::read_ply(in, "x"));
    const std::string msg = "cloud.ply: trailing bytes after the last element (1 byte)";
    EXPECT_EQ(message(P, out.str() + "\n"), msg);
    expect_documented(readme, msg);
  }

  const std::vector<std::pair<std::string, std::string>> env_cases = {
      {"", "envelope.json: empty file"},
      {edit(env, "\"alpha\": 0.37,", "\"alpha\": 0.37"),
       "envelope.json: line 7, column 19: invalid JSON: syntax error while parsing object - unexpected string "
       "literal; expected '}'"},
      {edit(env, "fghocbf.envelope", "geojson"), "envelope.json: not an fghocbf envelope (format 'geojson')"},
      {edit(env, "\"version\": 1", "\"version\": 2"), "envelope.json: version: 2 is newer than this reader (1)"},
      {edit(env, "\"version\": 1", "\"version\": 1.5"), "envelope.json: version: must be an integer, got a number"},
      {edit(env, "\"units\": \"m\"", "\"units\": \"mm\""), "envelope.json: units: must be \"m\", got \"mm\""},
      {edit(env, "\"total_volume\": 2.0742359525716434e-05", "\"total_volume\": -1"),
       "envelope.json: total_volume: must be >= 0, got -1"},
      {edit(env, "\"center\"", "\"centre\""), "envelope.json: superellipsoids[0]: missing key 'center'"},
      {edit(env, "[0.04, 0.02, 0.004]", "[0.04, -0.02, 0.004]"),
       "envelope.json: superellipsoids[0].semi_axes[1]: must be > 0, got -0.02"},
      {edit(env, "[0.5, 0.1, 0.28]", "[1, 2]"), "envelope.json: superellipsoids[0].center: must have 3 elements, got 2"},
      {edit(env, "[0.0, 1.0, 0.0]", "[0.0, -1.0, 0.0]"),
       "envelope.json: superellipsoids[0].rotation: determinant is -1, must be +1"},
      {edit(env, "[0.0, 1.0, 0.0]", "[0.0, 1.1, 0.0]"),
       "envelope.json: superellipsoids[0].rotation: not orthonormal (max |R^T R - I| = 0.2100000000000002)"},
      {edit(env, "\"exponent\": 2.0", "\"exponent\": 0.5"),
       "envelope.json: superellipsoids[0].exponent: must be >= 1, got 0.5"},
      {edit(env, "3124", "3124.5"), "envelope.json: superellipsoids[0].points: must be an integer, got a number"},
      {edit(env, "0.28", "1e400"), "envelope.json: invalid JSON: number overflow parsing '1e400'"},
  };
  for (const auto& [text, msg] : env_cases) {
    EXPECT_EQ(message(E, text), msg);
    if (msg.find('|') == std::string::npos) {
      expect_documented(readme, msg);
    } else {  // a table cell escapes '|'
      std::string esc;
      for (char c : msg) esc += (c == '|') ? std::string("\\|") : std::string(1, c);
      expect_documented(readme, esc);
    }
  }
  {
    const std::string msg = "envelope.json: superellipsoids: must not be empty";
    nlohmann::json j = nlohmann::json::parse(env);
    j["superellipsoids"] = nlohmann::json::array();
    EXPECT_EQ(message(E, j.dump()), msg);
    expect_documented(readme, msg);
  }

  const std::vector<std::pair<std::string, std::string>> csv_cases = {
      {"", "reference.csv: empty file"},
      {"# nothing\n", "reference.csv: no header row"},
      {edit(csv, "t,x,y,z", "t,x,y"), "reference.csv: header: missing column 'z'"},
      {edit(csv, "t,x,y,z", "t,x,x,z"), "reference.csv: line 2: header column 3: duplicate column 'x'"},
      {"t,x,y,z,vx\n0,0,0,0,0\n1,0,0,0,0\n", "reference.csv: header: missing column 'vy' (vx, vy, vz come together or not at all)"},
      {edit(csv, "0.5,0.425", "0.5,abc"), "reference.csv: line 4: field 2 ('x'): not a number 'abc'"},
      {edit(csv, "0.5,0.425,0.1,0.35", "0.5,0.425,0.1,inf"), "reference.csv: line 4: field 4 ('z'): not finite 'inf'"},
      {edit(csv, "0.5,0.425,0.1,0.35", "0.5,0.425,0.1"), "reference.csv: line 4: expected 4 fields, got 3"},
      {edit(csv, "1,0.45", "0.5,0.45"), "reference.csv: line 5: t not strictly increasing (0.5 after 0.5)"},
      {csv.substr(0, csv.find("0.5,")), "reference.csv: need at least 2 rows, got 1"},
  };
  for (const auto& [text, msg] : csv_cases) {
    EXPECT_EQ(message(R, text), msg);
    expect_documented(readme, msg);
  }
}
