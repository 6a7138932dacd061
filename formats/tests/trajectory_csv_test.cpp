// Tests for formats/trajectory_csv.hpp.
#include "formats/trajectory_csv.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "reference_csv.hpp"

namespace fs = std::filesystem;
using fg::InputError;
using fg::Table;

namespace {

Table read_str(const std::string& text, const std::vector<std::string>& required = {}) {
  std::istringstream in(text);
  return fg::read_csv(in, "r.csv", required);
}

std::string error_of(const std::string& text, const std::vector<std::string>& required = {"t", "x", "y", "z"}) {
  try {
    read_str(text, required);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string ref_error_of(const std::string& text) {
  try {
    std::istringstream in(text);
    fg::read_reference(in, "r.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("fg_csv_test_" + std::to_string(::getpid()) + "_" + tag);
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), fs::directory_iterator()));
  }
};

const std::string kRef = "t,x,y,z\n0,0.5,0.1,0.3\n0.01,0.5,0.11,0.3\n0.02,0.5,0.12,0.3\n";

}  // namespace

TEST(Csv, ParsesFieldsAndKeepsComments) {
  const Table t = read_str("# reference from fg-scene\n#\n\n#  indented\n t , x,y ,z,extra\r\n0,1,2,3,4\r\n\n"
                           "0.5, -1e-3 ,+2,3e2,-0\n",
                           {"t", "z"});
  EXPECT_EQ(t.comments, (std::vector<std::string>{"reference from fg-scene", "", " indented"}));
  EXPECT_EQ(t.columns, (std::vector<std::string>{"t", "x", "y", "z", "extra"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0], (std::vector<double>{0, 1, 2, 3, 4}));
  EXPECT_EQ(t.rows[1], (std::vector<double>{0.5, -1e-3, 2, 300, -0.0}));
  EXPECT_EQ(t.column("z"), 3);
  EXPECT_EQ(t.column("q"), -1);
  EXPECT_TRUE(t.has("extra"));
  EXPECT_EQ(t.get("y"), (std::vector<double>{2, 2}));
  EXPECT_THROW(t.get("q"), std::invalid_argument);
}

TEST(Csv, ByteOrderMarkIsSkipped) {
  const Table t = read_str("\xEF\xBB\xBFt,x\r\n0,1\r\n", {"t"});
  EXPECT_EQ(t.columns, (std::vector<std::string>{"t", "x"}));
  EXPECT_EQ(t.rows, (std::vector<std::vector<double>>{{0, 1}}));
}

TEST(Csv, RoundTripIsBitExact) {
  std::mt19937_64 rng(99);
  Table t;
  t.columns = {"t", "x", "y", "z", "vx", "vy", "vz", "h_min"};
  t.comments = {"fghocbf filter seed 1", "", "  spaced"};
  double time = 0;
  for (int r = 0; r < 2000; ++r) {
    std::vector<double> row;
    time += std::uniform_real_distribution<double>(1e-6, 1e-2)(rng);
    row.push_back(time);
    for (std::size_t c = 1; c < t.columns.size(); ++c) {
      double d;
      do d = std::bit_cast<double>(rng());
      while (!std::isfinite(d));
      row.push_back(d);
    }
    t.rows.push_back(row);
  }
  std::ostringstream out;
  fg::write_csv(out, t);
  const Table back = read_str(out.str(), {"t"});
  EXPECT_EQ(back.columns, t.columns);
  EXPECT_EQ(back.comments, t.comments);
  ASSERT_EQ(back.rows.size(), t.rows.size());
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    for (std::size_t c = 0; c < t.columns.size(); ++c)
      ASSERT_TRUE(same_bits(back.rows[r][c], t.rows[r][c])) << r << " " << c;
  std::ostringstream again;
  fg::write_csv(again, back);
  EXPECT_EQ(again.str(), out.str());
}

TEST(Csv, WriterText) {
  Table t;
  t.columns = {"t", "x"};
  t.comments = {"made by hand", ""};
  t.rows = {{0, 0.1}, {0.5, -2e-20}};
  std::ostringstream out;
  fg::write_csv(out, t);
  EXPECT_EQ(out.str(), "# made by hand\n#\nt,x\n0,0.1\n0.5,-2e-20\n");
}

TEST(Csv, WriterRejectsBadTablesAndWritesNothing) {
  TempDir dir("bad");
  const std::string p = (dir.path / "out.csv").string();
  auto expect_invalid = [&](const Table& t, const std::string& msg) {
    try {
      fg::write_csv(p, t);
      ADD_FAILURE() << "no throw: " << msg;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), msg);
    }
    EXPECT_EQ(dir.entries(), 0u);
  };
  Table t;
  t.columns = {"t", "x"};
  t.rows = {{0, 1}, {1, 2, 3}};
  expect_invalid(t, "write_csv: row 1 has 3 values for 2 columns");
  t.rows = {{0, 1}, {1, std::nan("")}};
  expect_invalid(t, "write_csv: row 1, column 'x': not finite");
  t.rows = {{0, 1}};
  t.columns = {"t", "a,b"};
  expect_invalid(t, "write_csv: invalid column name 'a,b'");
  t.columns = {"t", "t"};
  expect_invalid(t, "write_csv: duplicate column 't'");
  t.columns = {"t", "x"};
  t.comments = {"two\nlines"};
  expect_invalid(t, "write_csv: comment contains a line break");
}

