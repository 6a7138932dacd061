// libFuzzer target: the .dae reader alone (mesh_reader_fuzz.hpp).
#include "mesh_reader_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fg_fuzz::read_one(data, size, "fuzz.dae");
}
