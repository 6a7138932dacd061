// The body of every mesh fuzz target (scripts/fuzz.sh): read the bytes as the named file; a
// read or an InputError is fine; anything else, or a triangle index out of range, is a finding.
// mesh_fuzz.cpp picks the extension from the first byte; the one-reader targets (OBJ, OFF, the
// glTF/GLB check, the COLLADA check) use a fixed name, so a round spends all its time in one
// reader.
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