TEST(Csv, PathVersionAtomicAndRefusesInput) {
  TempDir dir("path");
  const std::string p = (dir.path / "ref.csv").string();
  {
    std::ofstream f(p);
    f << kRef;
  }
  const Table t = fg::read_csv(p, {"t"});
  const std::string out = (dir.path / "out.csv").string();
  fg::write_csv(out, t, {p});
  EXPECT_EQ(fg::read_csv(out).rows, t.rows);
  EXPECT_THROW(fg::write_csv(p, t, {p}), InputError);
  // A different spelling of the same file is still the input.
  EXPECT_THROW(fg::write_csv((dir.path / "." / "ref.csv").string(), t, {p}), InputError);
  EXPECT_EQ(dir.entries(), 2u);
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), kRef);
}

TEST(Reference, PositionsOnly) {
  std::istringstream in("# ref\nz,t,extra,y,x\n3,0,9,2,1\n6,1,9,5,4\n");
  const fg::Reference r = fg::read_reference(in, "r.csv");
  EXPECT_FALSE(r.has_velocity);
  EXPECT_EQ(r.t, (std::vector<double>{0, 1}));
  EXPECT_EQ(r.x, (std::vector<double>{1, 4}));
  EXPECT_EQ(r.y, (std::vector<double>{2, 5}));
  EXPECT_EQ(r.z, (std::vector<double>{3, 6}));
  EXPECT_TRUE(r.vx.empty());
}

// Epoch times: every step is the difference from the first time, so a 1 kHz reference at
// 1.7e9 s has the 1 ms steps of one written from 0 (to the parse's rounding, 2.4e-7 s there).
TEST(Reference, LargeTimeOffsetIsSubtractedFirst) {
  std::string text = "t,x,y,z\n";
  for (int i = 0; i < 1000; ++i) text += "1700000000." + std::to_string(1000 + i).substr(1) + ",0.5,0,0.3\n";
  std::istringstream in(text);
  const fg::Reference r = fg::read_reference(in, "epoch.csv");
  EXPECT_EQ(r.t_offset, 1700000000.0);
  EXPECT_EQ(r.t.front(), 0.0);
  for (std::size_t i = 1; i < r.t.size(); ++i) {
    EXPECT_EQ(r.t[i], std::strtod(("1700000000." + std::to_string(1000 + i).substr(1)).c_str(), nullptr) - 1700000000.0);
    EXPECT_NEAR(r.t[i] - r.t[i - 1], 1e-3, 3e-7) << i;
  }
}

TEST(Reference, WithVelocity) {
  std::istringstream in("t,x,y,z,vx,vy,vz\n0,1,2,3,0.1,0.2,0.3\n1,1,2,3,-1,-2,-3\n");
  const fg::Reference r = fg::read_reference(in, "r.csv");
  EXPECT_TRUE(r.has_velocity);
  EXPECT_EQ(r.vx, (std::vector<double>{0.1, -1}));
  EXPECT_EQ(r.vy, (std::vector<double>{0.2, -2}));
  EXPECT_EQ(r.vz, (std::vector<double>{0.3, -3}));
}

TEST(Reference, FromPath) {
  TempDir dir("ref");
  const std::string p = (dir.path / "ref.csv").string();
  {
    std::ofstream f(p);
    f << kRef;
  }
  EXPECT_EQ(fg::read_reference(p).y, (std::vector<double>{0.1, 0.11, 0.12}));
  try {
    fg::read_reference((dir.path / "none.csv").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir.path / "none.csv").string() + ": cannot open: No such file or directory");
  }
}

// ---------------------------------------------------------------------------------------------
// Malformed input: one test per kind, exact message.

TEST(CsvMalformed, EmptyFile) {
  EXPECT_EQ(error_of(""), "r.csv: empty file");
  EXPECT_EQ(error_of("# only a comment\n\n"), "r.csv: no header row");
}

