// fg-verify's flags, the verification they ask for, and the --require-* checks.
#pragma once
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "common/placement.hpp"
#include "envelope/verify/verify_envelope.hpp"
#include "inputs.hpp"

namespace fg::verify_tool {

struct VerifyFlags {
  std::string mesh_path, env_path, report = "-", timing, export_path;
  double require_coverage = -1.0, require_clearance = -1.0, spacing = 0.0;
  int export_level = 4, resolution = 256;
  bool exact_input = false;
  cli::PlacementFlags place;  // --scale, --transform
};

void add_verify_flags(CLI::App& app, VerifyFlags& f);
// verify_envelope with the flags' options; a library refusal becomes an InputError naming the
// file, and --require-clearance on fewer than two blades one too.
VerifyResult verify(const VerifyFlags& f, const Inputs& in, int seed);

// The --require-* checks: into the report, and exit 1 (CheckFailed) after it is written.
struct Checks {
  bool coverage_ok = true, clearance_ok = true;
};

Checks add_checks(const VerifyFlags& f, const VerifyResult& res, nlohmann::json& j);
// Throws CheckFailed (exit 1) for the first failed check.
void throw_failed(const VerifyFlags& f, const VerifyResult& res, const Checks& k);

}  // namespace fg::verify_tool
