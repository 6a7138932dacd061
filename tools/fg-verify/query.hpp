// fg-verify query: distances from points and segments to the mesh and the envelope, and the
// passages between neighbouring blades with their centrelines, as one JSON object
// (formats/README.md "fg-verify query").
#pragma once
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "inputs.hpp"

namespace fg::verify_tool {

struct QueryFlags {
  std::vector<std::string> points, segments;  // "x,y,z" / "x1,y1,z1,x2,y2,z2"
  int stations = 33;
  std::vector<double> axis;  // centreline direction, 3 numbers; empty: principal
  CLI::App* command = nullptr;
};

void add_query_flags(CLI::App& app, QueryFlags& q);

// The flags' own checks (InputError naming the flag), before any file is read.
void check_query_flags(const QueryFlags& q);

// The query report of the inputs (InputError naming the flag for a malformed point or segment).
nlohmann::json run_query(const Inputs& in, const QueryFlags& q);

}  // namespace fg::verify_tool