TEST(CsvMalformed, NotANumber) {
  EXPECT_EQ(error_of("# c\nt,x,y,z\n0,1,2,3\n1,abc,2,3\n"), "r.csv: line 4: field 2 ('x'): not a number 'abc'");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3x\n"), "r.csv: line 2: field 4 ('z'): not a number '3x'");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,,3\n"), "r.csv: line 2: field 3 ('y'): empty");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,0x10,3\n"), "r.csv: line 2: field 3 ('y'): not a number '0x10'");
}

TEST(CsvMalformed, NaN) {
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,nan\n"), "r.csv: line 2: field 4 ('z'): not finite 'nan'");
  EXPECT_EQ(error_of("t,x,y,z\n0,-inf,2,3\n"), "r.csv: line 2: field 2 ('x'): not finite '-inf'");
  EXPECT_EQ(error_of("t,x,y,z\n0,1e400,2,3\n"), "r.csv: line 2: field 2 ('x'): not finite '1e400' (outside the range of a double)");
  EXPECT_EQ(error_of("t,x,y,z\n0,-1e400,2,3\n"), "r.csv: line 2: field 2 ('x'): not finite '-1e400' (outside the range of a double)");
  std::istringstream tiny("t,x,y,z\n0,1e-400,2,3\n1,-1e-320,2,3\n");
  const fg::Table t = fg::read_csv(tiny, "r.csv");
  EXPECT_EQ(t.rows[0][1], 0.0);
  EXPECT_LT(std::abs(t.rows[1][1]), 1e-300);
}

TEST(CsvMalformed, NonIncreasingT) {
  EXPECT_EQ(error_of("t,x,y,z\n0,0,0,0\n0.5,0,0,0\n0.5,0,0,0\n"), "r.csv: line 4: t not strictly increasing (0.5 after 0.5)");
  EXPECT_EQ(error_of("t,x,y,z\n0,0,0,0\n-0.1,0,0,0\n"), "r.csv: line 3: t not strictly increasing (-0.1 after 0)");
  // Only checked when t is required.
  EXPECT_EQ(read_str("t,x\n1,0\n0,0\n").rows.size(), 2u);
}

TEST(CsvMalformed, FieldCount) {
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2\n"), "r.csv: line 2: expected 4 fields, got 3");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3,4\n"), "r.csv: line 2: expected 4 fields, got 5");
}

TEST(CsvMalformed, MissingColumn) {
  EXPECT_EQ(error_of("t,x,y\n0,1,2\n"), "r.csv: header: missing column 'z'");
  EXPECT_EQ(ref_error_of("t,x,y,z,vx,vz\n0,0,0,0,0,0\n1,0,0,0,0,0\n"),
            "r.csv: header: missing column 'vy' (vx, vy, vz come together or not at all)");
}

TEST(CsvMalformed, BadHeader) {
  EXPECT_EQ(error_of("t,x,,z\n"), "r.csv: line 1: header column 3: empty name");
  EXPECT_EQ(error_of("t,x,x,z\n"), "r.csv: line 1: header column 3: duplicate column 'x'");
  EXPECT_EQ(error_of("t,x y,z\n"), "r.csv: line 1: header column 2: invalid name 'x y'");
}

TEST(CsvMalformed, TooFewRowsForAReference) {
  EXPECT_EQ(ref_error_of(kRef.substr(0, kRef.find("0.01"))), "r.csv: need at least 2 rows, got 1");
  EXPECT_EQ(ref_error_of("t,x,y,z\n"), "r.csv: need at least 2 rows, got 0");
}

TEST(CsvMalformed, BinaryGarbage) {
  std::mt19937 rng(3);
  std::string junk;
  for (int i = 0; i < 4096; ++i) junk += static_cast<char>(rng() & 0xff);
  junk[0] = 'q';  // not a comment
  const std::string e = error_of(junk);
  EXPECT_EQ(e.rfind("r.csv: line 1: header column ", 0), 0u) << e;
  for (char c : e) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << e;
  const std::string e2 = error_of("t,x,y,z\n" + junk);
  EXPECT_EQ(e2.rfind("r.csv: line 2: ", 0), 0u) << e2;
  for (char c : e2) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << e2;
}

TEST(CsvMalformed, RandomDamageIsAnInputErrorOrReads) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string bad = "# c\n" + kRef;
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int f = 0; f < flips; ++f) bad[rng() % bad.size()] = static_cast<char>(rng() & 0xff);
    try {
      std::istringstream in(bad);
      fg::read_reference(in, "r.csv");
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what();
    }
  }
}

