// libFuzzer target: every mesh format the project reads, without assimp itself
// (envelope/core/mesh.hpp read_mesh_without_assimp): the own readers (binary and ASCII STL, PLY,
// OBJ, OFF), the signature list, and the checks glTF, GLB and COLLADA pass before assimp. The
// first byte picks the file name's extension (or none), the rest is the file. Read or InputError;
// anything else, or a triangle index out of range, is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "envelope/core/mesh.hpp"
#include "formats/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* names[] = {"fuzz.stl", "fuzz.ply", "fuzz.obj", "fuzz.off", "fuzz.gltf", "fuzz.glb", "fuzz.dae", "fuzz"};
  const std::string name = names[data[0] % 8];
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    const fg::TriangleMesh m = fg::read_mesh_without_assimp(bytes, name);
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= m.vertices.size()) __builtin_trap();
  } catch (const fg::InputError&) {
  }
  return 0;
}
