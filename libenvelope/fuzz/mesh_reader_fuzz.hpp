// One mesh reader under libFuzzer with a fixed file name (scripts/fuzz.sh): the same body as
// mesh_fuzz.cpp, without its first byte picking the extension, so a round on one target spends
// all its time in one reader (OBJ, OFF, the glTF/GLB check, the COLLADA check). Read or
// InputError; anything else, or a triangle index out of range, is a finding.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "envelope/core/mesh.hpp"
#include "formats/error.hpp"

namespace fg_fuzz {
inline int read_one(const std::uint8_t* data, std::size_t size, const char* name) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const fg::TriangleMesh m = fg::read_mesh_without_assimp(bytes, name);
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= m.vertices.size()) __builtin_trap();
  } catch (const fg::InputError&) {
  }
  return 0;
}
}  // namespace fg_fuzz
