// The CSV writer as it was before the chunked std::to_chars rewrite (one std::string per number
// via format_double, appended to one growing string): the byte-for-byte reference of
// trajectory_csv_test and the "old" side of bench/formats_bench.
#pragma once
#include <string>

#include "formats/io.hpp"
#include "formats/trajectory_csv.hpp"

namespace fgtest {

inline std::string old_csv_text(const fg::Table& table) {
  std::string out;
  for (const auto& c : table.comments) out += c.empty() ? "#\n" : "# " + c + "\n";
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    if (i) out += ',';
    out += table.columns[i];
  }
  out += '\n';
  for (const auto& row : table.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out += ',';
      out += fg::format_double(row[i]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace fgtest
