// Error kinds shared by every library and tool. The tools' top-level handler maps them to the
// exit codes of formats/README.md: InputError and std::invalid_argument -> 2, CheckFailed -> 1.
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>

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

// Text from a file made safe for a one-line error message: printable ASCII as is, every other byte as \xNN; at most `limit` bytes of input, then "...".
inline std::string printable(std::string_view s, std::size_t limit = 200) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  std::size_t n = 0;
  for (unsigned char ch : s) {
    if (n++ >= limit) {
      out += "...";
      break;
    }
    if (ch >= 0x20 && ch < 0x7f) {
      out += static_cast<char>(ch);
    } else {
      out += "\\x";
      out += hex[ch >> 4];
      out += hex[ch & 15];
    }
  }
  return out;
}

}  // namespace fg
