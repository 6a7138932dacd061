// libFuzzer target: the glTF and GLB checks alone (mesh_reader_fuzz.hpp); an input that starts
// with the GLB magic goes in as fuzz.glb, anything else as fuzz.gltf.
#include <cstring>

#include "mesh_reader_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  return fg_fuzz::read_one(data, size, glb ? "fuzz.glb" : "fuzz.gltf");
}
