// Trajectory CSV reader and writer (formats/README.md "Trajectory: CSV").
#include "formats/trajectory_csv.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <istream>
#include <iterator>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string_view>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "detail.hpp"

namespace fg {

int Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<double> Table::get(const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw std::invalid_argument("Table::get: no column '" + name + "'");
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r.at(static_cast<std::size_t>(c)));
  return out;
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// At most max_fields + 1 fields: the caller reports a line with more, without splitting all of it.
std::vector<std::string_view> split_commas(std::string_view line, std::size_t max_fields) {
  std::vector<std::string_view> out;
  std::size_t b = 0;
  while (true) {
    if (out.size() > max_fields) return out;
    const std::size_t c = line.find(',', b);
    if (c == std::string_view::npos) {
      out.push_back(trim(line.substr(b)));
      return out;
    }
    out.push_back(trim(line.substr(b, c - b)));
    b = c + 1;
  }
}

std::string quote(std::string_view s) { return "'" + detail::printable(s, 40) + "'"; }

bool valid_name(std::string_view s) {
  for (unsigned char ch : s)
    if (ch < 0x21 || ch >= 0x7f || ch == '"' || ch == '\'') return false;
  return true;
}

Table read_csv_text(std::string_view text, const std::string& name, const std::vector<std::string>& required) {
  Table table;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  auto next = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    line = text.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = nl + 1;
    ++line_no;
    return true;
  };
  auto at_line = [&](const std::string& what) {
    return InputError(name + ": line " + std::to_string(line_no) + ": " + what);
  };

