// libFuzzer target: the PLY reader in mesh mode (polygons as fans, normals and labels ignored), as
// the mesh loader calls it. Read or InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "formats/error.hpp"
#include "formats/ply.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  fg::PlyReadOptions opt;
  opt.mesh = true;
  opt.require_normals = false;
  try {
    const fg::PointCloud c = fg::read_ply(in, "fuzz.ply", opt);
    for (const auto& f : c.faces)
      for (int v : f)
        if (v < 0 || static_cast<std::size_t>(v) >= c.points.size()) __builtin_trap();
  } catch (const fg::InputError&) {
  }
  return 0;
}
