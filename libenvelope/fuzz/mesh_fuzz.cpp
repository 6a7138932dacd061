// libFuzzer target: every mesh format the project reads, without assimp itself
// (envelope/core/mesh.hpp read_mesh_without_assimp): the own readers (binary and ASCII STL, PLY,
// OBJ, OFF), the signature list, and the checks glTF, GLB and COLLADA pass before assimp. The
// first byte picks the file name's extension (or none), the rest is the file. Read or InputError;
// anything else, or a triangle index out of range, is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "mesh_reader_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* names[] = {"fuzz.stl", "fuzz.ply", "fuzz.obj", "fuzz.off", "fuzz.gltf", "fuzz.glb", "fuzz.dae", "fuzz"};
  const std::string name = names[data[0] % 8];
  return fg_fuzz::read_one(data + 1, size - 1, name.c_str());
}
