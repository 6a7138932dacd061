// Error kinds shared by every library and tool. The tools' top-level handler maps them to the
// exit codes of CONTRACT.md: InputError and std::invalid_argument -> 2, CheckFailed -> 1.
#pragma once
#include <stdexcept>
#include <string>

namespace fg {

// Bad usage or invalid input (exit 2). The message names the file, the element or line, and
// what is wrong: "cloud.ply: vertex 1042: normal has length 0".
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The run finished but a requested check failed (exit 1): coverage below the requirement,
// a trajectory that enters an envelope.
struct CheckFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace fg
