// Trajectory CSV (formats/README.md "Trajectory: CSV").
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

namespace fg {

// A table of named double columns. Row-major storage: value(r, c) = rows[r][c].
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> comments;  // '#' lines before the header, without the '#'

  int column(const std::string& name) const;  // index or -1
  bool has(const std::string& name) const { return column(name) >= 0; }
  std::vector<double> get(const std::string& name) const;  // throws std::invalid_argument
};

// Reads a CSV: '#' comment lines and blank lines before the header, one header row, then rows
// of the same number of finite numeric fields. Errors name the line:
// "ref.csv: line 12: field 3 ('x'): not a number 'abc'". Throws InputError.
// `required` columns must be present ("missing column 'z'"); if `t` is required it must be
// strictly increasing ("line 9: t not strictly increasing (0.5 after 0.5)").
// Work bounds: at most kMaxCsvRows rows, kMaxCsvColumns columns and kMaxCsvCells
// values in all ("line 1000002: more than the limit of 1000000 rows"), besides kMaxInputBytes.
inline constexpr std::size_t kMaxCsvRows = 1'000'000;
inline constexpr std::size_t kMaxCsvColumns = 100'000;
inline constexpr std::size_t kMaxCsvCells = 20'000'000;
Table read_csv(std::istream& in, const std::string& name, const std::vector<std::string>& required = {});
Table read_csv(const std::string& path, const std::vector<std::string>& required = {});

// A reference trajectory: t,x,y,z required; vx,vy,vz optional (has_velocity false otherwise).
// t is in seconds from the first row (t.front() == 0, exactly t_i - t_0 of the parsed values), so
// that a file written with epoch times (1.7e9 s) has the same steps as one starting at 0;
// t_offset is the first row's time as read.
struct Reference {
  double t_offset = 0.0;
  std::vector<double> t, x, y, z, vx, vy, vz;
  bool has_velocity = false;
  // Optional column `target`: 0 on ordinary rows, k >= 1 on the rows of inspection target k (one
  // run of consecutive rows at one position: its dwell). Empty without the column.
  std::vector<int> target;
  // Optional columns `ax,ay,az` (together): the tool axis, flange to tip, a unit vector (length
  // within 1e-3 of 1; stored as read). Empty without them.
  std::vector<double> ax, ay, az;
  bool has_axis = false;
};
Reference read_reference(std::istream& in, const std::string& name);
Reference read_reference(const std::string& path);

// Writes comments as '# ...' lines, the header, then rows; doubles in shortest round-trip form.
void write_csv(std::ostream& out, const Table& table);
void write_csv(const std::string& path, const Table& table, const std::vector<std::string>& inputs = {});

}  // namespace fg
