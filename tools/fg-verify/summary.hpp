// fg-verify's one summary line on stderr.
#pragma once
#include <string>

#include <cstdint>
#include <nlohmann/json.hpp>

#include "envelope/verify/verify_envelope.hpp"
#include "inputs.hpp"

namespace fg::verify_tool {

// "coverage 1 (complete, certified 0.98), union 1.2e-05 m^3, tightness 3.1, passage 0-1 free min ..."
std::string summary_line(const VerifyResult& res);

// The report's "inputs" (mesh, envelope, scale, seed, source: the mesh file, its digest and the
// placement applied) and "mesh"."precision" (the file's coordinate precision, placement.hpp).
void add_inputs(nlohmann::json& j, const Inputs& in, std::uint64_t seed);

}  // namespace fg::verify_tool
