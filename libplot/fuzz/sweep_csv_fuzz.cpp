// libFuzzer target: the sweep table reader (plot/plot_sweep.hpp read_sweep_table). Read or
// InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "formats/error.hpp"
#include "plot/plot_sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto rows = fg::read_sweep_table(in, "fuzz.csv");
    for (const auto& r : rows)
      if (!(r.k >= 1) || !(r.total_volume > 0)) __builtin_trap();
  } catch (const fg::InputError&) {
  }
  return 0;
}
