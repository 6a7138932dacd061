// Internal to formats/: helpers shared by the readers (not installed, not public).
#pragma once
#include <istream>
#include <string>
#include <string_view>

#include "formats/error.hpp"

namespace fg::detail {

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

// The rest of a stream, read in blocks. Throws InputError("<name>: read error").
inline std::string read_stream(std::istream& in, const std::string& name) {
  std::string out;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) out.append(buf, static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw InputError(name + ": read error");
  return out;
}

}  // namespace fg::detail