namespace {

using fgtest::old_csv_text;  // the byte-for-byte reference (reference_csv.hpp)

// Every kind of double: raw bit patterns (all exponents, subnormals), trajectory-like magnitudes,
// integers, and the edge cases 0, -0, 0.1, 1e-300, the smallest subnormal, the largest double.
double any_double(std::mt19937_64& rng) {
  static const double edges[] = {0.0, -0.0, 0.1, -0.1, 1e-300, -1e-300, 1.0, -1.0, 1e22, 1e23, 123456789.0,
                                 std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min(),
                                 std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                                 -std::numeric_limits<double>::max(), 2.2250738585072009e-308};
  switch (rng() % 5) {
    case 0: {
      double v;
      do v = std::bit_cast<double>(rng()); while (!std::isfinite(v));
      return v;
    }
    case 1: return edges[rng() % std::size(edges)];
    case 2: return static_cast<double>(static_cast<std::int64_t>(rng() % 2000001) - 1000000);
    default: return std::uniform_real_distribution<double>(-1, 1)(rng) * std::pow(10.0, static_cast<int>(rng() % 9) - 6);
  }
}

Table random_table(std::mt19937_64& rng, std::size_t nrow, std::size_t ncol) {
  Table t;
  t.comments = {"fghocbf filter seed 7", ""};
  for (std::size_t c = 0; c < ncol; ++c) t.columns.push_back("c" + std::to_string(c));
  t.rows.assign(nrow, std::vector<double>(ncol));
  for (auto& r : t.rows)
    for (auto& v : r) v = any_double(rng);
  return t;
}

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

// The fast writer is byte-identical to the old one on random trajectories, through both the
// stream and the path version, including tables far larger than one output chunk and rows wider
// than one chunk; and what it writes reads back bit-exactly.
TEST(CsvWriterSpeedRewrite, ByteIdenticalToOldFormattingOnRandomTables) {
  std::mt19937_64 rng(515);
  TempDir dir("bytes");
  const std::vector<std::pair<std::size_t, std::size_t>> shapes = {
      {0, 1}, {1, 1}, {3, 13}, {10000, 13}, {2500, 32}, {1, 20000}, {40, 1}};
  for (const auto& [nrow, ncol] : shapes) {
    const Table t = random_table(rng, nrow, ncol);
    const std::string want = old_csv_text(t);
    std::ostringstream os(std::ios::binary);
    fg::write_csv(os, t);
    ASSERT_EQ(os.str(), want) << nrow << " x " << ncol;
    const fs::path p = dir.path / "out.csv";
    fg::write_csv(p.string(), t);
    ASSERT_EQ(file_text(p), want) << nrow << " x " << ncol;
    if (nrow == 0) continue;
    const Table back = read_str(want);
    ASSERT_EQ(back.rows.size(), nrow);
    for (std::size_t r = 0; r < nrow; ++r)
      for (std::size_t c = 0; c < ncol; ++c) ASSERT_TRUE(same_bits(back.rows[r][c], t.rows[r][c])) << r << "," << c;
  }
}

// A table rejected by the writer leaves the stream untouched even when the bad value is far past
// the first output chunk (the check runs before anything is written).
TEST(CsvWriterSpeedRewrite, LateBadValueWritesNothing) {
  std::mt19937_64 rng(516);
  Table t = random_table(rng, 20000, 13);
  t.rows[19999][12] = std::numeric_limits<double>::quiet_NaN();
  std::ostringstream os;
  EXPECT_THROW(fg::write_csv(os, t), std::invalid_argument);
  EXPECT_TRUE(os.str().empty());
  t.rows[19999].pop_back();
  EXPECT_THROW(fg::write_csv(os, t), std::invalid_argument);
  EXPECT_TRUE(os.str().empty());
}

// Rows, columns and values per table are bounded; a row with far too many fields is
// reported without splitting it whole.
TEST(CsvMalformed, WorkBounds) {
  std::string rows = "t\n";
  rows.reserve(16'000'000);
  for (std::size_t i = 0; i <= fg::kMaxCsvRows; ++i) rows += "1\n";
  EXPECT_EQ(error_of(rows, {}), "r.csv: line 1000002: more than the limit of 1000000 rows");
  std::string wide;
  for (int i = 0; i < 100001; ++i) wide += (i ? ",c" : "c") + std::to_string(i);
  EXPECT_EQ(error_of(wide + "\n", {}), "r.csv: line 1: header: more than the limit of 100000 columns");
  EXPECT_EQ(error_of("t,x,y,z\n0,1,2,3" + std::string(100000, ',') + "\n"), "r.csv: line 2: expected 4 fields, got 100004");
}
