// libFuzzer target: the PLY cloud reader (formats/ply.hpp) on arbitrary bytes, with the options the
// tools use (normals required or not, labels required). Every input must either read or throw
// InputError; anything else (a crash, a sanitizer report, another exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "formats/error.hpp"
#include "formats/ply.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  for (int mode = 0; mode < 3; ++mode) {
    fg::PlyReadOptions opt;
    opt.require_normals = mode != 0;
    opt.require_labels = mode == 2;
    std::istringstream in(bytes);
    try {
      const fg::PointCloud c = fg::read_ply(in, "fuzz.ply", opt);
      if (c.has_normals() && c.normals.size() != c.points.size()) __builtin_trap();
      for (const auto& f : c.faces)
        for (int v : f)
          if (v < 0 || static_cast<std::size_t>(v) >= c.points.size()) __builtin_trap();
    } catch (const fg::InputError&) {
    }
  }
  return 0;
}
