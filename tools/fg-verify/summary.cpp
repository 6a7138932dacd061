#include "summary.hpp"

#include "cli.hpp"

namespace fg::verify_tool {

std::string summary_line(const VerifyResult& res) {
  const auto& c = res.coverage;
  std::string line = "coverage " + cli::fraction(c.covered_fraction) + (c.complete ? " (complete" : " (INCOMPLETE") +
                     ", certified " + cli::fraction(c.certified_fraction) + ")";
  if (!c.complete) line += ", worst " + cli::qty(c.worst_outside, "m") + " outside";
  if (res.union_volume) line += ", union " + cli::qty(res.union_volume->volume, "m^3");
  if (res.tightness) line += ", tightness " + cli::num(*res.tightness);
  if (!res.blade_volume) line += ", open mesh";
  for (const auto& p : res.free_space.passages)
    line += ", passage " + std::to_string(p.blade_a) + "-" + std::to_string(p.blade_b) + " free min " + cli::qty(p.free_min, "m");
  if (res.free_space.has_clearance) line += ", clearance " + cli::qty(res.free_space.min_clearance, "m");
  return line;
}

void add_inputs(nlohmann::json& j, const Inputs& in, std::uint64_t seed) {
  j["inputs"] = {{"mesh", in.mesh_path}, {"envelope", in.env_name}, {"scale", in.source.placement.scale}, {"seed", seed},
                 {"source", source_json(in.source)}};
  j["mesh"]["precision"] = {{"float32", in.precision.float32}, {"unit_roundoff", in.precision.unit_roundoff},
                            {"max_norm", in.precision.max_norm}, {"bound", in.precision.bound}};
}

}  // namespace fg::verify_tool