  if (text.empty()) throw InputError(name + ": empty file");
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;  // UTF-8 byte order mark (spreadsheet exports)
  std::string_view line;
  bool have_header = false;
  while (next(line)) {
    if (trim(line).empty()) continue;
    if (line[0] == '#') {
      std::string_view c = line.substr(1);
      if (!c.empty() && c[0] == ' ') c.remove_prefix(1);
      table.comments.emplace_back(c);
      continue;
    }
    const auto fields = split_commas(line, kMaxCsvColumns);
    if (fields.size() > kMaxCsvColumns)
      throw at_line("header: more than the limit of " + std::to_string(kMaxCsvColumns) + " columns");
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string where = "header column " + std::to_string(i + 1) + ": ";
      if (fields[i].empty()) throw at_line(where + "empty name");
      if (!valid_name(fields[i])) throw at_line(where + "invalid name " + quote(fields[i]));
      for (std::size_t j = 0; j < i; ++j)
        if (fields[j] == fields[i]) throw at_line(where + "duplicate column " + quote(fields[i]));
      table.columns.emplace_back(fields[i]);
    }
    have_header = true;
    break;
  }
  if (!have_header) throw InputError(name + ": no header row");
  for (const auto& r : required)
    if (!table.has(r)) throw InputError(name + ": header: missing column '" + r + "'");

  const int t_col = [&] {
    for (const auto& r : required)
      if (r == "t") return table.column("t");
    return -1;
  }();
  const std::size_t ncol = table.columns.size();
  while (next(line)) {
    if (trim(line).empty() || line[0] == '#') continue;
    if (table.rows.size() >= kMaxCsvRows)
      throw at_line("more than the limit of " + std::to_string(kMaxCsvRows) + " rows");
    if ((table.rows.size() + 1) * ncol > kMaxCsvCells)
      throw at_line("more than the limit of " + std::to_string(kMaxCsvCells) + " values (rows x columns)");
    const auto fields = split_commas(line, ncol);
    if (fields.size() != ncol)
      throw at_line("expected " + std::to_string(ncol) + " fields, got " +
                    std::to_string(fields.size() > ncol ? std::count(line.begin(), line.end(), ',') + 1
                                                         : static_cast<std::ptrdiff_t>(fields.size())));
    std::vector<double> row(ncol);
    for (std::size_t i = 0; i < ncol; ++i) {
      // Built only on error: a string per field cost as much as parsing the number.
      auto where = [&] { return "field " + std::to_string(i + 1) + " ('" + table.columns[i] + "'): "; };
      std::string_view f = fields[i];
      if (f.empty()) throw at_line(where() + "empty");
      std::string_view num = f;
      if (num[0] == '+') num.remove_prefix(1);
      double v = 0;
      const auto r = std::from_chars(num.data(), num.data() + num.size(), v);
      if (r.ptr != num.data() + num.size() || num.empty() ||
          (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
        throw at_line(where() + "not a number " + quote(f));
      if (r.ec == std::errc::result_out_of_range) {  // from_chars does not round: strtod does
        const std::string text(num);
        v = std::strtod(text.c_str(), nullptr);
        if (!std::isfinite(v)) throw at_line(where() + "not finite " + quote(f) + " (outside the range of a double)");
      }
      if (!std::isfinite(v)) throw at_line(where() + "not finite " + quote(f));
      row[i] = v;
    }
    if (t_col >= 0 && !table.rows.empty()) {
      const double prev = table.rows.back()[static_cast<std::size_t>(t_col)];
      const double cur = row[static_cast<std::size_t>(t_col)];
      if (!(cur > prev))
        throw at_line("t not strictly increasing (" + format_double(cur) + " after " + format_double(prev) + ")");
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

// The target column: integers 0..1e6; the rows of each k >= 1 consecutive and at one position.
static void read_targets(const std::vector<double>& col, Reference& ref, const std::string& name) {
  ref.target.resize(col.size());
  std::vector<std::size_t> last;  // per target: its last row + 1 (0: not seen)
  for (std::size_t i = 0; i < col.size(); ++i) {
    const double v = col[i];
    const std::string row = name + ": row " + std::to_string(i + 1) + ": ";
    if (!(v >= 0.0 && v <= 1e6) || v != std::floor(v))
      throw InputError(row + "target must be an integer in 0..1000000, got " + format_double(v));
    const int k = static_cast<int>(v);
    ref.target[i] = k;
    if (k == 0) continue;
    if (last.size() <= static_cast<std::size_t>(k)) last.resize(static_cast<std::size_t>(k) + 1, 0);
    std::size_t& l = last[static_cast<std::size_t>(k)];
    if (l != 0 && l != i)
      throw InputError(row + "target " + std::to_string(k) + " again after other rows (its rows must be consecutive)");
    if (l != 0 && (ref.x[i] != ref.x[i - 1] || ref.y[i] != ref.y[i - 1] || ref.z[i] != ref.z[i - 1]))
      throw InputError(row + "target " + std::to_string(k) + " moves (the rows of a target are one position: its dwell)");
    l = i + 1;
  }
}

// Three optional columns that come together or not at all (vx, vy, vz; ax, ay, az): false when
// none is there.
static bool read_triple(const Table& table, const std::array<const char*, 3>& c, std::vector<double>& a,
                        std::vector<double>& b, std::vector<double>& d, const std::string& name) {
  if (!table.has(c[0]) && !table.has(c[1]) && !table.has(c[2])) return false;
  for (const char* k : c)
    if (!table.has(k))
      throw InputError(name + ": header: missing column '" + k + "' (" + c[0] + ", " + c[1] + ", " + c[2] +
                       " come together or not at all)");
  a = table.get(c[0]);
  b = table.get(c[1]);
  d = table.get(c[2]);
  return true;
}

Reference to_reference(const Table& table, const std::string& name) {
  Reference ref;
  if (table.rows.size() < 2)
    throw InputError(name + ": need at least 2 rows, got " + std::to_string(table.rows.size()));
  // Times relative to the first row: differences of epoch-sized times (1.7e9 s) lose digits, a
  // difference from the first time before any other is exact (Sterbenz) for the parsed values.
  ref.t = table.get("t");
  ref.t_offset = ref.t.front();
  for (double& t : ref.t) t -= ref.t_offset;
  ref.x = table.get("x");
  ref.y = table.get("y");
  ref.z = table.get("z");
  ref.has_velocity = read_triple(table, {"vx", "vy", "vz"}, ref.vx, ref.vy, ref.vz, name);
  if (table.has("target")) read_targets(table.get("target"), ref, name);
  ref.has_axis = read_triple(table, {"ax", "ay", "az"}, ref.ax, ref.ay, ref.az, name);
  if (ref.has_axis) {
    for (std::size_t i = 0; i < ref.ax.size(); ++i) {
      const double l = std::sqrt(ref.ax[i] * ref.ax[i] + ref.ay[i] * ref.ay[i] + ref.az[i] * ref.az[i]);
      if (!(std::abs(l - 1.0) <= 1e-3))
        throw InputError(name + ": row " + std::to_string(i + 1) + ": tool axis (ax, ay, az) has length " +
                         format_double(l) + ", expected a unit vector");
    }
  }
  return ref;
}

const std::vector<std::string> kReferenceColumns = {"t", "x", "y", "z"};

// Throws std::invalid_argument unless table can be written; called before anything is written.
void check_table(const Table& table) {
  for (const auto& c : table.comments)
    if (c.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("write_csv: comment contains a line break");
  if (table.columns.empty()) throw std::invalid_argument("write_csv: no columns");
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    const auto& c = table.columns[i];
    if (c.empty() || !valid_name(c) || c.find(',') != std::string::npos || c[0] == '#')
      throw std::invalid_argument("write_csv: invalid column name '" + c + "'");
    for (std::size_t j = 0; j < i; ++j)
      if (table.columns[j] == c) throw std::invalid_argument("write_csv: duplicate column '" + c + "'");
  }
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    if (row.size() != table.columns.size())
      throw std::invalid_argument("write_csv: row " + std::to_string(r) + " has " + std::to_string(row.size()) +
                                  " values for " + std::to_string(table.columns.size()) + " columns");
    for (std::size_t i = 0; i < row.size(); ++i)
      if (!std::isfinite(row[i]))
        throw std::invalid_argument("write_csv: row " + std::to_string(r) + ", column '" + table.columns[i] +
                                    "': not finite");
  }
}

// Longest shortest-round-trip text of a double ("-2.2250738585072014e-308") plus its comma.
constexpr std::size_t kMaxField = 25;
constexpr std::size_t kChunk = 1 << 18;

// Streams the checked table to `sink(const char*, size)` in chunks of about kChunk bytes. Numbers
// go straight from std::to_chars (the same shortest form as format_double) into one reused buffer:
// no string per number, no whole-file string.
template <typename Sink>
void emit_csv(const Table& table, Sink&& sink) {
  std::string head;
  for (const auto& c : table.comments) head += c.empty() ? "#\n" : "# " + c + "\n";
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    if (i) head += ',';
    head += table.columns[i];
  }
  head += '\n';
  sink(head.data(), head.size());
  const std::size_t row_max = table.columns.size() * kMaxField + 1;
  std::string buf(kChunk + row_max, '\0');
  char* const begin = buf.data();
  char* p = begin;
  for (const auto& row : table.rows) {
    if (static_cast<std::size_t>(p - begin) + row_max > buf.size()) {
      sink(begin, static_cast<std::size_t>(p - begin));
      p = begin;
    }
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) *p++ = ',';
      p = std::to_chars(p, p + kMaxField, row[i]).ptr;
    }
    *p++ = '\n';
  }
  sink(begin, static_cast<std::size_t>(p - begin));
}

void write_checked(std::ostream& out, const Table& table) {
  emit_csv(table, [&](const char* d, std::size_t n) { out.write(d, static_cast<std::streamsize>(n)); });
  if (!out) throw InputError("write_csv: write failed");
}

}  // namespace

Table read_csv(std::istream& in, const std::string& name, const std::vector<std::string>& required) {
  const std::string text = detail::read_stream(in, name);
  return read_csv_text(text, name, required);
}

Table read_csv(const std::string& path, const std::vector<std::string>& required) {
  return read_csv_text(read_all(path), display_name(path), required);
}

Reference read_reference(std::istream& in, const std::string& name) {
  return to_reference(read_csv(in, name, kReferenceColumns), name);
}

Reference read_reference(const std::string& path) {
  return to_reference(read_csv(path, kReferenceColumns), display_name(path));
}

void write_csv(std::ostream& out, const Table& table) {
  check_table(table);
  write_checked(out, table);
}

void write_csv(const std::string& path, const Table& table, const std::vector<std::string>& inputs) {
  check_table(table);  // throws before any file is touched
  write_atomic(path, [&](std::ostream& out) { write_checked(out, table); }, inputs);
}

}  // namespace fg
