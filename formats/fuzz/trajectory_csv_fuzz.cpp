// libFuzzer target: the CSV reader (formats/trajectory_csv.hpp) as a plain table and as a reference
// trajectory (t strictly increasing, vx vy vz together). Read or InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "formats/error.hpp"
#include "formats/trajectory_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    std::istringstream in(bytes);
    const fg::Table t = fg::read_csv(in, "fuzz.csv");
    for (const auto& row : t.rows)
      if (row.size() != t.columns.size()) __builtin_trap();
  } catch (const fg::InputError&) {
  }
  try {
    std::istringstream in(bytes);
    const fg::Reference r = fg::read_reference(in, "fuzz.csv");
    if (r.t.size() < 2 || r.x.size() != r.t.size()) __builtin_trap();
    for (std::size_t i = 1; i < r.t.size(); ++i)
      if (!(r.t[i] > r.t[i - 1])) __builtin_trap();
  } catch (const fg::InputError&) {
  }
  return 0;
}
